#pragma once
// A recorded or synthetic workcell sequence on disk. Both kinds share one layout, so every
// stage downstream reads real and generated data the same way:
//
//   DIR/scene.json                   scene description (a JSON object)
//   DIR/cameras/cam_00.yml ...       OpenCV FileStorage calibration per camera (camera_yaml.h),
//                                    consecutive two-digit indices
//   DIR/frames/cam_00/000000.png ... 8-bit grey or colour frames (.png or .jpg, one kind per
//                                    camera), consecutive six-digit indices from 000000;
//     or DIR/frames/cam_00.avi|.mp4|.mkv instead of the folder
//   DIR/robot/joints.csv             "frame,time_s,q1,...,qN", then one row per frame
//   DIR/gt/ (optional, synthetic)    gt/cam_00/000000_{person,robot,static}.png (8-bit 0/255
//                                    masks), gt/cam_00/000000_depth.png (16-bit millimetres
//                                    along the camera z axis, 0 = no hit), gt/capsules.csv
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/io/png.h"

namespace hg {

struct DatasetCamera {
  Camera camera;
  std::string framesDir;  // exactly one of framesDir and videoPath is set
  std::string videoPath;
  std::string frameExtension = ".png";  // ".png" or ".jpg", for framesDir
};

struct JointRow {
  uint32_t frame;
  double time;
  std::vector<double> q;  // radians
};

struct Dataset {
  std::string dir;
  nlohmann::json scene;
  std::vector<DatasetCamera> cameras;
  uint32_t frameCount = 0;
  std::vector<JointRow> joints;
  bool hasGroundTruth = false;

  // Image file of a frame; empty for a camera recorded as a video.
  std::string framePath(uint32_t cam, uint32_t frame) const;
  // kind: "person", "robot", "static" or "depth".
  std::string gtPath(uint32_t cam, uint32_t frame, const char* kind) const;
};

// Checks the whole layout (every frame's size from its PNG header, not by decoding) and throws
// InputError "<path>: <problem>" for the first problem found.
Dataset openDataset(const std::string& dir);

// One frame as 8-bit RGB. Throws InputError when it cannot be read or its size differs from the
// calibration. A video camera's frames are cheapest read in order: each is decoded once, while
// going back reopens the video.
RgbImage readDatasetFrame(const Dataset& dataset, uint32_t cam, uint32_t frame);
// A ground-truth mask ("person", "robot" or "static"): width * height bytes of 0 or 255.
std::vector<uint8_t> readGtMask(const Dataset& dataset, uint32_t cam, uint32_t frame,
                                const char* kind);
// Ground-truth depth: width * height millimetres along the camera z axis, 0 = no hit.
std::vector<uint16_t> readGtDepth(const Dataset& dataset, uint32_t cam, uint32_t frame);

}  // namespace hg

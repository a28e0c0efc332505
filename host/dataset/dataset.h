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
#include <functional>
#include <string>
#include <string_view>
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

// One row of gt/capsules.csv: a body part of a synthetic person at a frame.
struct CapsuleRow {
  uint32_t frame = 0, person = 0;
  std::string part;
  Eigen::Vector3d a, b;
  double radius = 0;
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

// The CSV parsers behind openDataset, for the fuzz targets and tools; InputError "<path>: line
// N: <problem>" for the first problem.
std::vector<JointRow> parseJointsCsv(std::string_view text, const std::string& path, uint32_t frameCount);
std::vector<CapsuleRow> parseCapsulesCsv(std::string_view text, const std::string& path, uint32_t frameCount);

// Width and height from a PNG's IHDR chunk (what openDataset checks every frame with); InputError
// for a file that is not an 8-bit PNG.
void pngImageSize(const std::string& path, uint32_t& width, uint32_t& height);

// Everything a later stage will read, read now: every frame and ground-truth image decoded and
// its size and format checked, gt/capsules.csv parsed. `progress` is called after each camera.
// What openDataset leaves to the reading stages (it checks headers only, which is what a
// long recording can afford at every start).
void verifyDatasetContents(const Dataset& dataset, const std::function<void(uint32_t done, uint32_t total)>& progress = {});

// One frame as 8-bit RGB. Throws InputError when it cannot be read or its size differs from the
// calibration. A video camera's frames are cheapest read in order: each is decoded once, while
// going back reopens the video.
RgbImage readDatasetFrame(const Dataset& dataset, uint32_t cam, uint32_t frame);
// A frame's file name without its extension: "000042".
std::string frameStem(uint32_t frame);
// A ground-truth mask ("person", "robot" or "static"): width * height bytes of 0 or 255.
std::vector<uint8_t> readGtMask(const Dataset& dataset, uint32_t cam, uint32_t frame,
                                const char* kind);
// Ground-truth depth: width * height millimetres along the camera z axis, 0 = no hit.
std::vector<uint16_t> readGtDepth(const Dataset& dataset, uint32_t cam, uint32_t frame);

}  // namespace hg

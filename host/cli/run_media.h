#pragma once
// What `run --out DIR` leaves for a person to look at: camera 0's view of every frame as an MP4
// (OpenCV's writer; skipped with a warning where OpenCV has no MP4 encoder) with the octree's
// occupied leaves tinted and the flange's executed path drawn, and a contact sheet of eight of
// those frames spread over the run.
#include <opencv2/videoio.hpp>

#include <memory>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/io/png.h"

namespace hg {

class RunMedia {
 public:
  RunMedia(const std::string& dir, const Camera& camera, double fps, uint32_t frames);
  // One frame: the camera's image, the octree's occupied footprint in it, the flange's positions
  // so far (world coordinates).
  void add(uint32_t frame, const RgbImage& image, const std::vector<uint8_t>& occupied,
           const std::vector<Eigen::Vector3d>& flange);
  // Writes the contact sheet; returns the files written.
  std::vector<std::string> finish();

 private:
  std::string dir_;
  Camera camera_;
  uint32_t frames_;
  cv::VideoWriter video_;
  bool videoOk_ = false;
  std::vector<RgbImage> picks_;
  std::vector<std::string> written_;
};

}  // namespace hg

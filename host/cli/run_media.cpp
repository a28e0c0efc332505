#include "host/cli/run_media.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "host/io/contact_sheet.h"

namespace hg {

RunMedia::RunMedia(const std::string& dir, const Camera& camera, double fps, uint32_t frames)
    : dir_(dir), camera_(camera), frames_(frames) {
  const std::string path = dir + "/camera0.mp4";
  videoOk_ = video_.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                         cv::Size(int(camera.width), int(camera.height)));
  if (videoOk_) written_.push_back(path);
  else std::fprintf(stderr, "hullgraph: warning: OpenCV cannot write %s here (no MP4 encoder); the contact sheet still comes\n", path.c_str());
}

void RunMedia::add(uint32_t frame, const RgbImage& image, const std::vector<uint8_t>& occupied,
                   const std::vector<Eigen::Vector3d>& flange) {
  cv::Mat rgb(int(image.height), int(image.width), CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  cv::Mat out = rgb.clone();
  // The octree's occupied leaves: tinted red.
  for (size_t i = 0; i < occupied.size() && i < size_t(out.total()); ++i)
    if (occupied[i]) {
      uint8_t* p = out.data + 3 * i;
      p[0] = uint8_t(0.5 * p[0] + 127);
      p[1] = uint8_t(0.5 * p[1]);
      p[2] = uint8_t(0.5 * p[2]);
    }
  // The flange's executed path: a yellow polyline.
  std::vector<cv::Point> pts;
  for (const Eigen::Vector3d& x : flange) {
    Eigen::Vector2d px;
    if (camera_.project(x, px)) pts.emplace_back(int(std::lround(px.x())), int(std::lround(px.y())));
  }
  if (pts.size() > 1) cv::polylines(out, pts, false, cv::Scalar(255, 230, 0), std::max(1, int(image.width / 480)), cv::LINE_AA);
  char text[32];
  std::snprintf(text, sizeof text, "frame %u", frame);
  cv::putText(out, text, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1);
  if (videoOk_) {
    cv::Mat bgr;
    cv::cvtColor(out, bgr, cv::COLOR_RGB2BGR);
    video_.write(bgr);
  }
  const uint32_t every = std::max(1u, frames_ / 8);
  if (frame % every == every - 1 && picks_.size() < 8) {
    RgbImage pick(image.width, image.height);
    std::copy(out.data, out.data + pick.rgb.size(), pick.rgb.begin());
    picks_.push_back(std::move(pick));
  }
}

std::vector<std::string> RunMedia::finish() {
  if (videoOk_) video_.release();
  if (!picks_.empty()) {
    std::vector<SheetTile> tiles;
    for (const RgbImage& p : picks_) tiles.push_back({&p, {}});
    const std::string path = dir_ + "/contact-sheet.png";
    writePng(path, contactSheet(tiles, std::min(480u, picks_[0].width), 4));
    written_.push_back(path);
  }
  return written_;
}

}  // namespace hg

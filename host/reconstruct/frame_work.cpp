#include "host/reconstruct/frame_work.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace hg {

LevelWork& LevelWork::operator+=(const LevelWork& o) {
  checked += o.checked, kept += o.kept, changed += o.changed, fresh += o.fresh;
  splitMixed += o.splitMixed, splitVisibility += o.splitVisibility, pruned += o.pruned, early += o.early;
  for (size_t c = 0; c < cameraChanged.size(); ++c) cameraChanged[c] += o.cameraChanged[c];
  return *this;
}

FrameWork FrameWork::fromHeader(const OctreeTreeHeader& h, uint32_t maxDepth) {
  FrameWork w;
  w.levels.resize(maxDepth + 1);
  for (uint32_t d = 0; d <= maxDepth; ++d) {
    const OctreeLevelStats& s = h.levels[d];
    LevelWork& l = w.levels[d];
    l.checked = s.checked, l.kept = s.kept, l.changed = s.changed, l.fresh = s.fresh;
    l.splitMixed = s.splitMixed, l.splitVisibility = s.splitVisibility, l.pruned = s.pruned, l.early = s.early;
    for (uint32_t c = 0; c < HG_OCT_STAT_CAMERAS; ++c) l.cameraChanged[c] = s.cameraChanged[c];
  }
  return w;
}

LevelWork FrameWork::total() const {
  LevelWork t;
  for (const LevelWork& l : levels) t += l;
  return t;
}

FrameWork& FrameWork::operator+=(const FrameWork& o) {
  if (levels.size() < o.levels.size()) levels.resize(o.levels.size());
  for (size_t d = 0; d < o.levels.size(); ++d) levels[d] += o.levels[d];
  return *this;
}

namespace {

nlohmann::json levelJson(const LevelWork& l, const std::vector<std::string>& names, double frames) {
  auto v = [&](uint64_t n) { return frames == 1 ? nlohmann::json(n) : nlohmann::json(double(n) / frames); };
  nlohmann::json cams = nlohmann::json::object();
  for (size_t c = 0; c < names.size() && c < l.cameraChanged.size(); ++c) cams[names[c]] = v(l.cameraChanged[c]);
  return {{"checked", v(l.checked)},
          {"rechecked", v(l.checked - l.fresh)},
          {"new", v(l.fresh)},
          {"kept", v(l.kept)},
          {"changed", v(l.changed)},
          {"split_mixed", v(l.splitMixed)},
          {"split_visibility", v(l.splitVisibility)},
          {"pruned", v(l.pruned)},
          {"early", v(l.early)},
          {"camera_changed", std::move(cams)}};
}

}  // namespace

nlohmann::json FrameWork::toJson(const std::vector<std::string>& cameraNames, bool perLevel, double frames) const {
  if (!(frames > 0)) frames = 1;
  nlohmann::json j = levelJson(total(), cameraNames, frames);
  if (perLevel) {
    nlohmann::json ls = nlohmann::json::array();
    for (const LevelWork& l : levels) ls.push_back(levelJson(l, cameraNames, frames));
    j["levels"] = std::move(ls);
  }
  return j;
}

PixelChanges& PixelChanges::operator+=(const PixelChanges& o) {
  silhouette += o.silhouette, robot += o.robot, speckle += o.speckle;
  return *this;
}

nlohmann::json PixelChanges::toJson(double frames) const {
  if (!(frames > 0)) frames = 1;
  auto v = [&](uint64_t n) { return frames == 1 ? nlohmann::json(n) : nlohmann::json(double(n) / frames); };
  return {{"silhouette", v(silhouette)}, {"robot", v(robot)}, {"speckle", v(speckle)}};
}

PixelChanges pixelChanges(const std::vector<uint8_t>& prevSil, const std::vector<uint8_t>& sil,
                          const std::vector<uint8_t>& prevRobot, const std::vector<uint8_t>& robot, uint32_t width,
                          uint32_t height, uint32_t speckleArea) {
  PixelChanges p;
  const size_t n = size_t(width) * height;
  if (sil.size() != n) throw std::invalid_argument("pixelChanges: silhouette of the wrong size");
  if (prevRobot.size() == n && robot.size() == n)
    for (size_t i = 0; i < n; ++i) p.robot += (prevRobot[i] != 0) != (robot[i] != 0);
  if (prevSil.size() != n) return p;
  cv::Mat diff(int(height), int(width), CV_8U);
  for (size_t i = 0; i < n; ++i) {
    const bool d = (prevSil[i] != 0) != (sil[i] != 0);
    diff.data[i] = d ? 255 : 0;
    p.silhouette += d;
  }
  if (p.silhouette == 0) return p;
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(diff, labels, stats, centroids, 8, CV_32S);
  for (int k = 1; k < count; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (uint32_t(area) <= speckleArea) p.speckle += uint64_t(area);
  }
  return p;
}

}  // namespace hg

#include "host/reconstruct/miss_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "kernels/segment/segment.h"

namespace hg {

const char* missCauseName(MissCause c) {
  switch (c) {
    case MissCause::DarkBackground: return "camouflage, dark background";
    case MissCause::SimilarColour: return "camouflage, similar colour";
    case MissCause::WeakModel: return "weak background model";
    case MissCause::SpatialNetwork: return "removed by the spatial network";
    case MissCause::RobotMask: return "robot mask, robot-like hue";
    case MissCause::OffMask: return "no person pixel in that camera";
    case MissCause::Unattributed: return "no free vote kept";
    case MissCause::Count: break;
  }
  return "?";
}

void MissTally::add(const MissTally& o) {
  if (voxels.size() < o.voxels.size()) voxels.resize(o.voxels.size(), {});
  for (size_t c = 0; c < o.voxels.size(); ++c)
    for (size_t k = 0; k < o.voxels[c].size(); ++k) voxels[c][k] += o.voxels[c][k];
  for (size_t i = 0; i < distance.size(); ++i) distance[i] += o.distance[i];
  for (size_t i = 0; i < brightness.size(); ++i) brightness[i] += o.brightness[i];
  frames += o.frames;
  if (o.voxelVolume > 0) voxelVolume = o.voxelVolume;
}

uint64_t MissTally::total() const {
  uint64_t n = 0;
  for (const auto& row : voxels) n = std::accumulate(row.begin(), row.end(), n);
  return n;
}

namespace {

// Why camera v calls person pixel i background (its silhouette is 0 there).
MissCause pixelCause(const MissCameraView& v, size_t i, MissTally& t) {
  if (v.robotMask && v.robotMask[i]) return MissCause::RobotMask;
  if (v.bnnProbability[i] >= 128) return MissCause::SpatialNetwork;
  // The background pattern the per-pixel network matched: the closest stored colour.
  const uint32_t pixels = v.camera->width * v.camera->height;
  const size_t plane = size_t(segmentGroups(pixels)) * 4;
  const uint16_t* weights = reinterpret_cast<const uint16_t*>(v.model + 3 * size_t(v.patterns) * plane);
  int best = -1;
  long bestD = 0;
  for (uint32_t k = 0; k < v.patterns; ++k) {
    if (weights[k * plane + i] == 0) continue;
    long d = 0;
    for (int c = 0; c < 3; ++c) {
      const long diff = long(v.model[(3 * k + c) * plane + i]) - long(v.rgb[3 * i + c]);
      d += diff * diff;
    }
    if (best < 0 || d < bestD) best = int(k), bestD = d;
  }
  if (best < 0 || weights[best * plane + i] < 65535 / 4) return MissCause::WeakModel;
  uint32_t mx = 0;
  for (int c = 0; c < 3; ++c) mx = std::max<uint32_t>(mx, v.model[(3 * best + c) * plane + i]);
  ++t.distance[std::min<size_t>(63, size_t(std::sqrt(double(bestD))))];
  ++t.brightness[mx / 8];
  return mx < 48 ? MissCause::DarkBackground : MissCause::SimilarColour;
}

}  // namespace

MissTally analyseMisses(const OctreeView& octree, const OccupancyGrid& truth, const std::vector<MissCameraView>& cameras) {
  MissTally t;
  t.voxels.assign(cameras.size() + 1, {});
  const Eigen::Vector3d s = (octree.root().hi - octree.root().lo) / double(truth.n);
  t.voxelVolume = s.prod();
  bool any = false;
  truth.forEachOccupied([&](uint32_t x, uint32_t y, uint32_t z) {
    const Box3 vox = truth.voxel(x, y, z);
    const uint32_t leaf = octree.leafAt(0.5 * (vox.lo + vox.hi));
    if (octree.node(leaf).state != OctState::Free) return;
    any = true;
    const uint32_t votes = octree.votes(leaf);
    size_t cam = cameras.size();
    for (size_t c = 0; c < cameras.size() && c < HG_OCT_VOTE_CAMERAS; ++c)
      if (((votes >> (HG_OCT_VOTE_BITS * c)) & 7u) == 2u /* HG_OCT_V_FREE */) {
        cam = c;
        break;
      }
    if (cam == cameras.size()) {
      ++t.voxels[cam][size_t(MissCause::Unattributed)];
      return;
    }
    const MissCameraView& v = cameras[cam];
    const Camera& camera = *v.camera;
    // The voxel's pixels in that camera: the rectangle of its projected corners.
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p((k & 1) ? vox.hi.x() : vox.lo.x(), (k & 2) ? vox.hi.y() : vox.lo.y(),
                              (k & 4) ? vox.hi.z() : vox.lo.z());
      Eigen::Vector2d px;
      if (!camera.project(p, px)) return;
      u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x());
      v0 = std::min(v0, px.y()), v1 = std::max(v1, px.y());
    }
    const int x0 = std::max(0, int(std::lround(u0))), x1 = std::min(int(camera.width) - 1, int(std::lround(u1)));
    const int y0 = std::max(0, int(std::lround(v0))), y1 = std::min(int(camera.height) - 1, int(std::lround(v1)));
    std::array<uint32_t, size_t(MissCause::Count)> votesFor{};
    for (int py = y0; py <= y1; ++py)
      for (int px = x0; px <= x1; ++px) {
        const size_t i = size_t(py) * camera.width + px;
        if (v.person[i] && !v.silhouette[i]) ++votesFor[size_t(pixelCause(v, i, t))];
      }
    const auto most = std::max_element(votesFor.begin(), votesFor.end());
    ++t.voxels[cam][*most ? size_t(most - votesFor.begin()) : size_t(MissCause::OffMask)];
  });
  t.frames = any ? 1 : 0;
  return t;
}

std::string formatMissTable(const MissTally& t, const std::vector<Camera>& cameras) {
  std::string out;
  char line[256];
  const double total = double(t.total());
  std::snprintf(line, sizeof line, "  %-34s %12s %7s   by camera (litres)\n", "cause of the freed voxels", "litres", "share");
  out += line;
  for (size_t k = 0; k < size_t(MissCause::Count); ++k) {
    uint64_t n = 0;
    for (const auto& row : t.voxels) n += row[k];
    if (!n) continue;
    std::snprintf(line, sizeof line, "  %-34s %12.3f %6.1f%%  ", missCauseName(MissCause(k)), n * t.voxelVolume * 1e3,
                  100.0 * n / total);
    out += line;
    for (size_t c = 0; c < t.voxels.size(); ++c)
      if (t.voxels[c][k]) {
        std::snprintf(line, sizeof line, " %s %.2f", c < cameras.size() ? cameras[c].name.c_str() : "-",
                      t.voxels[c][k] * t.voxelVolume * 1e3);
        out += line;
      }
    out += "\n";
  }
  auto quantile = [](const auto& h, double q) {
    uint64_t n = 0, acc = 0;
    for (uint64_t v : h) n += v;
    for (size_t i = 0; i < h.size(); ++i)
      if ((acc += h[i]) >= q * n) return i;
    return h.size();
  };
  std::snprintf(line, sizeof line,
                "  camouflaged pixels: colour distance to the matched background median %zu, 90%% %zu levels; its "
                "brightness median %zu, 90%% %zu levels\n",
                quantile(t.distance, 0.5), quantile(t.distance, 0.9), 8 * quantile(t.brightness, 0.5),
                8 * quantile(t.brightness, 0.9));
  out += line;
  return out;
}

}  // namespace hg

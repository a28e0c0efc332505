#pragma once
// Static occlusion (paper 000 §2.2.2, the variant the paper chose): which space each camera sees
// only through a static obstacle, sampled once per rig and B-Rep set into an octree over the
// cell whose nodes carry two bits per camera.
//
//   partial: some point of the node may lie behind a static obstacle from this camera. The
//            camera's "background" verdict is then not proof of free space, so it must not vote
//            "free" for the node. Over-approximated: never clear where a point is hidden.
//   full:    every point of the node lies behind a static obstacle: the camera does not see the
//            node at all and abstains. (Claiming it too often only costs precision.)
//
// Per camera, every pixel a face touches (conservative raster) holds a lower bound of the
// depth any face can have inside it (the face's plane at the pixel's corners), and the pixel
// centres hold the ray-cast depth of the nearest face (Embree). A node's camera-space depth
// range and projected rectangle (grown by a pixel) are compared with the min of the bounds
// (partial) and the max of the ray-cast depths (full) over the rectangle. A node whose cameras
// are each clear or fully occluded is a leaf; others split until every undecided camera sees
// the node within one pixel (finer nodes could not be told apart) or the maximum depth, and
// keep the bits as computed.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/io/mesh_io.h"
#include "engine/geometry.h"

namespace hg {

struct StaticOcclusionNode {
  uint32_t firstChild = 0;  // index of 8 consecutive children, 0 for a leaf
  uint32_t partial = 0;     // bit c: camera c may be occluded somewhere in the node
  uint32_t full = 0;        // bit c: camera c is occluded everywhere in the node
};

class StaticOcclusion {
 public:
  static constexpr uint32_t kMaxCameras = 32;

  // Builds the octree of the cell for the cameras and the static obstacles' faces.
  static StaticOcclusion build(const std::vector<Camera>& cameras, const std::vector<PolygonMesh>& obstacles,
                               const Box3& cell, uint32_t maxDepth, int threads = 0);

  // The leaf holding p (p inside the cell), and its depth.
  const StaticOcclusionNode& leafAt(const Eigen::Vector3d& p, uint32_t* depth = nullptr) const;

  // The partial bits of every leaf touching b (closed boxes): the cameras that may see some
  // point of b only through a static obstacle.
  uint32_t partialIn(const Box3& b) const;
  const std::vector<StaticOcclusionNode>& nodes() const { return nodes_; }
  uint32_t maxDepth() const { return maxDepth_; }
  uint32_t cameraCount() const { return cameraCount_; }
  const Box3& cell() const { return cell_; }
  size_t bytes() const { return nodes_.size() * sizeof(StaticOcclusionNode); }
  // A fingerprint of the cameras and obstacles it was built for; load() callers compare it.
  uint64_t sourceHash() const { return sourceHash_; }
  static uint64_t hashSources(const std::vector<Camera>& cameras, const std::vector<PolygonMesh>& obstacles);

  // Binary file: magic, version, depth, cell, camera count, source hash, nodes. load() throws
  // InputError naming the file for a missing, truncated or inconsistent one.
  void save(const std::string& path) const;
  static StaticOcclusion load(const std::string& path);

 private:
  std::vector<StaticOcclusionNode> nodes_;
  Box3 cell_;
  uint32_t maxDepth_ = 0, cameraCount_ = 0;
  uint64_t sourceHash_ = 0;
};

// The octree's bits against ray casting at random points of the cell: for every camera that
// has a point in view, is the segment from the camera to the point blocked by an obstacle?
struct StaticOcclusionCheck {
  uint64_t checks = 0;           // (point, camera) pairs in view
  uint64_t hidden = 0;           // of them, blocked by an obstacle
  uint64_t hiddenUnmarked = 0;   // blocked but the leaf's partial bit is clear: must be 0
  uint64_t visiblePartial = 0;   // visible but marked partial (imprecision, safe)
  uint64_t visibleFull = 0;      // visible but marked full (imprecision, safe)
  uint64_t hiddenFull = 0;       // blocked and marked full
};
StaticOcclusionCheck checkStaticOcclusion(const StaticOcclusion& so, const std::vector<Camera>& cameras,
                                          const std::vector<PolygonMesh>& obstacles, uint32_t samples, uint32_t seed);

}  // namespace hg

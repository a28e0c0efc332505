#pragma once
// What the server is built for: the rig, the cell, the robot, the static obstacles' occlusion
// octree (built beforehand, offline, by a tool that may use Embree) and the octree's depth.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/camera.h"
#include "engine/geometry.h"
#include "host/occlusion/static_occlusion.h"
#include "host/robot/robot.h"
#include "kernels/raster/raster.h"

namespace hg {

// How the robot masks that feed the octree are rendered: conservative coverage grown by one
// pixel. The part of a person visible beside the arm can be thinner than a pixel; a pixel-centre
// silhouette (even grown by a pixel, the neighbour being the arm) misses it, and the background
// pixel it falls in would free the space. So background next to the arm is not trusted.
inline RasterOptions octreeRobotMaskOptions() {
  RasterOptions o;
  o.coverage = RasterCoverage::Conservative;
  o.dilation = 1;
  return o;
}

struct Workcell {
  std::vector<Camera> cameras;  // pinhole (undistorted), in the rig's order
  Box3 cell;                    // the octree's root: 2^depth cells per axis
  RobotModel robot;             // a robot without links casts no masks
  // Built for these cameras and this cell; null: no static obstacles.
  std::shared_ptr<const StaticOcclusion> statics;
  uint32_t depth = 9;
  int unknownDepth = -1;  // < 0: depth - 2 (kernels/octree/octree.h)
  // Free votes a node needs (k of the cameras that see it; kernels/octree/octree.h), >= 1.
  uint32_t freeVotes = 1;
  bool freeMajority = false;  // and a majority of the cameras that judge the node (octree.h)
  // Nodes a frame may check before it stops refining, conservatively (OctreeGrid::nodeBudget;
  // 0: no limit).
  uint32_t nodeBudget = 0;
  // A target for the octree's time per frame (ms; 0: none), met by a node budget sized from the
  // last frames' cost (host/server/frame_budget.h); with nodeBudget the smaller bound holds.
  double frameBudgetMs = 0;
  RasterOptions robotMasks = octreeRobotMaskOptions();
  // Nodes the octree's pool starts with (0: sized by depth, see OctreePool); it grows as needed.
  uint32_t octreeNodes = 0;
};

}  // namespace hg

#pragma once
// The octree as an OctoMap binary tree (.bt), for octovis, MoveIt and OctoMap's tools.
#include <string>

#include "host/reconstruct/octree_view.h"

namespace hg {

struct OctomapExport {
  double resolution = 0;  // metres: the octree's finest cell along x
  size_t nodes = 0;
};

// OctoMap needs cubic cells on a grid through the origin; hullgraph's finest cells may be flat
// (the cell is 2.5 m high, 4 m wide). The export is conservative: an OctoMap voxel is occupied
// where it touches an occupied or unknown leaf (unknown space must not look free to a planner:
// MoveIt treats unknown as free), free only where a free leaf contains it whole, absent
// elsewhere. Throws InputError naming the file when it cannot be written.
OctomapExport writeOctomapBt(const OctreeView& octree, const std::string& path);

}  // namespace hg

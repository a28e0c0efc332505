#pragma once
// The PNG preview of `hullgraph quadtree --preview`, after the paper's Figure 7: the silhouette,
// its changes since the previous frame, and a coarse pyramid level.
#include <string>

#include "kernels/quadtree/quadtree.h"

namespace hg {

// Three panels side by side, each `panelWidth` wide: (1) the pixels (foreground white), (2) the
// changes (now foreground green, now background red), (3) level `coarseLevel` (empty black,
// full white, mixed grey). Panels 1 and 2 are drawn from rectangle queries on the pyramid, one
// per preview pixel, so a change or a foreground pixel never disappears when scaled down.
void writeQuadtreePreview(const std::string& path, const QuadtreePyramid& pyramid,
                          uint32_t panelWidth, uint32_t coarseLevel);

}  // namespace hg

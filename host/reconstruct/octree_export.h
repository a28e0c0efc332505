#pragma once
// What the reconstruction writes for people and tools: the occupied leaves as a PLY mesh of
// boxes, and their projection into a camera (for previews next to the silhouettes).
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/reconstruct/octree_view.h"

namespace hg {

// Binary little-endian PLY: 8 vertices and 6 quads per occupied leaf. Throws InputError naming
// the file when it cannot be written. Returns the number of boxes.
size_t writeOccupiedPly(const OctreeView& octree, const std::string& path);

// width*height mask (0 / 255) of the pixels the occupied leaves' projected rectangles cover.
std::vector<uint8_t> projectOccupied(const OctreeView& octree, const Camera& camera);

}  // namespace hg

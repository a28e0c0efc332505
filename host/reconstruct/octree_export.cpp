#include "host/reconstruct/octree_export.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

size_t writeOccupiedPly(const OctreeView& octree, const std::string& path) {
  std::vector<Box3> boxes;
  octree.forEachOccupiedLeaf([&](const Box3& b, uint32_t) { boxes.push_back(b); });
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\ncomment hullgraph occupied octree leaves\n"
      << "element vertex " << boxes.size() * 8 << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << boxes.size() * 6 << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> buf;
  buf.reserve(boxes.size() * 8 * 12);
  auto put = [&](const void* p, size_t n) { buf.insert(buf.end(), static_cast<const char*>(p), static_cast<const char*>(p) + n); };
  for (const Box3& b : boxes)
    for (uint32_t k = 0; k < 8; ++k) {
      const float v[3] = {float(k & 1 ? b.hi.x() : b.lo.x()), float(k & 2 ? b.hi.y() : b.lo.y()),
                          float(k & 4 ? b.hi.z() : b.lo.z())};
      put(v, sizeof v);
    }
  // Outward quads of the box with corners numbered x + 2y + 4z.
  static const int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (size_t i = 0; i < boxes.size(); ++i)
    for (const auto& f : kFaces) {
      const uint8_t n = 4;
      put(&n, 1);
      for (int j : f) {
        const int32_t idx = int32_t(i * 8 + size_t(j));
        put(&idx, 4);
      }
    }
  OutputFile file(path);
  file.write(out.str());
  file.write(buf.data(), buf.size());
  file.commit();
  return boxes.size();
}

std::vector<uint8_t> projectOccupied(const OctreeView& octree, const Camera& cam) {
  // Every finest-resolution cell of every occupied leaf, splatted at its projected size: the
  // union's true footprint (a leaf's bounding rectangle would cover far more).
  std::vector<uint8_t> mask(size_t(cam.width) * cam.height, 0);
  const uint32_t D = octree.maxDepth();
  const Eigen::Vector3d s = (octree.root().hi - octree.root().lo) / double(1u << D);
  const double half = 0.5 * s.maxCoeff();
  octree.forEachOccupiedLeaf([&](const Box3& b, uint32_t d) {
    const uint32_t span = 1u << (D - d);
    for (uint32_t z = 0; z < span; ++z)
      for (uint32_t y = 0; y < span; ++y)
        for (uint32_t x = 0; x < span; ++x) {
          const Eigen::Vector3d c = b.lo + Eigen::Vector3d((x + 0.5) * s.x(), (y + 0.5) * s.y(), (z + 0.5) * s.z());
          const Eigen::Vector3d q = cam.toCamera(c);
          if (q.z() <= half) continue;
          const double u = cam.fx * q.x() / q.z() + cam.cx, v = cam.fy * q.y() / q.z() + cam.cy;
          const double r = cam.fx * half / q.z();
          const int x0 = std::max(0, int(std::floor(u - r + 0.5))), x1 = std::min(int(cam.width), int(std::floor(u + r + 0.5)) + 1);
          const int y0 = std::max(0, int(std::floor(v - r + 0.5))), y1 = std::min(int(cam.height), int(std::floor(v + r + 0.5)) + 1);
          for (int yy = y0; yy < y1; ++yy)
            if (x1 > x0) std::memset(&mask[size_t(yy) * cam.width + x0], 255, size_t(x1 - x0));
        }
  });
  return mask;
}

}  // namespace hg

#include "host/occlusion/static_occlusion.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

namespace {

uint64_t fnv(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

constexpr char kMagic[8] = {'H', 'G', 'S', 'T', 'O', 'C', 'C', '1'};

struct FileHeader {
  char magic[8];
  uint32_t version, maxDepth, cameraCount, reserved;
  double lo[3], hi[3];
  uint64_t sourceHash, nodeCount;
};

}  // namespace

uint64_t StaticOcclusion::hashSources(const std::vector<Camera>& cameras, const std::vector<PolygonMesh>& obstacles) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const auto& c : cameras) {
    const double v[] = {double(c.width), double(c.height), c.fx, c.fy, c.cx, c.cy};
    h = fnv(h, v, sizeof v);
    h = fnv(h, c.dist.data(), sizeof(double) * 5);
    h = fnv(h, c.R.data(), sizeof(double) * 9);
    h = fnv(h, c.t.data(), sizeof(double) * 3);
  }
  for (const auto& o : obstacles) {
    for (const auto& v : o.vertices) h = fnv(h, v.data(), sizeof(double) * 3);
    for (const auto& f : o.faces) h = fnv(h, f.data(), f.size() * sizeof(uint32_t));
  }
  return h;
}

const StaticOcclusionNode& StaticOcclusion::leafAt(const Eigen::Vector3d& p, uint32_t* depth) const {
  Box3 box = cell_;
  uint32_t i = 0, d = 0;
  while (nodes_[i].firstChild) {
    const Eigen::Vector3d mid = 0.5 * (box.lo + box.hi);
    const uint32_t k = (p.x() >= mid.x() ? 1 : 0) | (p.y() >= mid.y() ? 2 : 0) | (p.z() >= mid.z() ? 4 : 0);
    box = octant(box, k);
    i = nodes_[i].firstChild + k;
    ++d;
  }
  if (depth) *depth = d;
  return nodes_[i];
}

uint32_t StaticOcclusion::partialIn(const Box3& b) const {
  uint32_t bits = 0;
  struct Item {
    uint32_t node;
    Box3 box;
  };
  std::vector<Item> stack{{0, cell_}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    if (it.box.hi.x() < b.lo.x() || it.box.lo.x() > b.hi.x() || it.box.hi.y() < b.lo.y() || it.box.lo.y() > b.hi.y() ||
        it.box.hi.z() < b.lo.z() || it.box.lo.z() > b.hi.z())
      continue;
    const StaticOcclusionNode& n = nodes_[it.node];
    if (!n.firstChild) {
      bits |= n.partial;
      continue;
    }
    for (uint32_t k = 0; k < 8; ++k) stack.push_back({n.firstChild + k, octant(it.box, k)});
  }
  return bits;
}

void StaticOcclusion::save(const std::string& path) const {
  OutputFile out(path);
  FileHeader h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = 1;
  h.maxDepth = maxDepth_;
  h.cameraCount = cameraCount_;
  for (int a = 0; a < 3; ++a) {
    h.lo[a] = cell_.lo[a];
    h.hi[a] = cell_.hi[a];
  }
  h.sourceHash = sourceHash_;
  h.nodeCount = nodes_.size();
  out.write(&h, sizeof h);
  out.write(nodes_.data(), nodes_.size() * sizeof(StaticOcclusionNode));
  out.commit();
}

StaticOcclusion StaticOcclusion::load(const std::string& path) {
  // Opening a FIFO would wait for a writer; these files are only ever regular files.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file (static occlusion octree)");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open static occlusion file");
  FileHeader h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h) || std::memcmp(h.magic, kMagic, 8) != 0)
    throw InputError(path + ": not a hullgraph static occlusion file");
  if (h.version != 1) throw InputError(path + ": unsupported version " + std::to_string(h.version));
  if (h.cameraCount == 0 || h.cameraCount > kMaxCameras || h.maxDepth > 12 || h.nodeCount == 0 || h.nodeCount > (1ull << 31))
    throw InputError(path + ": inconsistent header");
  StaticOcclusion so;
  so.maxDepth_ = h.maxDepth;
  so.cameraCount_ = h.cameraCount;
  so.sourceHash_ = h.sourceHash;
  for (int a = 0; a < 3; ++a) {
    so.cell_.lo[a] = h.lo[a];
    so.cell_.hi[a] = h.hi[a];
  }
  if (!((so.cell_.hi - so.cell_.lo).array() > 0).all()) throw InputError(path + ": empty cell");
  if (!so.cell_.lo.allFinite() || !so.cell_.hi.allFinite() || (so.cell_.lo.array().abs() > 1e6).any() ||
      (so.cell_.hi.array().abs() > 1e6).any())
    throw InputError(path + ": cell corners not finite or beyond 1e6 m");
  in.seekg(0, std::ios::end);
  const uint64_t fileBytes = uint64_t(in.tellg());
  if (fileBytes < sizeof h + h.nodeCount * sizeof(StaticOcclusionNode))
    throw InputError(path + ": truncated (" + std::to_string(h.nodeCount) + " nodes announced)");
  in.seekg(sizeof h);
  so.nodes_.resize(h.nodeCount);
  if (!in.read(reinterpret_cast<char*>(so.nodes_.data()), std::streamsize(h.nodeCount * sizeof(StaticOcclusionNode))))
    throw InputError(path + ": truncated (" + std::to_string(h.nodeCount) + " nodes announced)");
  const uint32_t camMask = h.cameraCount == 32 ? 0xffffffffu : ((1u << h.cameraCount) - 1);
  for (size_t i = 0; i < so.nodes_.size(); ++i) {
    const auto& n = so.nodes_[i];
    if (n.firstChild && (n.firstChild <= i || uint64_t(n.firstChild) + 8 > h.nodeCount))
      throw InputError(path + ": node " + std::to_string(i) + " has children out of range");
    if ((n.partial | n.full) & ~camMask || (n.full & ~n.partial))
      throw InputError(path + ": node " + std::to_string(i) + " has inconsistent camera bits");
  }
  return so;
}

}  // namespace hg

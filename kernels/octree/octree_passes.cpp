// The octree family's host side: camera table and pyramid packing, and the frame graph that runs
// the levels.
#include <bit>
#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "octree/octree.h"
#include "octree/octree_core.h"

namespace hg {

OctreeInputs::OctreeInputs(const std::vector<Camera>& cameras, const OctreeGrid& grid)
    : cameras_(uint32_t(cameras.size())), grid_(grid) {
  if (cameras.empty()) throw InputError("octree: no cameras");
  if (cameras.size() > HG_OCT_MAX_CAMERAS)
    throw InputError("octree: " + std::to_string(cameras.size()) + " cameras, at most " +
                     std::to_string(HG_OCT_MAX_CAMERAS));
  if (grid.maxDepth < 1 || grid.maxDepth > HG_OCT_MAX_DEPTH)
    throw InputError("octree depth must be 1.." + std::to_string(HG_OCT_MAX_DEPTH));
  if (!((grid.hi - grid.lo).array() > 0).all()) throw InputError("octree: empty cell");
  grid_.unknownDepth = std::min(grid.unknownDepth, grid.maxDepth);
  const Eigen::Vector3d s = (grid.hi - grid.lo) / double(1u << grid.maxDepth);
  table_.assign(size_t(cameras_) * HG_OCT_CAM_WORDS, 0);
  uint32_t offset = 0;
  for (uint32_t c = 0; c < cameras_; ++c) {
    const Camera& cam = cameras[c];
    if (cam.hasDistortion()) throw InputError("octree: camera " + cam.name + " has lens distortion; undistort first");
    layouts_.emplace_back(cam.width, cam.height);
    const QuadtreeLayout& L = layouts_.back();
    if (L.levelCount() > HG_OCT_MAX_LEVELS) throw InputError("octree: camera " + cam.name + " image too large");
    // Homogeneous image point of grid point g: K (R (lo + s g) + t).
    const Eigen::Matrix3d K = cam.cameraMatrix();
    const Eigen::Matrix3d A = K * cam.R * s.asDiagonal();
    const Eigen::Vector3d b = K * (cam.R * grid.lo + cam.t);
    uint32_t* e = &table_[size_t(c) * HG_OCT_CAM_WORDS];
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) e[HG_OCT_CAM_PROJ + 4 * row + col] = std::bit_cast<uint32_t>(float(A(row, col)));
      e[HG_OCT_CAM_PROJ + 4 * row + 3] = std::bit_cast<uint32_t>(float(b(row)));
    }
    e[HG_OCT_CAM_WIDTH] = cam.width;
    e[HG_OCT_CAM_HEIGHT] = cam.height;
    e[HG_OCT_CAM_LEVELS] = L.levelCount();
    e[HG_OCT_CAM_SIL] = offset;
    e[HG_OCT_CAM_ROBOT_OFF] = offset + L.words();
    offset += 2 * L.words();
    for (uint32_t l = 0; l < L.levelCount(); ++l) {
      const QuadtreeLevel& q = L.level(l);
      uint32_t* le = e + HG_OCT_CAM_LEVEL + 5 * l;
      le[0] = q.width, le[1] = q.height, le[2] = q.pitch, le[3] = q.offset, le[4] = q.plane;
    }
  }
  words_ = offset;
  sil_.assign(cameras_, nullptr);
  robot_.assign(cameras_, nullptr);
}

void OctreeInputs::set(uint32_t c, const QuadtreePyramid* silhouette, const QuadtreePyramid* robot) {
  if (c >= cameras_) throw InputError("octree: no camera " + std::to_string(c));
  uint32_t* e = &table_[size_t(c) * HG_OCT_CAM_WORDS];
  auto check = [&](const QuadtreePyramid& p, const char* what) {
    if (!(p.layout() == layouts_[c]))
      throw InputError("octree: camera " + std::to_string(c) + "'s " + what + " pyramid is " +
                       std::to_string(p.layout().width()) + "x" + std::to_string(p.layout().height()) +
                       ", not its image size " + std::to_string(layouts_[c].width()) + "x" +
                       std::to_string(layouts_[c].height()));
  };
  e[HG_OCT_CAM_FLAGS] = 0;
  sil_[c] = robot_[c] = nullptr;
  if (!silhouette) return;
  check(*silhouette, "silhouette");
  if (robot) check(*robot, "robot");
  sil_[c] = silhouette;
  robot_[c] = robot;
  e[HG_OCT_CAM_FLAGS] = HG_OCT_CAM_PRESENT | (robot ? HG_OCT_CAM_ROBOT : 0u);
}

void OctreeInputs::packPyramids(uint32_t* dst) const {
  for (uint32_t c = 0; c < cameras_; ++c) {
    if (!sil_[c]) continue;  // an absent camera's words are never read
    const uint32_t* e = &table_[size_t(c) * HG_OCT_CAM_WORDS];
    std::copy(sil_[c]->words().begin(), sil_[c]->words().end(), dst + e[HG_OCT_CAM_SIL]);
    if (!robot_[c]) continue;
    std::copy(robot_[c]->words().begin(), robot_[c]->words().end(), dst + e[HG_OCT_CAM_ROBOT_OFF]);
    // The kernels ask "did a silhouette or robot pixel change here" in one walk: the robot's
    // change flags are merged into the silhouette pyramid's change plane.
    for (uint32_t l = 0; l < layouts_[c].levelCount(); ++l) {
      const QuadtreeLevel& q = layouts_[c].level(l);
      uint32_t* to = dst + e[HG_OCT_CAM_SIL] + q.offset + 2 * q.plane;
      const uint32_t* from = robot_[c]->words().data() + q.offset + 2 * q.plane;
      for (uint32_t i = 0; i < q.plane; ++i) to[i] |= from[i];
    }
  }
}

std::vector<uint32_t> OctreeInputs::packedPyramids() const {
  std::vector<uint32_t> out(words_, 0);
  packPyramids(out.data());
  return out;
}

bool OctreeInputs::present(uint32_t c) const {
  return (table_.at(size_t(c) * HG_OCT_CAM_WORDS + HG_OCT_CAM_FLAGS) & HG_OCT_CAM_PRESENT) != 0;
}

OctreeLevelParams OctreeInputs::params(uint32_t depth, uint32_t capacity, uint32_t items) const {
  OctreeLevelParams p{};
  p.depth = depth;
  p.maxDepth = grid_.maxDepth;
  p.unknownDepth = grid_.unknownDepth;
  p.cameras = cameras_;
  p.capacity = capacity;
  p.items = items;
  return p;
}

struct OctreeKernels::Graph {
  explicit Graph(Device& d) : graph(d) {}
  FrameGraph graph;
  ResourceHandle cam, pyr, sta, work, tree;  // as created
  ResourceHandle camV, pyrV, staV;           // the versions the levels read
  const OctreeInputs* inputs = nullptr;
  bool staticsUploaded = false;
  bool upload = true;          // the tree buffer is new: tree0 (and ring0) go in first
  bool bare = true;            // ... and holds a bare root: the frame checks every node afresh
  std::vector<uint32_t> work0;  // the work list's header and the root's item
  std::vector<uint32_t> tree0;  // header and nodes of a new tree buffer
  std::vector<uint32_t> ring0;  // its free blocks, from the ring's start
  std::vector<uint32_t> staging;  // the packed pyramids, where the buffer is not host memory
};

OctreeKernels::OctreeKernels(Device& device, const OctreeInputs& shape, OctreeStaticNodes statics, uint32_t capacity)
    : device_(device),
      statics_(std::move(statics)),
      capacity_(std::max(capacity ? capacity : 1u << std::min(2 * shape.grid().maxDepth + 4, 24u), 64u)) {
  if (statics_.empty()) statics_.assign(3, 0);
  if (statics_.size() % 3) throw InputError("octree: static occlusion nodes are 3 words each");
  build(shape);
}

OctreeKernels::~OctreeKernels() = default;

FrameGraph& OctreeKernels::graph() { return g_->graph; }

void OctreeKernels::build(const OctreeInputs& shape) {
  g_ = std::make_unique<Graph>(device_);
  Graph& g = *g_;
  FrameGraph& fg = g.graph;
  // Pool, then the ring of free blocks; every node of a frame is at most one item.
  const size_t treeBytes = (size_t(octRingBase(capacity_)) + octRingBlocks(capacity_)) * 4;
  const size_t workBytes = (size_t(HG_OCT_WH_WORDS) + size_t(HG_OCT_ITEM_WORDS) * workItems()) * 4;
  g.cam = fg.createPersistent("octree.cameras", shape.cameraTable().size() * 4);
  // On the CPU backend the pyramids are packed straight into the buffer (no staging copy).
  g.pyr = fg.createPersistent("octree.pyramids", std::max<size_t>(shape.pyramidWords(), 1) * 4,
                              device_.kind() == BackendKind::Cpu ? BufferUsage::HostVisible : BufferUsage::DeviceLocal);
  g.sta = fg.createPersistent("octree.statics", statics_.size() * 4);
  // Both written before they are read (the frame's first pass uploads the headers and root):
  // untouched pages of a large pool cost nothing.
  g.work = fg.createPersistent("octree.work", workBytes, BufferUsage::DeviceLocal, BufferContents::Undefined);
  // The CPU backend's buffers are host memory either way; a host-visible tree is read in place.
  g.tree = fg.createPersistent("octree.tree", treeBytes,
                               device_.kind() == BackendKind::Cpu ? BufferUsage::HostVisible : BufferUsage::DeviceLocal,
                               BufferContents::Undefined);
  fg.addPass(
      "octree.upload",
      [&](PassBuilder& b) {
        g.camV = b.write(g.cam, AccessTransferWrite);
        g.pyrV = b.write(g.pyr, AccessTransferWrite);
        // Uploaded once; a persistent buffer keeps it.
        g.staV = b.readWrite(g.sta, AccessTransferWrite | AccessShaderRead);
      },
      [this, &g](PassContext& ctx) {
        ctx.upload(g.camV, g.inputs->cameraTable().data(), g.inputs->cameraTable().size() * 4);
        if (g.inputs->pyramidWords() > 0) {
          // Written while recording: execute() has waited for the previous frame, so no
          // kernel reads the buffer now.
          if (auto* mapped = static_cast<uint32_t*>(ctx.buffer(g.pyrV).mapped())) {
            g.inputs->packPyramids(mapped);
          } else {
            g.staging.resize(g.inputs->pyramidWords());
            g.inputs->packPyramids(g.staging.data());
            ctx.upload(g.pyrV, g.staging.data(), g.staging.size() * 4);
          }
        }
        if (!g.staticsUploaded) {
          ctx.upload(g.staV, statics_.data(), statics_.size() * 4);
          g.staticsUploaded = true;
        }
      });
  const uint32_t maxDepth = shape.grid().maxDepth;
  fg.addPass(
      "octree.levels",
      [&](PassBuilder& b) {
        b.read(g.camV);
        b.read(g.pyrV);
        b.read(g.staV);
        const AccessMask rw = AccessTransferWrite | AccessShaderRead | AccessShaderWrite;
        g.work = b.readWrite(g.work, rw | AccessIndirectRead);
        g.tree = b.readWrite(g.tree, rw);
        b.kernel("octree.check");
        b.kernel("octree.scan");
        b.kernel("octree.emit");
        b.sideEffect();
      },
      [this, &g, maxDepth](PassContext& ctx) {
        const ResourceHandle w = g.work, t = g.tree, cam = g.camV, pyr = g.pyrV, sta = g.staV;
        const AccessMask all = AccessShaderRead | AccessShaderWrite | AccessIndirectRead;
        ctx.upload(w, g.work0.data(), g.work0.size() * 4);
        ctx.barrier(w, AccessTransferWrite, all);
        if (g.upload) {
          ctx.upload(t, g.tree0.data(), g.tree0.size() * 4);
          if (!g.ring0.empty()) ctx.upload(t, g.ring0.data(), g.ring0.size() * 4, size_t(octRingBase(capacity_)) * 4);
          ctx.barrier(t, AccessTransferWrite, AccessShaderRead | AccessShaderWrite);
          g.upload = false;
        }
        // Every pass of a level reads what the one before wrote to both buffers.
        auto settle = [&] {
          ctx.barrier(w, AccessShaderWrite, all);
          ctx.barrier(t, AccessShaderWrite, AccessShaderRead | AccessShaderWrite);
        };
        for (uint32_t d = 0; d <= maxDepth; ++d) {
          const OctreeLevelParams p = g.inputs->params(d, capacity_, workItems());
          const size_t args = (HG_OCT_WH_ARGS + 3 * d) * 4;
          ctx.dispatchIndirect("octree.check", w, args, {cam, pyr, sta, w, t}, p);
          settle();
          ctx.dispatch("octree.scan", Groups{1, 1, 1}, {cam, pyr, sta, w, t}, p);
          if (d == maxDepth) break;  // the deepest level's scan only counts and settles the pool
          settle();
          ctx.dispatchIndirect("octree.emit", w, args, {cam, pyr, sta, w, t}, p);
          settle();
        }
      });
  fg.compile();
}

void OctreeKernels::grow(const OctreeInputs& inputs) {
  // The whole tree buffer as it is, then its nodes and free blocks into a pool twice as large
  // (the ring starts over at 0: its position depends on the capacity).
  Buffer& buf = g_->graph.persistentBuffer(g_->tree);
  const size_t words = octRingBase(capacity_) + octRingBlocks(capacity_);
  std::vector<uint32_t> old(words);
  if (const auto* mapped = static_cast<const uint32_t*>(buf.mapped()))
    std::copy(mapped, mapped + words, old.begin());
  else
    device_.download(buf, 0, old.data(), words * 4);
  const uint32_t head = old[HG_OCT_H_HEAD], free = old[HG_OCT_H_FREE], blocks = octRingBlocks(capacity_);
  const uint32_t* ring = old.data() + octRingBase(capacity_);
  capacity_ *= 2;
  build(inputs);
  g_->tree0.assign(old.begin(), old.begin() + HG_OCT_HEADER_WORDS + size_t(HG_OCT_NODE_WORDS) * old[HG_OCT_H_EXTENT]);
  g_->tree0[HG_OCT_H_HEAD] = 0;
  g_->ring0.resize(free);
  for (uint32_t i = 0; i < free; ++i) g_->ring0[i] = ring[(head + i) % blocks];
  g_->bare = false;
}

std::span<const uint32_t> OctreeKernels::run(const OctreeInputs& inputs, bool force) {
  // A frame needs room for the blocks in use and those it takes (the blocks it releases are
  // free only from the next frame on). A pool that would not hold twice what the last frame
  // took grows first, keeping its tree.
  if (!g_->upload && capacity_ < HG_OCT_MAX_NODES && uint64_t(inUse_) + 16ull * taken_ + capacity_ / 16 > capacity_) {
    grow(inputs);
  }
  for (int attempt = 0;; ++attempt) {
    Graph& g = *g_;
    g.inputs = &inputs;
    // Level 0 is the root's item, one workgroup. A bare root has no node to compare with, so
    // every node of the frame votes afresh.
    g.work0.assign(HG_OCT_WH_WORDS + HG_OCT_ITEM_WORDS, 0);
    g.work0[HG_OCT_WH_COUNT] = 1;
    g.work0[HG_OCT_WH_ARGS] = 1, g.work0[HG_OCT_WH_ARGS + 1] = 1, g.work0[HG_OCT_WH_ARGS + 2] = 1;
    uint32_t* root = &g.work0[HG_OCT_WH_WORDS];
    root[HG_OCT_I_ZF] = (force ? HG_OCT_F_FORCE : 0u) | (g.bare ? HG_OCT_F_FRESH | HG_OCT_F_FORCE : 0u);
    root[HG_OCT_I_CAND] = 0xFFFFFFFFu;  // any camera may have changed
    if (g.bare) {
      g.tree0.assign(HG_OCT_HEADER_WORDS + HG_OCT_NODE_WORDS, 0);
      g.tree0[HG_OCT_H_NODES] = 1;
      g.tree0[HG_OCT_H_EXTENT] = 1;
      g.tree0[HG_OCT_HEADER_WORDS + HG_OCT_N_RESULT] = HG_OCT_UNKNOWN;
      g.tree0[HG_OCT_HEADER_WORDS + HG_OCT_N_VOTES] = HG_OCT_VOTES_NONE;
      g.ring0.clear();
      g.bare = false;
    }
    g.graph.execute();
    deviceMs_ = 0;
    for (const auto& t : g.graph.passTimings()) deviceMs_ += t.gpuNs * 1e-6;
    Buffer& buf = g.graph.persistentBuffer(g.tree);
    const auto* mapped = static_cast<const uint32_t*>(buf.mapped());
    uint32_t header[HG_OCT_HEADER_WORDS];
    if (mapped)
      std::copy(mapped, mapped + HG_OCT_HEADER_WORDS, header);
    else
      device_.download(buf, 0, header, sizeof header);
    if (!header[HG_OCT_H_OVERFLOW]) {
      inUse_ = header[HG_OCT_H_NODES];
      taken_ = header[HG_OCT_H_TAKEN];
      const size_t words = HG_OCT_HEADER_WORDS + size_t(HG_OCT_NODE_WORDS) * header[HG_OCT_H_EXTENT];
      if (mapped) return view_ = {mapped, words};
      // Grown without shrinking first, so that the download is the only pass over the memory.
      if (tree_.size() < words) tree_.resize(words);
      device_.download(buf, 0, tree_.data(), words * 4);
      return view_ = {tree_.data(), words};
    }
    // Too many nodes after all: a larger pool, and this frame checked anew (the tree is
    // half-updated, so it cannot be kept).
    if (capacity_ >= HG_OCT_MAX_NODES) throw DeviceError("octree: more than " + std::to_string(HG_OCT_MAX_NODES) + " nodes");
    capacity_ *= 2;
    build(inputs);
    force = true;
  }
}

}  // namespace hg

// The octree family's host side: camera table and pyramid packing, and the frame graph that runs
// the levels.
#include <bit>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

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
    e[HG_OCT_CAM_ABSTAIN_OFF] = offset + 2 * L.words();
    offset += 3 * L.words();
    for (uint32_t l = 0; l < L.levelCount(); ++l) {
      const QuadtreeLevel& q = L.level(l);
      uint32_t* le = e + HG_OCT_CAM_LEVEL + 5 * l;
      le[0] = q.width, le[1] = q.height, le[2] = q.pitch, le[3] = q.offset, le[4] = q.plane;
    }
  }
  words_ = offset;
  sil_.assign(cameras_, nullptr);
  robot_.assign(cameras_, nullptr);
  abstain_.assign(cameras_, nullptr);
}

void OctreeInputs::set(uint32_t c, const QuadtreePyramid* silhouette, const QuadtreePyramid* robot,
                       const QuadtreePyramid* abstain) {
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
  sil_[c] = robot_[c] = abstain_[c] = nullptr;
  if (!silhouette) return;
  check(*silhouette, "silhouette");
  if (robot) check(*robot, "robot");
  if (abstain) check(*abstain, "abstention");
  sil_[c] = silhouette;
  robot_[c] = robot;
  abstain_[c] = abstain;
  e[HG_OCT_CAM_FLAGS] = HG_OCT_CAM_PRESENT | (robot ? HG_OCT_CAM_ROBOT : 0u) | (abstain ? HG_OCT_CAM_ABSTAIN : 0u);
}

void OctreeInputs::setWithDeviceRobot(uint32_t c, const QuadtreePyramid* silhouette, const QuadtreePyramid* abstain) {
  set(c, silhouette, nullptr, abstain);
  if (silhouette) table_[size_t(c) * HG_OCT_CAM_WORDS + HG_OCT_CAM_FLAGS] |= HG_OCT_CAM_ROBOT;
}

void OctreeInputs::packPyramids(uint32_t* dst) const {
  for (uint32_t c = 0; c < cameras_; ++c) {
    if (!sil_[c]) continue;  // an absent camera's words are never read
    const uint32_t* e = &table_[size_t(c) * HG_OCT_CAM_WORDS];
    std::copy(sil_[c]->words().begin(), sil_[c]->words().end(), dst + e[HG_OCT_CAM_SIL]);
    // The kernels ask "did a silhouette, robot or abstention pixel change here" in one walk: the
    // others' change flags are merged into the silhouette pyramid's change plane.
    const std::pair<const QuadtreePyramid*, uint32_t> extra[2] = {{robot_[c], e[HG_OCT_CAM_ROBOT_OFF]},
                                                                  {abstain_[c], e[HG_OCT_CAM_ABSTAIN_OFF]}};
    for (const auto& [pyramid, offset] : extra) {
      if (!pyramid) continue;
      std::copy(pyramid->words().begin(), pyramid->words().end(), dst + offset);
      for (uint32_t l = 0; l < layouts_[c].levelCount(); ++l) {
        const QuadtreeLevel& q = layouts_[c].level(l);
        uint32_t* to = dst + e[HG_OCT_CAM_SIL] + q.offset + 2 * q.plane;
        const uint32_t* from = pyramid->words().data() + q.offset + 2 * q.plane;
        for (uint32_t i = 0; i < q.plane; ++i) to[i] |= from[i];
      }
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

uint32_t OctreeInputs::flags(uint32_t c) const { return table_.at(size_t(c) * HG_OCT_CAM_WORDS + HG_OCT_CAM_FLAGS); }

bool OctreePresence::changed(const OctreeInputs& inputs) {
  bool changed = last_.size() != inputs.cameraCount();
  last_.resize(inputs.cameraCount(), 0);
  for (uint32_t c = 0; c < inputs.cameraCount(); ++c) {
    changed |= last_[c] != inputs.flags(c);
    last_[c] = inputs.flags(c);
  }
  return changed;
}

OctreeLevelParams OctreeInputs::params(uint32_t depth, uint32_t capacity, uint32_t items) const {
  OctreeLevelParams p{};
  p.depth = depth;
  p.maxDepth = grid_.maxDepth;
  p.unknownDepth = grid_.unknownDepth;
  p.cameras = cameras_;
  p.capacity = capacity;
  p.items = items;
  p.freeVotes = std::max(1u, grid_.freeVotes);
  p.majority = grid_.freeMajority ? 1 : 0;
  p.budget = grid_.nodeBudget;
  return p;
}

// The host's records and the kernels' word offsets describe one layout.
static_assert(sizeof(OctreeTreeHeader) == HG_OCT_HEADER_WORDS * 4);
static_assert(offsetof(OctreeTreeHeader, nodes) == HG_OCT_H_NODES * 4);
static_assert(offsetof(OctreeTreeHeader, overflow) == HG_OCT_H_OVERFLOW * 4);
static_assert(offsetof(OctreeTreeHeader, extent) == HG_OCT_H_EXTENT * 4);
static_assert(offsetof(OctreeTreeHeader, ringHead) == HG_OCT_H_HEAD * 4);
static_assert(offsetof(OctreeTreeHeader, ringFree) == HG_OCT_H_FREE * 4);
static_assert(offsetof(OctreeTreeHeader, blocks) == HG_OCT_H_BLOCKS * 4);
static_assert(offsetof(OctreeTreeHeader, taken) == HG_OCT_H_TAKEN * 4);
static_assert(offsetof(OctreeTreeHeader, coarse) == HG_OCT_H_COARSE * 4);
static_assert(offsetof(OctreeTreeHeader, levels) == HG_OCT_H_STATS * 4);
static_assert(sizeof(OctreeLevelStats) == HG_OCT_STAT_WORDS * 4);
static_assert(offsetof(OctreeLevelStats, checked) == HG_OCT_S_CHECKED * 4);
static_assert(offsetof(OctreeLevelStats, kept) == HG_OCT_S_KEPT * 4);
static_assert(offsetof(OctreeLevelStats, changed) == HG_OCT_S_CHANGED * 4);
static_assert(offsetof(OctreeLevelStats, leaves) == HG_OCT_S_LEAVES * 4);
static_assert(offsetof(OctreeLevelStats, occupied) == HG_OCT_S_OCCUPIED * 4);
static_assert(offsetof(OctreeLevelStats, unknown) == HG_OCT_S_UNKNOWN * 4);
static_assert(offsetof(OctreeLevelStats, fresh) == HG_OCT_S_NEW * 4);
static_assert(offsetof(OctreeLevelStats, splitMixed) == HG_OCT_S_SPLIT_MIXED * 4);
static_assert(offsetof(OctreeLevelStats, splitVisibility) == HG_OCT_S_SPLIT_VIS * 4);
static_assert(offsetof(OctreeLevelStats, pruned) == HG_OCT_S_PRUNED * 4);
static_assert(offsetof(OctreeLevelStats, early) == HG_OCT_S_EARLY * 4);
static_assert(offsetof(OctreeLevelStats, cameraChanged) == HG_OCT_S_CAMERA * 4);
static_assert(HG_OCT_B_CAM_SHIFT + HG_OCT_STAT_CAMERAS == HG_OCT_STAT_BITS && HG_OCT_STAT_BITS + 2u <= 32u);
static_assert(HG_OCT_S_CAMERA - HG_OCT_S_NEW == 5 && (1u << (9 + 5)) == (1u << HG_OCT_B_CAM_SHIFT));
static_assert(HG_OCT_B_NEW == 1u << 9);
static_assert(sizeof(OctreeWorkItem) == HG_OCT_ITEM_WORDS * 4);
static_assert(offsetof(OctreeWorkItem, node) == HG_OCT_I_NODE * 4);
static_assert(offsetof(OctreeWorkItem, xy) == HG_OCT_I_XY * 4);
static_assert(offsetof(OctreeWorkItem, zf) == HG_OCT_I_ZF * 4);
static_assert(offsetof(OctreeWorkItem, staticNode) == HG_OCT_I_STATIC * 4);
static_assert(offsetof(OctreeWorkItem, candidates) == HG_OCT_I_CAND * 4);
static_assert(offsetof(OctreeWorkItem, next) == HG_OCT_I_NEXT * 4);
static_assert(offsetof(OctreeWorkItem, action) == HG_OCT_I_ACT * 4);
static_assert(sizeof(OctreeNodeRecord) == HG_OCT_NODE_WORDS * 4);
static_assert(offsetof(OctreeNodeRecord, firstChild) == HG_OCT_N_CHILD * 4);
static_assert(offsetof(OctreeNodeRecord, result) == HG_OCT_N_RESULT * 4);
static_assert(offsetof(OctreeNodeRecord, votes) == HG_OCT_N_VOTES * 4);

// ---------------------------------------------------------------- OctreePool

OctreePool::OctreePool(Device& device, const OctreeInputs& shape, OctreeStaticNodes statics, uint32_t capacity,
                       uint32_t workItems, uint32_t maxCapacity)
    : device_(device),
      statics_(std::move(statics)),
      maxDepth_(shape.grid().maxDepth),
      maxCapacity_(maxCapacity ? std::min(maxCapacity, uint32_t(HG_OCT_MAX_NODES)) : HG_OCT_MAX_NODES),
      capacity_(std::max(capacity ? capacity : 1u << std::min(2 * shape.grid().maxDepth + 4, 24u), 64u)),
      workItems_(std::min(workItems ? std::max(workItems, 2u) : capacity_ / 4 + 4096, capacity_ + 1)),
      hostMemory_(device.hostMemory()) {
  if (statics_.empty()) statics_.assign(3, 0);
  if (statics_.size() % 3) throw InputError("octree: static occlusion nodes are 3 words each");
  staticsBuf_ = device_.createBuffer({statics_.size() * 4, BufferUsage::DeviceLocal, "octree.statics"});
  device_.upload(*staticsBuf_, 0, statics_.data(), statics_.size() * 4);
  allocate();
}

OctreePool::~OctreePool() = default;

size_t OctreePool::treeWords() const { return octRingBase(capacity_); }

void OctreePool::allocate() {
  // Pool, then the ring of free blocks; every node of a frame is at most one item. Both are
  // written before they are read (octree.begin uploads the headers and the root), so a large
  // pool's untouched pages cost nothing on a host-memory device.
  const size_t treeBytes = (size_t(octRingBase(capacity_)) + octRingBlocks(capacity_)) * 4;
  // In host memory the tree is read in place; elsewhere it is downloaded.
  treeBuf_ = device_.createBuffer(
      {treeBytes, hostMemory_ ? BufferUsage::HostVisible : BufferUsage::DeviceLocal, "octree.tree"});
  if (graph_) graph_->replaceImported(treeH_, treeBuf_);
  allocateWork();
}

void OctreePool::allocateWork() {
  const size_t workBytes = (size_t(HG_OCT_WH_WORDS) + size_t(HG_OCT_ITEM_WORDS) * workItems_) * 4;
  work_ = device_.createBuffer({workBytes, BufferUsage::DeviceLocal, "octree.work"});
  if (graph_) graph_->replaceImported(workH_, work_);
}

void OctreePool::grow() {
  // The whole tree buffer as it is, then its nodes and free blocks into a pool twice as large
  // (the ring starts over at 0: its position depends on the capacity).
  const size_t words = octRingBase(capacity_) + octRingBlocks(capacity_);
  std::vector<uint32_t> old(words);
  if (const auto* mapped = static_cast<const uint32_t*>(treeBuf_->mapped())) {
    std::copy(mapped, mapped + words, old.begin());
  } else {
    device_.download(*treeBuf_, 0, old.data(), words * 4);
    ++extraTransfers_;
  }
  OctreeTreeHeader h = octreeHeader(old);
  const uint32_t head = h.ringHead, free = h.ringFree, blocks = octRingBlocks(capacity_);
  const uint32_t* ring = old.data() + octRingBase(capacity_);
  capacity_ *= 2;
  workItems_ = std::min(workItems_, capacity_ + 1);
  allocate();
  tree0_.assign(old.begin(), old.begin() + octreeWords(h.extent));
  h.ringHead = 0;
  std::memcpy(tree0_.data(), &h, sizeof h);
  ring0_.resize(free);
  for (uint32_t i = 0; i < free; ++i) ring0_[i] = ring[(head + i) % blocks];
  upload_ = true;
  bare_ = false;
}

uint32_t OctreePool::budget(uint32_t configured) const {
  if (capBudget_ == 0) return configured;
  return configured == 0 ? capBudget_ : std::min(configured, capBudget_);
}

void OctreePool::beginFrame(bool force) {
  extraTransfers_ = 0;
  // A frame the budget left coarse is followed by one that checks every node: its coarse
  // leaves have no changed pixel to make the next frame look at them again.
  force = force || coarse_ != 0;
  // A frame needs room for the blocks in use and those it takes (the blocks it releases are
  // free only from the next frame on). A pool that would not hold twice what the last frame
  // took grows first, keeping its tree.
  if (!upload_ && capacity_ < maxCapacity_ && uint64_t(inUse_) + 16ull * taken_ + capacity_ / 16 > capacity_) grow();
  // The work list likewise: a frame's items are at most the nodes in use and 8 for every block it
  // takes, so it holds twice the last frame's splits beyond the nodes in use.
  const uint64_t items = std::min<uint64_t>(uint64_t(inUse_) + 16ull * taken_ + 4096, uint64_t(capacity_) + 1);
  if (!upload_ && items > workItems_) {
    workItems_ = uint32_t(std::min<uint64_t>(2 * items, uint64_t(capacity_) + 1));
    allocateWork();
  }
  // Level 0 is the root's item, one workgroup. A bare root has no node to compare with, so
  // every node of the frame votes afresh.
  work0_.assign(HG_OCT_WH_WORDS + HG_OCT_ITEM_WORDS, 0);
  work0_[HG_OCT_WH_SPLIT] = maxDepth_;
  work0_[HG_OCT_WH_ROOM] = ~0u;
  work0_[HG_OCT_WH_COUNT] = 1;
  work0_[HG_OCT_WH_ARGS] = 1, work0_[HG_OCT_WH_ARGS + 1] = 1, work0_[HG_OCT_WH_ARGS + 2] = 1;
  OctreeWorkItem root{};
  root.zf = (force ? HG_OCT_F_FORCE : 0u) | (bare_ ? HG_OCT_F_FRESH | HG_OCT_F_FORCE : 0u);
  root.candidates = (1u << HG_OCT_MASK_CAMERAS) - 1u;  // any camera may have changed
  root.next = HG_OCT_VOTES_NONE;  // a root takes over no votes
  std::memcpy(&work0_[HG_OCT_WH_WORDS], &root, sizeof root);
  if (bare_) {
    // A bare root: one node in use, unknown, with no camera's vote.
    OctreeTreeHeader h{};
    h.nodes = 1;
    h.extent = 1;
    const OctreeNodeRecord root{0, HG_OCT_UNKNOWN, HG_OCT_VOTES_NONE};
    tree0_.assign(octreeWords(1), 0);
    std::memcpy(tree0_.data(), &h, sizeof h);
    std::memcpy(tree0_.data() + HG_OCT_HEADER_WORDS, &root, sizeof root);
    ring0_.clear();
    bare_ = false;
    extent_ = 1, taken_ = 0;
  }
  if (!hostMemory_) {
    // The frame's own download covers the nodes the tree can reach unless it grows much faster
    // than the last frame did; endFrame() fetches the rest, if any.
    const uint64_t nodes = uint64_t(extent_) + extent_ / 4 + 16ull * taken_ + 4096;
    readbackWords_ = std::min<uint64_t>(treeWords(), octreeWords(uint32_t(std::min<uint64_t>(nodes, capacity_))));
    if (readback_.size() < readbackWords_) readback_.resize(readbackWords_);
  }
}

bool OctreePool::endFrame() {
  const auto* mapped = static_cast<const uint32_t*>(treeBuf_->mapped());
  const OctreeTreeHeader header = octreeHeader({hostMemory_ ? mapped : readback_.data(), HG_OCT_HEADER_WORDS});
  if (header.overflow) {
    // Too many nodes (HG_OCT_OVER_POOL) or items (HG_OCT_OVER_WORK) after all: a larger pool or
    // work list, and the frame checked anew (the tree is half-updated, so it cannot be kept).
    // The largest pool that is full (or whose work list, as long as the pool, is) runs the frame
    // again under a node budget that fits it: the nodes a frame splits are at most the budget,
    // each adds 8 nodes and 8 items, so a sixteenth of the pool leaves room for the tree the
    // frame replaces. Coarser but conservative; halved while frames still overflow.
    bool budget = false;
    if (header.overflow & HG_OCT_OVER_POOL) {
      if (capacity_ >= maxCapacity_) {
        budget = true;
      } else {
        capacity_ *= 2;
        allocate();
      }
    }
    if (header.overflow & HG_OCT_OVER_WORK) {
      if (workItems_ > capacity_) {
        if (capacity_ < maxCapacity_)
          throw DeviceError("octree: a work list of " + std::to_string(workItems_) + " items overflowed");
        budget = true;
      } else {
        workItems_ = std::min(2 * workItems_, capacity_ + 1);
        allocateWork();
      }
    }
    if (budget) {
      capBudget_ = capBudget_ ? capBudget_ / 2 : capacity_ / 16;
      if (capBudget_ < 64)
        throw DeviceError("octree: more than " + std::to_string(capacity_) + " nodes even under a budget");
    }
    upload_ = bare_ = true;
    return false;
  }
  inUse_ = header.nodes;
  taken_ = header.taken;
  extent_ = header.extent;
  coarse_ = header.coarse;
  // The pool's own budget ends with the first frame that stays within it.
  if (coarse_ == 0) capBudget_ = 0;
  const size_t words = octreeWords(extent_);
  if (hostMemory_) {
    view_ = {mapped, words};
    return true;
  }
  if (words > readbackWords_) {
    // Grown without shrinking first, so that the download is the only pass over the memory.
    if (readback_.size() < words) readback_.resize(words);
    device_.download(*treeBuf_, readbackWords_ * 4, readback_.data() + readbackWords_, (words - readbackWords_) * 4);
    ++extraTransfers_;
  }
  view_ = {readback_.data(), words};
  return true;
}

// ---------------------------------------------------------------- passes

void addOctreePasses(FrameGraph& g, OctreePool& pool, ResourceHandle cam, ResourceHandle pyr, const OctreeInputs& shape) {
  pool.graph_ = &g;
  const ResourceHandle sta = g.import("octree.statics", pool.staticsBuf_);
  pool.workH_ = g.import("octree.work", pool.work_);
  pool.treeH_ = g.import("octree.tree", pool.treeBuf_);
  ResourceHandle w = pool.workH_, t = pool.treeH_;
  g.addPass(
      "octree.begin",
      [&](PassBuilder& b) {
        w = b.write(w, AccessTransferWrite);
        t = b.readWrite(t, AccessTransferWrite);
      },
      [&pool, w, t](PassContext& ctx) {
        ctx.upload(w, pool.work0_.data(), pool.work0_.size() * 4);
        if (!pool.upload_) return;
        ctx.upload(t, pool.tree0_.data(), pool.tree0_.size() * 4);
        if (!pool.ring0_.empty())
          ctx.upload(t, pool.ring0_.data(), pool.ring0_.size() * 4, size_t(octRingBase(pool.capacity_)) * 4);
        pool.upload_ = false;
      });
  const AccessMask rw = AccessShaderRead | AccessShaderWrite;
  const uint32_t maxDepth = shape.grid().maxDepth;
  for (uint32_t d = 0; d <= maxDepth; ++d) {
    const std::string level = "octree.d" + std::to_string(d);
    const size_t args = (HG_OCT_WH_ARGS + 3 * d) * 4;
    // check and emit run one invocation per item of the level, as many as the scan before
    // them counted (indirect dispatch); scan is one workgroup.
    for (const char* step : {"check", "scan", "emit"}) {
      const std::string kernel = std::string("octree.") + step;
      if (d == maxDepth && kernel == "octree.emit") break;  // the deepest level's scan only counts and settles the pool
      g.addPass(
          level + "." + step,
          [&](PassBuilder& b) {
            b.read(cam);
            b.read(pyr);
            b.read(sta);
            w = b.readWrite(w, rw | AccessIndirectRead);
            t = b.readWrite(t, rw);
            b.kernel(kernel);
          },
          [&pool, &shape, kernel, d, args, cam, pyr, sta, w, t](PassContext& ctx) {
            OctreeLevelParams p = shape.params(d, pool.capacity_, pool.workItems());
            p.budget = pool.budget(p.budget);
            if (kernel == "octree.scan")
              ctx.dispatch(kernel, Groups{1, 1, 1}, {cam, pyr, sta, w, t}, p);
            else
              ctx.dispatchIndirect(kernel, w, args, {cam, pyr, sta, w, t}, p);
          });
    }
  }
  if (pool.hostMemory_) return;  // read in place
  g.addPass(
      "octree.readback",
      [&](PassBuilder& b) {
        b.read(t, AccessTransferRead);
        b.sideEffect();
      },
      [&pool, t](PassContext& ctx) { ctx.download(t, pool.readback_.data(), pool.readbackWords_ * 4); });
}

ResourceHandle addOctreeRobotPass(FrameGraph& g, const std::string& prefix, const OctreeInputs& shape, uint32_t camera,
                                  ResourceHandle cam, ResourceHandle robot, ResourceHandle pyr) {
  uint32_t words = 0;
  for (uint32_t l = 0; l < shape.layout(camera).levelCount(); ++l) words += shape.layout(camera).level(l).plane;
  g.addPass(
      prefix,
      [&](PassBuilder& b) {
        b.read(cam);
        b.read(robot);
        pyr = b.readWrite(pyr);
        b.kernel("octree.robot");
      },
      [camera, words, cam, robot, pyr](PassContext& ctx) {
        const OctreeRobotParams p{camera, words, 0, 0};
        ctx.dispatch("octree.robot", Groups{(words + HG_OCT_ROBOT_LOCAL_X - 1) / HG_OCT_ROBOT_LOCAL_X, 1, 1},
                     {cam, robot, pyr}, p);
      });
  return pyr;
}

// ---------------------------------------------------------------- OctreeKernels

OctreeKernels::OctreeKernels(Device& device, const OctreeInputs& shape, OctreeStaticNodes statics, uint32_t capacity,
                             uint32_t workItems, uint32_t maxCapacity)
    : pool_(device, shape, std::move(statics), capacity, workItems, maxCapacity), graph_(device) {
  // In host memory the pyramids are packed straight into the buffer (no staging copy).
  const BufferUsage usage = device.hostMemory() ? BufferUsage::HostVisible : BufferUsage::DeviceLocal;
  cam_ = graph_.createPersistent("octree.cameras", shape.cameraTable().size() * 4, usage);
  pyr_ = graph_.createPersistent("octree.pyramids", std::max<size_t>(shape.pyramidWords(), 1) * 4, usage,
                                 BufferContents::Undefined);
  ResourceHandle camV, pyrV;
  graph_.addPass(
      "octree.upload",
      [&](PassBuilder& b) {
        camV = b.write(cam_, AccessTransferWrite);
        pyrV = b.write(pyr_, AccessTransferWrite);
      },
      // Lambdas are made before setup runs, so a pass's commands name what it writes over (the
      // graph accepts the version a write starts from as well as the one it makes).
      [this](PassContext& ctx) { uploadOctreeInputs(ctx, *inputs_, cam_, pyr_, staging_); });
  addOctreePasses(graph_, pool_, camV, pyrV, shape);
  graph_.compile();
}

OctreeKernels::~OctreeKernels() = default;

std::span<const uint32_t> OctreeKernels::run(const OctreeInputs& inputs, bool force) {
  inputs_ = &inputs;
  for (;;) {
    pool_.beginFrame(force);
    graph_.execute();
    deviceMs_ = 0;
    for (const auto& t : graph_.passTimings()) deviceMs_ += t.gpuNs * 1e-6;
    if (pool_.endFrame()) return pool_.tree();
    force = true;
  }
}

void uploadOctreeInputs(PassContext& ctx, const OctreeInputs& inputs, ResourceHandle cameras, ResourceHandle pyramids,
                        std::vector<uint32_t>& staging) {
  ctx.upload(cameras, inputs.cameraTable().data(), inputs.cameraTable().size() * 4);
  if (inputs.pyramidWords() == 0) return;
  // Written while recording: execute() has waited for the previous frame, so no kernel reads
  // the buffer now.
  if (auto* mapped = static_cast<uint32_t*>(ctx.buffer(pyramids).mapped())) {
    inputs.packPyramids(mapped);
  } else {
    staging.resize(inputs.pyramidWords());
    inputs.packPyramids(staging.data());
    ctx.upload(pyramids, staging.data(), staging.size() * 4);
  }
}

}  // namespace hg

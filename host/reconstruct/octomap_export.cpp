#include "host/reconstruct/octomap_export.h"

#include <sstream>

#include <octomap/OcTree.h>

#include <cmath>

#include "engine/error.h"
#include "engine/file_io.h"
#include "engine/quiet_stderr.h"

namespace hg {
namespace {

// Integer voxel range [lo, hi) per axis in OctoMap's key space.
struct KeyBox {
  int64_t lo[3], hi[3];
};

class Writer {
 public:
  explicit Writer(double res) : tree_(res), res_(res) {
    // OctoMap creates its root only through an update: the one voxel it sets lies inside the
    // cell, so a leaf written later covers it.
    tree_.updateNode(octomap::point3d(0, 0, 0), false);
    root_ = tree_.getRoot();
    depth_ = tree_.getTreeDepth();
    maxVal_ = int64_t(1) << (depth_ - 1);
  }

  // Sets every OctoMap voxel of `b` (metres) to `occupied`; `touching`: voxels the box touches,
  // else only voxels it contains.
  void set(const Box3& b, bool occupied, bool touching) {
    KeyBox k;
    for (int a = 0; a < 3; ++a) {
      const double lo = b.lo[a] / res_, hi = b.hi[a] / res_;
      const double eps = 1e-6;
      k.lo[a] = (touching ? int64_t(std::floor(lo + eps)) : int64_t(std::ceil(lo - eps))) + maxVal_;
      k.hi[a] = (touching ? int64_t(std::ceil(hi - eps)) : int64_t(std::floor(hi + eps))) + maxVal_;
      if (k.hi[a] <= k.lo[a]) return;
    }
    const float value = occupied ? tree_.getClampingThresMaxLog() : tree_.getClampingThresMinLog();
    recurse(root_, 0, {0, 0, 0}, k, value);
  }

  OctomapExport write(const std::string& path) {
    tree_.updateInnerOccupancy();
    tree_.prune();
    std::ostringstream out;
    const QuietStderr quiet;  // OctoMap prints " done." after every write
    if (!tree_.writeBinary(out)) throw InputError(path + ": cannot write (OctoMap could not encode the tree)");
    writeFileWhole(path, out.str());
    return {res_, tree_.size()};
  }

 private:
  void recurse(octomap::OcTreeNode* node, unsigned d, std::array<int64_t, 3> base, const KeyBox& k, float value) {
    const int64_t size = int64_t(1) << (depth_ - d);
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      if (base[a] + size <= k.lo[a] || base[a] >= k.hi[a]) return;  // disjoint
      inside &= base[a] >= k.lo[a] && base[a] + size <= k.hi[a];
    }
    if (inside && d > 0) {
      fill(node, value);
      return;
    }
    // A leaf that already holds a value (coarse free space) is split so that part of it can change.
    if (d > 0 && !tree_.nodeHasChildren(node) && node->getLogOdds() != 0.0f) tree_.expandNode(node);
    const int64_t half = size / 2;
    for (unsigned i = 0; i < 8; ++i) {
      const std::array<int64_t, 3> cb{base[0] + (i & 1 ? half : 0), base[1] + (i & 2 ? half : 0), base[2] + (i & 4 ? half : 0)};
      bool hit = true;
      for (int a = 0; a < 3; ++a) hit &= cb[a] + half > k.lo[a] && cb[a] < k.hi[a];
      if (!hit) continue;
      octomap::OcTreeNode* child = tree_.nodeChildExists(node, i) ? tree_.getNodeChild(node, i) : tree_.createNodeChild(node, i);
      recurse(child, d + 1, cb, k, value);
    }
  }

  // Gives the node and all it holds `value`; prune() merges what became uniform. (OctoMap has no
  // public way to drop a subtree, so nothing is deleted here.)
  void fill(octomap::OcTreeNode* node, float value) {
    if (!tree_.nodeHasChildren(node)) {
      node->setLogOdds(value);
      return;
    }
    for (unsigned i = 0; i < 8; ++i)
      fill(tree_.nodeChildExists(node, i) ? tree_.getNodeChild(node, i) : tree_.createNodeChild(node, i), value);
  }

  octomap::OcTree tree_;
  double res_;
  octomap::OcTreeNode* root_ = nullptr;
  unsigned depth_ = 16;
  int64_t maxVal_ = 0;
};

}  // namespace

OctomapExport writeOctomapBt(const OctreeView& octree, const std::string& path) {
  const uint32_t D = octree.maxDepth();
  const double res = (octree.root().hi.x() - octree.root().lo.x()) / double(1u << D);
  Writer w(res);
  std::vector<Box3> occupied;
  // Free first, then occupied and unknown over it: where both touch a voxel, occupied wins.
  std::function<void(uint32_t, uint32_t, uint32_t, uint32_t, uint32_t)> walk = [&](uint32_t n, uint32_t d, uint32_t x,
                                                                                  uint32_t y, uint32_t z) {
    const OctNode node = octree.node(n);
    if (node.firstChild) {
      for (uint32_t i = 0; i < 8; ++i)
        walk(node.firstChild + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2));
      return;
    }
    const Box3 b = octree.box(d, x, y, z);
    if (node.state == OctState::Free)
      w.set(b, false, false);
    else
      occupied.push_back(b);
  };
  walk(0, 0, 0, 0, 0);
  for (const Box3& b : occupied) w.set(b, true, true);
  return w.write(path);
}

}  // namespace hg

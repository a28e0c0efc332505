#pragma once
// The bounding-volume hierarchies of the distance queries, in one shape for all three (robot,
// B-Reps, octree), and d_H between two of them by best-first traversal (paper 000 section 2.3).
//
// A node's box bounds everything below it; a leaf holds one primitive. The traversal keeps pairs
// of nodes in a heap ordered by their boxes' distance (a lower bound of any primitive pair below
// them), always expands the closest pair, splits the pair's larger node, and stops when the
// closest pair left is no closer than the best primitive distance found (or the cut-off): the
// result is then the exact minimum over all leaf pairs.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "host/distance/distance_geometry.h"

namespace hg {

// A hierarchy as it is built: double boxes, children listed in `children`.
struct BuildNode {
  Box3 box;
  uint32_t begin = 0;  // leaf: the primitive's index; inner node: its first entry in `children`
  uint32_t count = 0;  // 0 for a leaf, else the number of children
  bool leaf() const { return count == 0; }
};
struct BuildTree {
  std::vector<BuildNode> nodes;
  std::vector<uint32_t> children;
  uint32_t root = 0;
  bool empty() const { return nodes.empty(); }
};

// A hierarchy as it is traversed: nodes in breadth-first order, each node's children next to
// each other, boxes in float rounded outwards (32 bytes a node: expanding a node reads its
// children's boxes from one or two cache lines instead of from eight places in a large octree).
struct DistanceNode {
  float lo[3], hi[3];
  uint32_t begin = 0;  // leaf: the primitive's index; inner node: its first child's index
  uint32_t count = 0;  // 0 for a leaf, else the number of children
  bool leaf() const { return count == 0; }
  Box3 box() const { return {Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2])}; }
  void setBox(const Box3& b) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = roundDown(b.lo[i]);
      hi[i] = roundUp(b.hi[i]);
    }
  }
  // One float step below (above) v's nearest float: cheaper than testing which side it fell on.
  static float roundDown(double v) { return step(float(v), -1); }
  static float roundUp(double v) { return step(float(v), +1); }
  static float step(float f, int dir) {
    if (!std::isfinite(f)) return f;
    if (f == 0) return dir * std::numeric_limits<float>::denorm_min();
    const uint32_t bits = std::bit_cast<uint32_t>(f);
    return std::bit_cast<float>((f > 0) == (dir > 0) ? bits + 1 : bits - 1);
  }
};

struct Hierarchy {
  std::vector<DistanceNode> nodes;  // nodes[0] is the root; every child comes after its parent
  bool empty() const { return nodes.empty(); }
  static constexpr uint32_t root = 0;
  double extent(uint32_t n) const {
    const DistanceNode& d = nodes[n];
    double s = 0;
    for (int i = 0; i < 3; ++i) s += (double(d.hi[i]) - d.lo[i]) * (double(d.hi[i]) - d.lo[i]);
    return s;
  }
  // Refits every inner node's box to its children's (after the leaves' boxes changed).
  void refit() {
    for (size_t n = nodes.size(); n-- > 0;) {
      DistanceNode& d = nodes[n];
      if (d.leaf()) continue;
      for (int i = 0; i < 3; ++i) {
        d.lo[i] = nodes[d.begin].lo[i];
        d.hi[i] = nodes[d.begin].hi[i];
      }
      for (uint32_t c = d.begin + 1; c < d.begin + d.count; ++c)
        for (int i = 0; i < 3; ++i) {
          d.lo[i] = std::min(d.lo[i], nodes[c].lo[i]);
          d.hi[i] = std::max(d.hi[i], nodes[c].hi[i]);
        }
    }
  }
  static Hierarchy pack(const BuildTree& t) {
    Hierarchy h;
    if (t.empty()) return h;
    h.nodes.reserve(t.nodes.size());
    std::vector<uint32_t> queue{t.root};  // build indices in breadth-first order
    queue.reserve(t.nodes.size());
    h.nodes.emplace_back();
    for (size_t i = 0; i < queue.size(); ++i) {
      const BuildNode& b = t.nodes[queue[i]];
      DistanceNode& d = h.nodes[i];
      d.setBox(b.box);
      d.count = b.count;
      if (b.leaf()) {
        d.begin = b.begin;
        continue;
      }
      d.begin = uint32_t(queue.size());
      for (uint32_t c = 0; c < b.count; ++c) queue.push_back(t.children[b.begin + c]);
      h.nodes.resize(queue.size());
    }
    return h;
  }
};

// The distance between two float boxes, in double (the differences of floats are exact there
// up to a rounding error far below the outward rounding).
inline double boxBoxDistance(const DistanceNode& a, const DistanceNode& b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(double(a.lo[i]) - b.hi[i], double(b.lo[i]) - a.hi[i]);
    if (g > 0) s += g * g;
  }
  return std::sqrt(s);
}

// What a traversal did, for the benchmarks and the reports.
struct TraversalCounts {
  uint64_t nodePairs = 0;  // pairs whose boxes were compared
  uint64_t leafPairs = 0;  // primitive pairs whose exact distance was computed
};

struct PairResult {
  ClosestPair pair;         // exact; distance = +inf when nothing was closer than `bound`
  double reported = std::numeric_limits<double>::infinity();  // pair.distance less the set's offset, >= 0
  uint32_t set = 0, primA = 0, primB = 0;
  bool found = false;       // a primitive pair closer than `bound` was found
};

// One hierarchy of obstacles; its distances are reported less `offset` (and at least 0).
struct ObstacleSet {
  const Hierarchy* tree = nullptr;
  double offset = 0;
};

// Reusable heap storage, so that a query allocates nothing once warm.
struct TraversalScratch {
  struct Entry {
    double key;  // the lower bound less the set's offset
    uint32_t a, b, set;
  };
  std::vector<Entry> heap;
};

// The minimum reported distance between primitives of a and of the obstacle sets that is below
// `bound` (exclusive), or found = false if there is none. All sets share one heap, so the
// nearest set's pairs bound every other's. prim(set, i, j, below) returns the exact ClosestPair of
// primitive i of a and primitive j of that set where it is below `below` (else distance +inf); leafBound(set, i, node, boxBound) a lower bound,
// at least boxBound and cheaper than prim, of primitive i of a against everything in that set's
// node (a leaf or not): pairs with a leaf of a are queued by it, which prunes the obstacle
// hierarchy where a's boxes are loose (long thin triangles) and lets exact tests wait until
// nothing is closer. `stopAt`: a pair reported at or below it ends the search (a
// collision query).
//
// `tolerance` > 0 stops once nothing left can be closer than the best found less the tolerance,
// and reports the smaller of that best and the closest lower bound left: still never above the
// true minimum, and at most `tolerance` below it (the pair is the best found).
template <class Prim, class LeafBound>
PairResult bestFirst(const Hierarchy& a, std::span<const ObstacleSet> sets, Prim&& prim, LeafBound&& leafBound,
                     double bound, TraversalScratch& s, TraversalCounts& counts, double stopAt = -1.0,
                     double tolerance = 0.0) {
  PairResult r;
  r.pair.distance = std::numeric_limits<double>::infinity();
  if (a.empty()) return r;
  double best = bound;
  auto& heap = s.heap;
  heap.clear();
  auto greater = [](const TraversalScratch::Entry& x, const TraversalScratch::Entry& y) { return x.key > y.key; };
  auto push = [&](uint32_t na, uint32_t nb, uint32_t set) {
    ++counts.nodePairs;
    const Hierarchy& b = *sets[set].tree;
    const DistanceNode &x = a.nodes[na], &y = b.nodes[nb];
    double lb = boxBoxDistance(x, y);
    if (lb - sets[set].offset >= best) return;
    if (x.leaf() && (lb = leafBound(set, x.begin, y, lb)) - sets[set].offset >= best) return;
    heap.push_back({std::max(0.0, lb - sets[set].offset), na, nb, set});
    std::push_heap(heap.begin(), heap.end(), greater);
  };
  for (uint32_t set = 0; set < sets.size(); ++set)
    if (sets[set].tree && !sets[set].tree->empty()) push(Hierarchy::root, Hierarchy::root, set);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), greater);
    const TraversalScratch::Entry e = heap.back();
    heap.pop_back();
    if (e.key >= best) break;  // the heap's minimum: nothing left can be closer
    if (r.found && e.key >= best - tolerance) {
      r.reported = std::min(r.reported, e.key);
      break;
    }
    const Hierarchy& b = *sets[e.set].tree;
    const DistanceNode &x = a.nodes[e.a], &y = b.nodes[e.b];
    if (x.leaf() && y.leaf()) {
      ++counts.leafPairs;
      const ClosestPair c = prim(e.set, x.begin, y.begin, best + sets[e.set].offset);
      const double reported = std::max(0.0, c.distance - sets[e.set].offset);
      if (reported < best) {
        best = reported;
        r.pair = c;
        r.reported = reported;
        r.set = e.set;
        r.primA = x.begin;
        r.primB = y.begin;
        r.found = true;
        if (best <= stopAt || best == 0) break;
      }
      continue;
    }
    // Split the larger node (a leaf cannot be split), so both sides' bounds tighten together.
    const bool splitA = !x.leaf() && (y.leaf() || a.extent(e.a) >= b.extent(e.b));
    if (splitA) {
      for (uint32_t i = 0; i < x.count; ++i) push(x.begin + i, e.b, e.set);
    } else {
      for (uint32_t i = 0; i < y.count; ++i) push(e.a, y.begin + i, e.set);
    }
  }
  return r;
}

// The union of two boxes, and the box of a set of points.
inline Box3 merge(const Box3& x, const Box3& y) { return {x.lo.cwiseMin(y.lo), x.hi.cwiseMax(y.hi)}; }
inline Box3 emptyBox() {
  const double inf = std::numeric_limits<double>::infinity();
  return {Vec3::Constant(inf), Vec3::Constant(-inf)};
}

}  // namespace hg

#pragma once
// The bounding-volume hierarchies of the distance queries, in one shape for all three (robot,
// B-Reps, octree), and d_H between two of them by best-first traversal (paper 000 section 2.3).
//
// A node's box bounds everything below it; a leaf holds one primitive. The traversal keeps pairs
// of nodes in a heap ordered by their boxes' distance (a lower bound of any primitive pair below
// them), always expands the closest pair, splits the pair's larger node, and stops when the
// closest pair left is no closer than the best primitive distance found (or the cut-off): the
// result is then the exact minimum over all leaf pairs.
#include <cstdint>
#include <limits>
#include <vector>

#include "host/distance/distance_geometry.h"

namespace hg {

struct DistanceNode {
  Box3 box;
  uint32_t begin = 0;  // leaf: the primitive's index; inner node: its first entry in `children`
  uint32_t count = 0;  // 0 for a leaf, else the number of children
  bool leaf() const { return count == 0; }
};

struct Hierarchy {
  std::vector<DistanceNode> nodes;
  std::vector<uint32_t> children;
  uint32_t root = 0;
  bool empty() const { return nodes.empty(); }
  double extent(uint32_t n) const { return (nodes[n].box.hi - nodes[n].box.lo).squaredNorm(); }
};

// What a traversal did, for the benchmarks and the reports.
struct TraversalCounts {
  uint64_t nodePairs = 0;  // pairs whose boxes were compared
  uint64_t leafPairs = 0;  // primitive pairs whose exact distance was computed
};

struct PairResult {
  ClosestPair pair;         // exact; distance = +inf when nothing was closer than `bound`
  uint32_t primA = 0, primB = 0;
  bool found = false;       // a primitive pair closer than `bound` was found
};

// Reusable heap storage, so that a query allocates nothing once warm.
struct TraversalScratch {
  struct Entry {
    double lb;
    uint32_t a, b;
  };
  std::vector<Entry> heap;
};

// The minimum distance between primitives of a and b that is below `bound` (exclusive), or
// found = false if there is none. prim(i, j) returns the exact ClosestPair of primitive i of a
// and primitive j of b. `stopAt`: any pair at or below it ends the search (a collision query).
template <class Prim>
PairResult bestFirst(const Hierarchy& a, const Hierarchy& b, Prim&& prim, double bound, TraversalScratch& s,
                     TraversalCounts& counts, double stopAt = -1.0) {
  PairResult r;
  r.pair.distance = std::numeric_limits<double>::infinity();
  if (a.empty() || b.empty()) return r;
  double best = bound;
  auto& heap = s.heap;
  heap.clear();
  auto greater = [](const TraversalScratch::Entry& x, const TraversalScratch::Entry& y) { return x.lb > y.lb; };
  auto push = [&](uint32_t na, uint32_t nb) {
    ++counts.nodePairs;
    const double lb = boxBoxDistance(a.nodes[na].box, b.nodes[nb].box);
    if (lb >= best) return;
    heap.push_back({lb, na, nb});
    std::push_heap(heap.begin(), heap.end(), greater);
  };
  push(a.root, b.root);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), greater);
    const TraversalScratch::Entry e = heap.back();
    heap.pop_back();
    if (e.lb >= best) break;  // the heap's minimum: nothing left can be closer
    const DistanceNode &x = a.nodes[e.a], &y = b.nodes[e.b];
    if (x.leaf() && y.leaf()) {
      ++counts.leafPairs;
      const ClosestPair c = prim(x.begin, y.begin);
      if (c.distance < best) {
        best = c.distance;
        r.pair = c;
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
      for (uint32_t i = 0; i < x.count; ++i) push(a.children[x.begin + i], e.b);
    } else {
      for (uint32_t i = 0; i < y.count; ++i) push(e.a, b.children[y.begin + i]);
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

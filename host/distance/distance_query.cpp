#include "host/distance/distance_query.h"

#include <cmath>

namespace hg {

DistanceQuery::DistanceQuery(const RobotModel& robot, std::shared_ptr<const OctreeObstacles> octree,
                             std::shared_ptr<const BrepHierarchy> breps)
    : robot_(robot), octree_(std::move(octree)), breps_(std::move(breps)) {}

DistanceResult DistanceQuery::query(double cutoff, double stopAt) {
  DistanceResult r;
  double best = cutoff;
  if (breps_ && !breps_->tree().empty()) {
    const BrepHierarchy& b = *breps_;
    const PairResult p = bestFirst(
        robot_.tree(), b.tree(),
        [&](uint32_t t, uint32_t f) { return triangleFace(robot_.triangle(t), b.face(f)); }, best, scratch_, r.counts,
        stopAt);
    if (p.found) {
      best = p.pair.distance;
      r.distance = best;
      r.pair = p.pair;
      r.robotTriangle = p.primA;
      r.obstacle = p.primB;
      r.source = DistanceSource::Static;
    }
  }
  if (octree_ && !octree_->tree().empty() && !(r.source != DistanceSource::None && best <= stopAt)) {
    const OctreeObstacles& o = *octree_;
    // The self-filter's margin comes off the dynamic distance, so a leaf pair wins below best + m.
    const double m = o.margin();
    const PairResult p = bestFirst(
        robot_.tree(), o.tree(), [&](uint32_t t, uint32_t l) { return triangleBox(robot_.triangle(t), o.leaf(l)); },
        best + m, scratch_, r.counts, stopAt + m);
    if (p.found) {
      r.distance = std::max(0.0, p.pair.distance - m);
      r.pair = p.pair;
      r.robotTriangle = p.primA;
      r.obstacle = p.primB;
      r.source = DistanceSource::Dynamic;
    }
  }
  if (r.source != DistanceSource::None) {
    r.distance = conservativeDistance(r.distance);
  } else if (std::isfinite(cutoff)) {
    r.distance = cutoff;
    r.beyondCutoff = true;
  }
  return r;
}

DistanceResult DistanceQuery::distance(double cutoff) { return query(cutoff, -1.0); }

bool DistanceQuery::collides(double margin) {
  const DistanceResult r = query(std::nextafter(margin, std::numeric_limits<double>::infinity()), margin);
  return r.source != DistanceSource::None && r.distance <= margin;
}

DistanceResult DistanceQuery::bruteForce() {
  DistanceResult r;
  double best = std::numeric_limits<double>::infinity();
  const Hierarchy& rt = robot_.tree();
  auto consider = [&](const ClosestPair& c, double reported, uint32_t t, uint32_t o, DistanceSource s) {
    if (reported < best) {
      best = reported;
      r.distance = reported;
      r.pair = c;
      r.robotTriangle = t;
      r.obstacle = o;
      r.source = s;
    }
  };
  for (const DistanceNode& n : rt.nodes) {
    if (!n.leaf()) continue;
    const Triangle3& tri = robot_.triangle(n.begin);
    if (breps_)
      for (uint32_t f = 0; f < breps_->faceCount(); ++f) {
        ++r.counts.nodePairs;
        if (boxBoxDistance(n.box, breps_->face(f).box) >= best) continue;
        ++r.counts.leafPairs;
        const ClosestPair c = triangleFace(tri, breps_->face(f));
        consider(c, c.distance, n.begin, f, DistanceSource::Static);
      }
    if (octree_) {
      const double m = octree_->margin();
      for (uint32_t l = 0; l < octree_->leafCount(); ++l) {
        ++r.counts.nodePairs;
        if (boxBoxDistance(n.box, octree_->leaf(l)) - m >= best) continue;
        ++r.counts.leafPairs;
        const ClosestPair c = triangleBox(tri, octree_->leaf(l));
        consider(c, std::max(0.0, c.distance - m), n.begin, l, DistanceSource::Dynamic);
      }
    }
  }
  if (r.source != DistanceSource::None) r.distance = conservativeDistance(r.distance);
  return r;
}

}  // namespace hg

#include "host/distance/distance_query.h"

#include <cmath>

namespace hg {

DistanceQuery::DistanceQuery(const RobotModel& robot, std::shared_ptr<const OctreeObstacles> octree,
                             std::shared_ptr<const BrepHierarchy> breps)
    : robot_(robot), octree_(std::move(octree)), breps_(std::move(breps)) {}

DistanceResult DistanceQuery::query(double cutoff, double stopAt, double tolerance) {
  DistanceResult r;
  // Set 0 the octree (its distances come down by the self-filter's margin), set 1 the B-Reps.
  const ObstacleSet sets[2] = {{octree_ ? &octree_->tree() : nullptr, octree_ ? octree_->margin() : 0.0},
                               {breps_ ? &breps_->tree() : nullptr, 0.0}};
  const PairResult p = bestFirst(
      robot_.tree(), sets,
      [&](uint32_t set, uint32_t t, uint32_t o, double below) {
        return set == 0 ? triangleBox(robot_.triangle(t), octree_->leaf(o), below)
                        : triangleFace(robot_.triangle(t), breps_->face(o), below);
      },
      [&](uint32_t set, uint32_t t, const DistanceNode& node, double lb) {
        const Triangle3& tri = robot_.triangle(t);
        if (set == 1 && node.leaf()) return triangleFaceBound(tri, breps_->face(node.begin), lb);
        return std::max(lb, robot_.axes(t).bound(set == 0 && node.leaf() ? octree_->leaf(node.begin) : node.box()));
      },
      cutoff, scratch_, r.counts, stopAt, tolerance);
  if (p.found) {
    r.distance = conservativeDistance(p.reported);
    r.pair = p.pair;
    r.robotTriangle = p.primA;
    r.obstacle = p.primB;
    r.source = p.set == 0 ? DistanceSource::Dynamic : DistanceSource::Static;
  } else if (std::isfinite(cutoff)) {
    r.distance = cutoff;
    r.beyondCutoff = true;
  }
  return r;
}

DistanceResult DistanceQuery::distance(double cutoff, double tolerance) { return query(cutoff, -1.0, tolerance); }

bool DistanceQuery::collides(double margin) {
  const DistanceResult r = query(std::nextafter(margin, std::numeric_limits<double>::infinity()), margin, 0.0);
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
        if (boxBoxDistance(n.box(), breps_->face(f).box) >= best) continue;
        ++r.counts.leafPairs;
        const ClosestPair c = triangleFace(tri, breps_->face(f));
        consider(c, c.distance, n.begin, f, DistanceSource::Static);
      }
    if (octree_) {
      const double m = octree_->margin();
      for (uint32_t l = 0; l < octree_->leafCount(); ++l) {
        ++r.counts.nodePairs;
        if (boxBoxDistance(n.box(), octree_->leaf(l)) - m >= best) continue;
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

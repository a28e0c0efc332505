#pragma once
// The speed heuristic of paper 000 section 2.3 and certified path segments.
//
// v(q) = min(1, d(q) / lambda): full speed at lambda or more from every obstacle, slower closer.
//
// A straight joint-space segment q_a -> q_b is certified collision-free when every robot point's
// path is shorter than the clearance at its two ends allows. A point of the links joint j moves
// stays within r_j of joint j's axis, so while joint j turns by |dq_j| the point travels at most
// |dq_j| r_j (prismatic joints: |dq_j|); over the segment no point travels more than
// delta = sum_j |dq_j| r_j. A point at distance d_a from every obstacle at q_a and d_b at q_b
// cannot reach one anywhere on the segment if delta < d_a + d_b (it would have to cover d_a from
// one end and d_b from the other). Uncertified segments are bisected until every piece is
// certified, or a pose is found within the collision margin, or the pieces get too short.
#include <cstdint>
#include <functional>
#include <vector>

#include "host/robot/robot.h"

namespace hg {

// r_j for each joint j (metres): an upper bound, valid in every configuration, on the distance of
// any point of links j..n from joint j's axis: the chain's link offsets from joint j out to the
// link (sqrt(a^2 + d^2) each) plus the link's furthest vertex from its own frame's origin.
std::vector<double> jointRadii(const RobotModel& robot);

// delta = sum_j |q_b,j - q_a,j| r_j.
double displacementBound(const std::vector<double>& radii, const std::vector<double>& qa,
                         const std::vector<double>& qb);

inline double speedFactor(double distance, double lambda) {
  return lambda > 0 ? std::min(1.0, std::max(0.0, distance) / lambda) : 1.0;
}

struct SegmentCertificate {
  enum class Verdict : uint8_t { Free, Contact, Unresolved };
  Verdict verdict = Verdict::Unresolved;
  // Free: the segment's guaranteed clearance (the smallest over its pieces of the distance bound
  // min(d_a, d_b, (d_a + d_b - delta) / 2)) and the speed factor it allows.
  double clearance = 0;
  double speed = 0;
  std::vector<double> contact;  // Contact: a pose within the margin
  uint32_t pieces = 0;          // certified pieces
  uint32_t queries = 0;         // distance queries made
};

struct CertifyOptions {
  double lambda = 0.5;          // metres, the speed heuristic's
  // A pose at or below this distance is a contact; a Free segment keeps more than this
  // everywhere (pieces are split until each guarantees it).
  double margin = 0;
  // A piece is accepted once delta <= accept * (d_a + d_b - 2 margin): 1 certifies as early as
  // possible; smaller values split further for a larger guaranteed clearance (at least
  // (1 - accept) / 2 of the ends' mean clearance), which the speed caps want.
  double accept = 1.0;
  double minStep = 1e-4;        // joint-space length (max |dq_j|, radians) below which a piece is not split
  uint32_t maxQueries = 4096;   // then Unresolved
};

// distance(q): a conservative lower bound of the robot's distance to every obstacle at q (a
// cut-off value flagged "at least" is fine: it is a lower bound too).
SegmentCertificate certifySegment(const std::vector<double>& qa, const std::vector<double>& qb,
                                  const std::vector<double>& radii,
                                  const std::function<double(const std::vector<double>&)>& distance,
                                  const CertifyOptions& options = {});

}  // namespace hg

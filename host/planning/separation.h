#pragma once
// Speed and separation: how fast a segment may be driven, given the clearance its certificate
// guarantees against a snapshot that is `age` seconds old when the robot acts on it.
//
// The clearance that counts is c = min(d_dyn - A, d_stat): the certified clearance from the
// octree's obstacles less the allowance A = C + v_h (age + T_r) (what a person walking towards
// the robot at humanSpeed closes while the snapshot ages and the controller reacts, plus the
// intrusion allowance C for what the reconstruction may miss), and from the static B-Reps as it
// is (they do not walk). Two limits on the path speed, the smaller holds:
//  - paper 000's heuristic v = min(1, c / lambda);
//  - ISO/TS 15066's protective separation: braking from path speed sdot at the segment's
//    acceleration limit a moves robot points by at most R (sdot T_r + sdot^2 / (2 a)), with
//    R = sum_j r_j |u_j| (host/distance/path_certification.h), while a person comes
//    v_h sdot / a closer; both must fit in c.
// The ground truth in the loop checks the same: the true separation from the people against
// S_p = v_h (T_r + T_s) + v_r T_r + B + C, with T_s and B the stopping time and distance of the
// speed the robot had.
#include <vector>

namespace hg {

struct SeparationParams {
  double humanSpeed = 1.6;    // m/s (ISO 13855)
  double reactionTime = 0.01; // s: from a decision to the controller acting (one control period)
  // m: C, the allowance for what the sensing may miss. 0: the octree is conservative by
  // construction (silhouettes grown by a pixel, unknown space is an obstacle).
  double intrusion = 0;
  double lambda = 0.5;        // m: the paper's speed heuristic
};

struct SegmentSpeed {
  double cap = 0;        // fraction of the segment's full path speed
  double heuristic = 0;  // the paper's v alone
};

// A = C + v_h (age + T_r) for a snapshot `age` seconds old.
inline double humanAllowance(double age, const SeparationParams& p) {
  return p.intrusion + p.humanSpeed * (age + p.reactionTime);
}

// c: the certified clearance min(d_dyn - A, d_stat); u: unit joint-space direction; radii:
// jointRadii; topSpeed, accel: the segment's full path speed and path acceleration limit.
SegmentSpeed segmentSpeed(double c, const std::vector<double>& u, const std::vector<double>& radii, double topSpeed,
                          double accel, const SeparationParams& p);

// Point speed bound R * sdot of a joint velocity vector: sum_j r_j |qdot_j|.
double pointSpeedBound(const std::vector<double>& qdot, const std::vector<double>& radii);

}  // namespace hg

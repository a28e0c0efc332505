#pragma once
// A hand-held depth sensor for the offline B-Rep capture (paper 000 §2.1): the depth noise of a
// consumer structured-light / phone depth camera and the pose error of a phone's visual-inertial
// tracking. The synthetic sweep (synth --sweep) renders exact depth from the true path and passes
// it through both; the capture reads what a real sensor would have delivered. Lives in hg_synth
// (the writer needs it); the capture includes it from here too.
//
// Everything here is deterministic given the seed, byte for byte across standard libraries: the
// random numbers come from std::mt19937_64 (fully specified by the standard) turned into uniform
// and Gaussian values by our own code, not by std::*_distribution (implementation-defined).
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

#include "engine/camera.h"

namespace hg {

// Per pixel, in this order, on the clean image:
//  1. no return stays no return;
//  2. depth edges: a jump between 4-neighbours larger than max(kEdgeRelativeJump * depth,
//     kEdgeAbsoluteJump), or a neighbour with no return, marks both pixels; every pixel within
//     edgeDropPixels of such a jump (a band 2 * edgeDropPixels wide, Chebyshev distance) is
//     missing: the sensor's correlation window straddles two surfaces there and its consistency
//     check rejects the match;
//  3. incidence: the angle between the pixel's viewing ray and the surface normal (estimated from
//     the clean depth of its neighbours) above maxIncidenceDeg is missing: too little of the
//     projected pattern comes back;
//  4. randomDropFraction of the rest is missing at random (specular spots, dark material);
//  5. flying pixels: kFlyingPixelFraction of the pixels on the band's outer rim (those just
//     outside it, whose window still reaches across the jump) pass the check with a depth drawn
//     uniformly between the jump's near and far side;
//  6. axial Gaussian noise with sigma = sigmaPerSquareMetre * z^2 (z in metres; the disparity
//     error of triangulation is constant, so the depth error grows with z^2), then rounding to
//     a multiple of quantisation. A value that ends up <= 0 is missing.
struct DepthNoiseModel {
  double sigmaPerSquareMetre = 0.0015;  // sigma(z) = k z^2: 6 mm at 2 m, 24 mm at 4 m
  double quantisation = 0.001;          // metres (1 mm); 0: none
  int edgeDropPixels = 2;               // pixels missing within this distance of a depth edge
  double maxIncidenceDeg = 75;          // missing beyond this incidence; >= 90: never
  double randomDropFraction = 0.02;     // plus this fraction missing at random
  bool flyingPixels = true;             // mixed foreground/background depths at edges
  // No noise at all: applyDepthNoise returns its input unchanged (the reference run).
  static DepthNoiseModel perfect();
};

// A jump counts as a depth edge above 4 % of the depth or 3 cm, whichever is larger. On a
// continuous surface seen at incidence theta, neighbours differ by about z * dtheta * tan(theta)
// (dtheta the pixel's angle: 1.6 mrad at 640 px over 58 degrees, 3.2 mrad at 320 px): 0.6 % of z
// at 75 degrees and 640 px, 1.2 % at 320 px, reaching 4 % only beyond 84-87 degrees, which the
// incidence test drops anyway. So the relative part fires on occlusion boundaries, not on slanted
// floors. The absolute floor keeps it off the small steps of close range (a 2 cm lip at 0.5 m),
// whose shadow in the projected pattern is narrower than the sensor's matching window.
inline constexpr double kEdgeRelativeJump = 0.04;
inline constexpr double kEdgeAbsoluteJump = 0.03;
// Share of the band's rim pixels that become flying pixels (when flyingPixels is on).
inline constexpr double kFlyingPixelFraction = 0.3;

// depth: metres along the camera's z axis, row-major cam.width x cam.height, 0 = no return.
// Returns the noisy image (0 = missing). Rows draw from their own generator seeded from (seed,
// row), so the result does not depend on how the work is split. Throws InputError when
// depth.size() does not match the camera.
std::vector<float> applyDepthNoise(const Camera& cam, const std::vector<float>& depth,
                                   const DepthNoiseModel& m, uint64_t seed);

// The pose a phone's visual-inertial odometry (ARKit, ARCore) reports, as an error on the true
// pose that depends on the distance s travelled along the path (the true camera centres):
//  - position: reported c = true c + e(s) + jitter, e(s) = driftPerMetre * integral_0^s d(x) dx,
//    d a unit direction that turns slowly (azimuth at a random rate below 0.1 rad/m, a fixed
//    elevation within +-20 degrees): the error grows about linearly, 0.96-1 * driftPerMetre * s
//    over 10 m, unlike a random walk's sqrt(s);
//  - attitude: reported camera-to-world rotation = J * Rz(yaw(s)) * Rh(tilt(s)) * true, with the
//    yaw rate driftDegPerMetre * cos(b0 + kb * x) (|b0| <= 0.3, |kb| <= 0.05 rad/m, random sign):
//    the tracker knows gravity from its accelerometer, so the drift is mostly yaw about world z;
//    the tilt about a fixed random horizontal axis runs at kTiltDriftShare of that rate;
//  - jitter, independent per frame: jitter (metres, per axis) on the position, and a rotation of
//    jitterDeg (degrees, per axis) J on the attitude.
// Position and attitude drift are kept independent (the position drift is the total, including
// what a real tracker's heading error would add). Distances are world metres; world z is up.
struct TrackingErrorModel {
  double driftPerMetre = 0.01;    // metres of position drift per metre travelled
  double driftDegPerMetre = 0.5;  // degrees of heading/attitude drift per metre travelled
  double jitter = 0.002;          // metres, per frame, per axis, independent
  double jitterDeg = 0.1;         // degrees, per frame, per axis, independent
  // No error at all: applyTrackingError returns the true path.
  static TrackingErrorModel perfect();
};
inline constexpr double kTiltDriftShare = 0.1;

// The poses the tracker reports for a true path (intrinsics and names kept), still in the world
// frame: expressInFrame(trackerFrame(...)) gives them as the tracker writes them. Frame i's jitter
// draws from a generator seeded from (seed, i), the drift's shape from seed alone.
std::vector<Camera> applyTrackingError(const std::vector<Camera>& truePath, const TrackingErrorModel& m,
                                       uint64_t seed);

// The frame ARKit / ARCore report poses in, as tracker-to-world: gravity-aligned (z up = world z),
// origin at the camera centre of `first`, x along its viewing direction projected on the floor
// plane (a camera looking straight up or down: along its image's up direction instead).
Eigen::Isometry3d trackerFrame(const Camera& first);
// cam (extrinsics world -> camera) with extrinsics frame -> camera instead, frameToWorld mapping
// the frame's coordinates to the world's.
Camera expressInFrame(const Camera& cam, const Eigen::Isometry3d& frameToWorld);

// Depth images in sensor units (a 16-bit PNG's values: millimetres at 0.001 metres per unit, TUM
// RGB-D's 1/5000) to metres and back; 0 is missing both ways. Metres round to the nearest unit
// (the writer's quantisation), saturate at 65535, and a value rounding to 0 becomes missing.
std::vector<float> depthToMetres(const uint16_t* units, size_t count, double metresPerUnit);
std::vector<uint16_t> depthToUnits(const std::vector<float>& metres, double metresPerUnit);

// The models as JSON objects, keys in snake_case (sigma_per_square_metre, ...), as sweep.json
// records them.
nlohmann::json toJson(const DepthNoiseModel& m);
nlohmann::json toJson(const TrackingErrorModel& m);

// Seeds derived from one (the scene's) seed, so every frame's noise and the tracker's drift
// differ while the whole sweep stays a function of that seed.
uint64_t mixSeed(uint64_t seed, uint64_t salt);

}  // namespace hg

#pragma once
// Scoring a captured planar B-Rep against the synthetic scene's ground truth (paper 000 §2.1:
// the offline capture has to deliver every sizeable, observable face of the static obstacles,
// precisely enough for the online part to rely on it).
//
// Ground truth: every polygon face of every static obstacle's mesh (faces are counter-clockwise
// seen from outside, so their Newell normals point outwards). Not every face is a target: faces
// on the floor or pressed against another part are never seen, and slivers are below what a
// depth sweep resolves. markVisibility decides which faces the sweep could have captured, from
// its TRUE camera poses:
//  - each face is sampled on a grid every sampleSpacing (finer when that gives fewer than 16
//    samples, so small faces still get a meaningful fraction);
//  - a sample is seen by a camera when it projects into the image, lies in front of the camera,
//    the angle between the face normal and the direction to the camera is below maxIncidenceDeg,
//    and the rendered depth at its pixel is not nearer than the face's plane along that pixel's
//    ray, less a tolerance of kDepthTolerance (1.5 cm; see brep_score.cpp for why the plane and
//    not the sample);
//  - a camera (frame) sees the face when it sees >= minVisibleFraction of its samples (= of its
//    area: the grid is uniform); framesSeen counts those frames;
//  - required: area >= minArea and framesSeen >= minFrames (the target set).
//
// Matching (scoreBrep): a captured face of role Obstacle matches a ground-truth face when
//  - their normals agree within maxNormalDeg (same orientation: a flipped face is a different
//    side of the solid),
//  - the ground-truth face's centroid lies within maxOffset of the captured plane, and
//  - the captured outline, projected orthogonally into the ground-truth face's plane, overlaps
//    the ground-truth polygon with positive area.
// The best match is the one with the largest overlap (ties: the nearest plane). A ground-truth face is found when the union
// of all its matches covers >= minCoverage of its area. A captured obstacle face is spurious when
// it matches no ground-truth face. Errors (normal angle, centroid-to-plane offset, boundary
// Hausdorff distance) are those of the best match. Captured faces of other roles (floor, walls,
// robot) are counted, never matched: the ground truth holds only static obstacles.
// The 2D work (Boost.Geometry, in a frame on the ground-truth plane) takes non-convex outlines of
// either orientation; an outline that is still invalid after correction (self-intersecting) is
// replaced by its convex hull, and one with fewer than 3 distinct points or no area matches
// nothing.
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/capture/captured_brep.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"

namespace hg {

struct GroundTruthFace {
  std::string obstacle;        // the obstacle's name
  uint32_t index = 0;          // face index within the obstacle's mesh
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, outward
  double offset = 0;           // normal . x = offset
  std::vector<Eigen::Vector3d> outline;  // counter-clockwise seen from outside
  double area = 0;             // m^2
  uint32_t framesSeen = 0;     // frames that see >= minVisibleFraction of it (markVisibility)
  bool required = false;       // area >= minArea and framesSeen >= minFrames: the target set
};

// Every face of every static obstacle, in scene order; framesSeen 0, required false until
// markVisibility. Degenerate faces (fewer than 3 vertices, zero area) are skipped.
std::vector<GroundTruthFace> groundTruthFaces(const Scene& scene);

struct VisibilityRule {
  double minVisibleFraction = 0.5;
  double maxIncidenceDeg = 70;
  uint32_t minFrames = 3;
  double minArea = 0.1;        // m^2
  double sampleSpacing = 0.02; // metres
  uint32_t renderWidth = 160;  // each camera is rendered at this width (aspect kept) for speed
};

// Depth tolerance of the visibility test (metres): rendered depth is in whole millimetres and the
// face's own surface must never occlude itself, while a 3 cm shelf board or a 5 cm table top
// still has to hide what lies under it.
inline constexpr double kDepthTolerance = 0.015;

// Sets framesSeen and required of every face from the sweep's true camera poses. The renderer is
// used as posed by the caller (the robot hides what it hides at that pose).
void markVisibility(std::vector<GroundTruthFace>& faces, const WorkcellRenderer& renderer,
                    const std::vector<Camera>& trueCameras, const VisibilityRule& rule = {});

struct ScoreOptions {
  double maxNormalDeg = 10;
  double maxOffset = 0.05;     // metres
  double minCoverage = 0.3;
};

struct FaceScore {
  size_t gt = 0;               // index into the ground-truth list
  bool found = false;
  int matched = -1;            // best captured face (index into brep.faces), -1 none
  uint32_t matches = 0;        // captured faces overlapping it under the tolerances
  // Of the best match: angle between the normals; distance of the ground-truth face's centroid
  // from the captured plane.
  double normalErrorDeg = NAN, offsetErrorMm = NAN;
  // Fraction of the ground-truth face's area covered by the union of its matches (projected into
  // the ground-truth plane).
  double coverage = 0;
  // Symmetric Hausdorff distance between the ground-truth outline and the best match's outline
  // (3D boundaries, each sampled every kBoundaryStep against the other's exact segments).
  double hausdorffMm = NAN;
};

inline constexpr double kBoundaryStep = 0.005;  // metres

struct BrepScore {
  std::vector<FaceScore> faces;  // one per ground-truth face, in ground-truth order
  uint32_t capturedObstacleFaces = 0, capturedOtherFaces = 0;  // by role (Floor/Wall/Robot: other)
  uint32_t spurious = 0;         // obstacle-role captured faces matching no ground-truth face
  uint32_t groundTruthFaces = 0, required = 0, requiredFound = 0;
  // Over the found required faces (0 when there are none).
  double maxNormalErrorDeg = 0, maxOffsetErrorMm = 0, medianHausdorffMm = 0;

  // {"faces": [one row per ground-truth face], "summary": {...}}; NaN errors are null.
  nlohmann::json toJson(const std::vector<GroundTruthFace>& gt) const;
  // A Markdown table (for bench/README.md and the CLI) of the required faces and of every other
  // face with a match (allFaces: every face), then a summary line.
  std::string table(const std::vector<GroundTruthFace>& gt, bool allFaces = false) const;
};

BrepScore scoreBrep(const CapturedBrep& brep, const std::vector<GroundTruthFace>& gt,
                    const ScoreOptions& o = {});

}  // namespace hg

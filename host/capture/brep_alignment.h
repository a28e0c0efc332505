#pragma once
// The captured model in the robot's frame, and the faces that are not static obstacles
// (paper 000 §2.1 aligns and cleans up by hand in Blender; here it is automatic):
//   1. the floor (the lowest large face facing up) levels the model and fixes its height;
//   2. the walls (large vertical faces; per direction the outermost) fix the yaw modulo 90
//      degrees and, against the cell's own walls, the horizontal offset;
//   3. of the four yaws that leaves, the one under which the most captured area lies on the
//      robot at its known pose wins (a square cell has no other cue; a rectangular one's wall
//      spacing counts too);
//   4. roles: floor and wall faces, faces on the robot (most of their area within robotDistance
//      of its surface), and faces outside the cell (seen through a door) are dropped from the
//      obstacles;
//   5. the fine fit: the robot's faces against its surface at the known pose (closest points,
//      yaw and horizontal shift), since the model has to be in the robot's frame and the robot
//      is nearer the obstacles than the walls are.
// A user transform (tracker to world) applies first; with automatic off it is all there is.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "engine/geometry.h"
#include "host/capture/captured_brep.h"
#include "host/robot/robot.h"

namespace hg {

struct AlignmentOptions {
  bool automatic = true;
  std::optional<Eigen::Isometry3d> initial;  // tracker -> world, applied first
  double floorMinArea = 0.5, wallMinArea = 1.0;  // m^2
  double robotDistance = 0.03;  // metres
  double robotFraction = 0.5;   // of a face's area on the robot, for it to be the robot's
  double enclosureDistance = 0.05;  // metres, a face this close to the floor / a wall plane is it
  bool fineFit = true;              // step 5: yaw and shift fitted to the robot's faces
};

struct AlignmentResult {
  Eigen::Isometry3d trackerToWorld = Eigen::Isometry3d::Identity();
  bool floorFound = false;
  uint32_t walls = 0;                // wall faces that fixed yaw and offset
  int yawQuarter = 0;                // which of the four yaws won
  double robotArea[4] = {0, 0, 0, 0};  // captured area on the robot under each yaw, m^2
  uint32_t floorFaces = 0, wallFaces = 0, robotFaces = 0, outsideFaces = 0;
  double fineShift = 0, fineYawDeg = 0;  // what the fine fit to the robot moved (metres, degrees)
  uint32_t finePairs = 0;
  std::string summary() const;
};

// Moves brep into the world frame and sets each face's role; faces outside the cell are removed.
AlignmentResult alignToCell(CapturedBrep& brep, const Box3& cell, const RobotModel* robot,
                            const std::vector<double>& q, const AlignmentOptions& o = {});
void transformBrep(CapturedBrep& brep, const Eigen::Isometry3d& T);

}  // namespace hg

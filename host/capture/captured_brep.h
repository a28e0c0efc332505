#pragma once
// The offline capture's B-Rep (paper 000 §2.1): planar faces of the static obstacles, each a
// plane and a simple polygon on it, as fused from a depth sweep. What the capture writes, the
// scorer compares with the ground truth and the online part loads as static obstacles.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "engine/geometry.h"

namespace hg {

// What a face was recognised as after alignment: the cell's own enclosure (floor, walls), the
// robot at its known pose, or a static obstacle (what the online part uses).
enum class FaceRole : uint8_t { Obstacle = 0, Floor, Wall, Robot };
const char* faceRoleName(FaceRole r);

struct CapturedFace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, towards the side the sensor saw
  double offset = 0;                                  // the plane: normal . x = offset (metres)
  // A simple polygon on the plane, counter-clockwise seen from the normal side (metres).
  std::vector<Eigen::Vector3d> outline;
  double area = 0;        // of the outline, m^2
  uint32_t frames = 0;    // frames whose segments were fused into it
  double weight = 0;      // certainty: the sum of its observations' weights
  double planeSigma = 0;  // standard deviation of the fused points about the plane (metres)
  FaceRole role = FaceRole::Obstacle;
};

struct CapturedBrep {
  std::vector<CapturedFace> faces;
  // Bound on how far the true surface of a captured face may lie outside its polygon (in the
  // plane) or off its plane: what the conservative copy for occlusion is grown by.
  double errorBound = 0;
  // The floor's height in the model's frame (set by the alignment): where the conservative
  // closure's prisms start (brep_export.h). Without it, the lowest face's lowest point.
  std::optional<double> floorHeight;
  // The cell the model was aligned to, where known (bounds what one obstacle may span).
  std::optional<Box3> cell;
};

}  // namespace hg

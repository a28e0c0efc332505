#pragma once
// Scripted people as articulated capsule figures: walk along a path of keyframes (legs and arms
// swing with the distance walked), stand, turn to a table and reach, and walk off.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "host/synth/capsule.h"

namespace hg {

struct PersonKeyframe {
  double time = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // on the floor, metres
  // Facing direction in degrees (0 = +x, counter-clockwise) while standing; when walking the
  // figure faces where it goes.
  std::optional<double> headingDeg;
  double reach = 0;  // 0 arms down .. 1 both arms reaching forward at table height
};

struct PersonSpec {
  std::string name = "worker";
  double height = 1.75;
  Eigen::Vector3f shirt{0.20f, 0.35f, 0.70f}, trousers{0.15f, 0.15f, 0.18f},
      skin{0.85f, 0.65f, 0.50f};
  std::vector<PersonKeyframe> path;
};

enum class BodyPart : uint8_t {
  Torso, Head, UpperArmL, ForearmL, UpperArmR, ForearmR, ThighL, ShinL, ThighR, ShinR, Count
};
const char* bodyPartName(BodyPart p);

struct BodyCapsule {
  Capsule capsule;
  BodyPart part;
  Eigen::Vector3f color;
};

// The figure's capsules at a time. Before the first and after the last keyframe it holds that
// keyframe's pose, so a path that starts and ends outside the cell keeps it out of view.
std::vector<BodyCapsule> personAt(const PersonSpec& person, double time);

}  // namespace hg

#include "host/synth/people.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace hg {

const char* bodyPartName(BodyPart p) {
  static const char* names[] = {"torso",    "head",    "upper_arm_l", "forearm_l", "upper_arm_r",
                                "forearm_r", "thigh_l", "shin_l",      "thigh_r",   "shin_r"};
  return names[size_t(p)];
}

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kStride = 1.4;  // metres walked per full gait cycle

struct PathState {
  Eigen::Vector2d position;
  double heading;  // radians
  double speed;    // m/s
  double walked;   // metres along the path so far
  double reach;
};

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

PathState pathState(const PersonSpec& p, double time) {
  const auto& keys = p.path;
  if (keys.empty()) throw InputError("person '" + p.name + "' has no path keyframes");
  PathState s{keys.front().position, keys.front().headingDeg.value_or(0) * kDeg, 0, 0,
              keys.front().reach};
  // The heading carries over from the last walked segment unless a keyframe states one.
  double heading = s.heading;
  for (size_t k = 0; k + 1 < keys.size(); ++k) {
    const PersonKeyframe &k0 = keys[k], &k1 = keys[k + 1];
    const Eigen::Vector2d delta = k1.position - k0.position;
    const double len = delta.norm();
    const double dt = std::max(1e-9, k1.time - k0.time);
    if (k0.headingDeg) heading = *k0.headingDeg * kDeg;
    const double segHeading = len > 1e-6 ? std::atan2(delta.y(), delta.x()) : heading;
    if (time < k1.time) {
      const double u = std::clamp((time - k0.time) / dt, 0.0, 1.0);
      s.position = k0.position + u * delta;
      s.walked += u * len;
      s.speed = time < k0.time ? 0.0 : len / dt;  // before the path starts the figure stands
      s.reach = k0.reach + u * (k1.reach - k0.reach);
      if (len > 1e-6) {
        s.heading = segHeading;
      } else if (k1.headingDeg) {
        // Standing: turn smoothly from the current heading to the next stated one.
        const double w = u * u * (3 - 2 * u);
        s.heading = heading + w * wrapAngle(*k1.headingDeg * kDeg - heading);
      } else {
        s.heading = heading;
      }
      return s;
    }
    s.walked += len;
    heading = len > 1e-6 ? segHeading : heading;
  }
  const PersonKeyframe& last = keys.back();
  s.position = last.position;
  s.heading = last.headingDeg ? *last.headingDeg * kDeg : heading;
  s.speed = 0;
  s.reach = last.reach;
  return s;
}

}  // namespace

std::vector<BodyCapsule> personAt(const PersonSpec& p, double time) {
  const PathState s = pathState(p, time);
  const double H = p.height;
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d fwd(std::cos(s.heading), std::sin(s.heading), 0);
  const Eigen::Vector3d left(-fwd.y(), fwd.x(), 0);
  const Eigen::Vector3d ground(s.position.x(), s.position.y(), 0);

  // Proportions of an adult (fractions of body height), rounded from anthropometric tables.
  const double rShin = 0.030 * H, rThigh = 0.042 * H, rTorso = 0.085 * H, rHead = 0.058 * H;
  const double rUpper = 0.024 * H, rFore = 0.020 * H;
  const double hipH = 0.53 * H, shoulderH = 0.81 * H, headH = 0.935 * H;
  const double thighLen = 0.5 * (hipH - rShin), shinLen = hipH - rShin - thighLen;
  const double upperLen = 0.17 * H, foreLen = 0.16 * H;
  const double hipW = 0.055 * H, shoulderW = 0.12 * H;

  // Gait: thighs swing +-25 degrees, the knee bends on the swing, arms counter-swing; all fade
  // out as the figure stops. Reaching raises both arms forward to about table height.
  const double gait = std::min(1.0, s.speed / 0.8);
  const double phase = 2 * M_PI * s.walked / kStride;
  const double swing = gait * 25 * kDeg * std::sin(phase);
  const double knee = gait * 30 * kDeg * std::max(0.0, std::sin(phase + M_PI / 2));
  const double kneeR = gait * 30 * kDeg * std::max(0.0, -std::sin(phase + M_PI / 2));
  auto limbDir = [&](double angle) { return Eigen::Vector3d(-std::cos(angle) * up + std::sin(angle) * fwd); };

  std::vector<BodyCapsule> out;
  auto add = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, BodyPart part,
                 const Eigen::Vector3f& c) { out.push_back({{a, b, r}, part, c}); };

  const Eigen::Vector3d pelvis = ground + (hipH + 0.02 * H) * up;
  add(pelvis, ground + (shoulderH - 0.03 * H) * up, rTorso, BodyPart::Torso, p.shirt);
  add(ground + headH * up, ground + headH * up, rHead, BodyPart::Head, p.skin);

  const double armBase = s.reach * 60 * kDeg;
  const double elbow = 15 * kDeg + s.reach * 10 * kDeg;
  for (int side = 0; side < 2; ++side) {
    const double sgn = side == 0 ? 1 : -1;
    const Eigen::Vector3d shoulder = ground + shoulderH * up + sgn * shoulderW * left;
    const double arm = armBase - sgn * (1 - s.reach) * 0.6 * swing;
    const Eigen::Vector3d elbowP = shoulder + upperLen * limbDir(arm);
    const Eigen::Vector3d hand = elbowP + foreLen * limbDir(arm + elbow);
    add(shoulder, elbowP, rUpper, side == 0 ? BodyPart::UpperArmL : BodyPart::UpperArmR, p.shirt);
    add(elbowP, hand, rFore, side == 0 ? BodyPart::ForearmL : BodyPart::ForearmR, p.skin);

    const Eigen::Vector3d hip = ground + hipH * up + sgn * hipW * left;
    const double thigh = sgn * swing;
    const Eigen::Vector3d kneeP = hip + thighLen * limbDir(thigh);
    const Eigen::Vector3d ankle = kneeP + shinLen * limbDir(thigh - (side == 0 ? knee : kneeR));
    add(hip, kneeP, rThigh, side == 0 ? BodyPart::ThighL : BodyPart::ThighR, p.trousers);
    add(kneeP, ankle, rShin, side == 0 ? BodyPart::ShinL : BodyPart::ShinR, p.trousers);
  }
  return out;
}

}  // namespace hg

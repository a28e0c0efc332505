#include "host/loop/ground_truth_separation.h"

namespace hg {

double trueCapsuleDistance(const RobotHierarchy& robot, const std::vector<Capsule>& capsules) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : capsules) {
    const Triangle3 seg{{c.a, c.b, c.b}};
    for (uint32_t t = 0; t < robot.triangleCount(); ++t)
      best = std::min(best, std::max(0.0, triangleTriangle(robot.triangle(t), seg).distance - c.radius));
  }
  return best;
}

namespace {
std::shared_ptr<const BrepHierarchy> sceneBreps(const Scene& s) {
  std::vector<PolygonMesh> meshes;
  for (const StaticObstacle& o : s.statics) meshes.push_back(o.mesh);
  return meshes.empty() ? nullptr : std::make_shared<const BrepHierarchy>(meshes);
}
}  // namespace

GroundTruthSeparation::GroundTruthSeparation(const Scene& scene)
    : scene_(scene), statics_(scene.robot, nullptr, sceneBreps(scene)) {}

TrueSeparation GroundTruthSeparation::at(const std::vector<double>& q, double t) {
  TrueSeparation s;
  statics_.setPose(q);
  if (statics_.breps()) s.statics = statics_.distance().distance;
  const std::vector<Capsule> people = scene_.capsulesAtTime(t);
  if (!people.empty()) s.people = trueCapsuleDistance(statics_.robot(), people);
  return s;
}

}  // namespace hg

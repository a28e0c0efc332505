#include "host/synth/dataset_scene.h"

#include <filesystem>
#include <sstream>

#include "engine/error.h"

namespace hg {

std::vector<PolygonMesh> DatasetScene::obstacles() const {
  if (staticOverride) return *staticOverride;
  std::vector<PolygonMesh> out;
  for (const auto& o : scene.statics) out.push_back(o.mesh);
  return out;
}

DatasetScene openDatasetScene(const std::string& dir) {
  DatasetScene d{openDataset(dir), {}, {}, {}};
  d.scene = parseScene(d.dataset.scene, d.dataset.dir, (std::filesystem::path(d.dataset.dir) / "scene.json").string());
  const std::string joints = dir + "/robot/joints.csv";
  const RobotModel& robot = d.scene.robot;
  for (const auto& row : d.dataset.joints) {
    if (row.q.size() != robot.dof())
      throw InputError(joints + ": " + std::to_string(row.q.size()) + " joints per row, the robot has " +
                       std::to_string(robot.dof()));
    for (size_t k = 0; k < row.q.size(); ++k) {
      // A little slack: the trajectory's own clamping rounds to the file's 12 digits.
      const DhJoint& jd = robot.joints[k];
      if (row.q[k] < jd.qMin - 1e-9 || row.q[k] > jd.qMax + 1e-9) {
        std::ostringstream os;
        os << joints << ": frame " << row.frame << ": q" << k + 1 << " = " << row.q[k] << " rad lies outside the joint's limits ["
           << jd.qMin << ", " << jd.qMax << "]";
        throw InputError(os.str());
      }
    }
  }
  for (const auto& c : d.dataset.cameras) d.cameras.push_back(c.camera);
  checkRig(d.cameras, d.scene.cell, dir + "/cameras");
  return d;
}

}  // namespace hg

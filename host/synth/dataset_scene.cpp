#include "host/synth/dataset_scene.h"

#include <filesystem>

#include "engine/error.h"

namespace hg {

std::vector<PolygonMesh> DatasetScene::obstacles() const {
  std::vector<PolygonMesh> out;
  for (const auto& o : scene.statics) out.push_back(o.mesh);
  return out;
}

DatasetScene openDatasetScene(const std::string& dir) {
  DatasetScene d{openDataset(dir), {}, {}};
  d.scene = parseScene(d.dataset.scene, d.dataset.dir, (std::filesystem::path(d.dataset.dir) / "scene.json").string());
  for (const auto& row : d.dataset.joints)
    if (row.q.size() != d.scene.robot.dof())
      throw InputError(dir + "/robot/joints.csv: " + std::to_string(row.q.size()) + " joints per row, the robot has " +
                       std::to_string(d.scene.robot.dof()));
  for (const auto& c : d.dataset.cameras) d.cameras.push_back(c.camera);
  return d;
}

}  // namespace hg

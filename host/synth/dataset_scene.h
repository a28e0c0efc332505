#pragma once
// A dataset folder opened together with its scene description: what every dataset-driven
// command starts from (the dataset's layout checked, the scene parsed, the joint rows checked
// against the robot, the cameras in rig order).
#include <optional>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/dataset/dataset.h"
#include "host/synth/scene.h"

namespace hg {

struct DatasetScene {
  Dataset dataset;
  Scene scene;
  std::vector<Camera> cameras;
  // Static obstacles that replace the scene's own for the reconstruction (occlusion, distances),
  // e.g. a captured B-Rep (hullgraph capture); the renderer's ground truth keeps the scene's.
  std::optional<std::vector<PolygonMesh>> staticOverride;
  // The static obstacles' meshes (what the static occlusion octree is built from).
  std::vector<PolygonMesh> obstacles() const;
};

// Throws InputError naming the file for the first problem found.
DatasetScene openDatasetScene(const std::string& dir);

}  // namespace hg

#pragma once
// The synthetic workcell: a JSON scene description (schema in host/synth/README.md) parsed into
// geometry, robot, people, camera rig, lighting and sensor model.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/io/mesh_io.h"
#include "host/robot/robot.h"
#include "host/synth/capsule.h"
#include "host/synth/people.h"

namespace hg {

enum class Texture : uint8_t { Flat, Tiles, Plaster, Wood, Foliage };

// A texture that moves while the surface stays put: a curtain in a draught, foliage, a swaying
// printed banner (the "dynamic background" class of change-detection benchmarks). The texture is
// shifted along the surface's horizontal direction by amplitude * sin(2 pi (t / period + s /
// wavelength)), s the position along that direction (wavelength 0: the whole surface in phase).
struct Sway {
  float amplitude = 0;  // metres; 0: still
  float period = 2;     // seconds
  float wavelength = 0; // metres
};

struct SurfaceStyle {
  Eigen::Vector3f color{0.6f, 0.6f, 0.6f};
  Texture texture = Texture::Flat;
  float scale = 0.5f;  // metres per tile / noise cell
  Sway sway;
};

struct StaticObstacle {
  PolygonMesh mesh;
  SurfaceStyle style;
};

// An opening in one wall: "-x", "+x", "-y" or "+y", spanning [from, to] along the wall and
// [0, height] up.
struct Door {
  std::string wall;
  double from = 0, to = 0, height = 0;
};

struct Lighting {
  Eigen::Vector3d position{0.5, -0.8, 2.45};  // a point lamp under the ceiling, casts shadows
  double intensity = 1.0;
  double ambient = 0.35;
  double drift = 0.15;         // relative amplitude of the slow brightness drift
  double driftPeriod = 40.0;   // seconds
  // Intervals [from, to) in seconds in which the lamp is switched off (ambient light only): the
  // step change a person switching the cell's light makes, which no learning rate follows.
  std::vector<std::pair<double, double>> offIntervals;
  bool lampOn(double t) const {
    for (const auto& [from, to] : offIntervals)
      if (t >= from && t < to) return false;
    return true;
  }
};

struct SensorModel {
  double noiseSigma = 2.0;     // Gaussian noise per channel, 8-bit units
  double colorDrift = 0.03;    // relative per-camera, per-channel gain drift
  double driftPeriod = 30.0;   // seconds
};

struct Scene {
  std::string name = "workcell";
  uint64_t seed = 1;
  double fps = 10;
  uint32_t frames = 100;
  // The obstacle-free start-up the camera nodes learn their background from (paper 000: the
  // robot moves, nobody is in view).
  double startup = 1.5;
  Box3 cell{{-2, -2, 0}, {2, 2, 2.5}};
  SurfaceStyle floor, walls;
  std::vector<Door> doors;
  std::vector<StaticObstacle> statics;
  RobotModel robot;
  JointTrajectory trajectory;
  RobotTask task;
  std::vector<PersonSpec> people;
  std::vector<Camera> cameras;
  Lighting light;
  SensorModel sensor;

  double time(uint32_t frame) const { return frame / fps; }
  std::vector<double> jointsAt(uint32_t frame) const { return trajectory.at(time(frame)); }
  std::vector<BodyCapsule> peopleAt(uint32_t frame) const;
  std::vector<Capsule> capsulesAt(uint32_t frame) const;
  // The people at any time (the closed loop's ground truth between frames).
  std::vector<BodyCapsule> peopleAtTime(double t) const;
  std::vector<Capsule> capsulesAtTime(double t) const;
  size_t staticFaceCount() const;
  // Every camera re-sampled to the given image size (intrinsics scaled).
  void setImageSize(uint32_t width, uint32_t height);
};

// Limits on what a scene may describe, checked wherever one is read. The cell bounds are what the
// octree, its exports and the ground truth represent without loss; a camera further than
// kCameraReach from the cell is a calibration in the wrong units or frame, not a real rig.
inline constexpr double kMaxCellCoordinate = 10000;  // metres from the origin
inline constexpr double kMaxCellSide = 1000;         // metres
inline constexpr double kCameraReach = 10;           // metres outside the cell

// Throws InputError for cameras sharing a name, an image side above kMaxImageSide, or a centre
// more than kCameraReach outside the cell.
void checkRig(const std::vector<Camera>& cameras, const Box3& cell, const std::string& origin);

// Parses a scene; relative file names (OBJ, STL, camera YAML) resolve against baseDir. Throws
// InputError naming `origin` and the JSON path of the first bad value.
Scene parseScene(const nlohmann::json& j, const std::string& baseDir, const std::string& origin);
Scene loadScene(const std::string& path);
// A scene's "static_obstacles" array alone (what a captured B-Rep file holds), same rules.
std::vector<StaticObstacle> parseStaticObstacles(const nlohmann::json& obstacles, const std::string& baseDir,
                                                const std::string& origin);
// The shipped default (host/synth/default_scene.json, embedded in the binary).
const char* defaultSceneJson();
Scene defaultScene();

// A self-contained description of `scene` for a dataset folder: obstacles inline, cameras as
// the files cameras/cam_XX.yml, so the dataset reloads without the original inputs.
nlohmann::json sceneToDatasetJson(const Scene& scene, const nlohmann::json& original);

}  // namespace hg

#include "host/synth/scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "host/io/camera_yaml.h"
#include "host/io/json_file.h"

extern const char hg_default_scene_json[];

namespace hg {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Reads values out of a JSON tree; every failure names the file and the JSON path.
struct Reader {
  std::string origin;
  std::string baseDir;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError(origin + ": " + path + ": " + what);
  }
  const json* find(const json& j, const std::string& path, const char* key) const {
    if (!j.is_object()) fail(path, "expected an object");
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    // No quantity in a scene comes near this; beyond it products and sums of coordinates stop
    // being exact enough to mean anything, or overflow.
    if (std::abs(v) > 1e9) fail(path, "out of range (magnitude above 1e9)");
    return v;
  }
  double number(const json& j, const std::string& path, const char* key, double def) const {
    const json* v = find(j, path, key);
    return v ? number(*v, path + "." + key) : def;
  }
  double positive(const json& j, const std::string& path, const char* key, double def) const {
    const double v = number(j, path, key, def);
    if (!(v > 0)) fail(path + "." + key, "must be positive");
    return v;
  }
  double nonNegative(const json& j, const std::string& path, const char* key, double def) const {
    const double v = number(j, path, key, def);
    if (v < 0) fail(path + "." + key, "must not be negative");
    return v;
  }
  std::string string(const json& j, const std::string& path, const char* key,
                     const std::string& def) const {
    const json* v = find(j, path, key);
    if (!v) return def;
    if (!v->is_string()) fail(path + "." + key, "expected a string");
    return v->get<std::string>();
  }
  std::vector<double> numbers(const json& j, const std::string& path, size_t n) const {
    if (!j.is_array() || (n && j.size() != n))
      fail(path, n ? "expected an array of " + std::to_string(n) + " numbers" : "expected an array");
    std::vector<double> out;
    for (size_t i = 0; i < j.size(); ++i) out.push_back(number(j[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }
  Eigen::Vector3d vec3(const json& j, const std::string& path) const {
    const auto v = numbers(j, path, 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector3d vec3(const json& j, const std::string& path, const char* key,
                       const Eigen::Vector3d& def) const {
    const json* v = find(j, path, key);
    return v ? vec3(*v, path + "." + key) : def;
  }
  Eigen::Vector3f color(const json& j, const std::string& path, const char* key,
                        const Eigen::Vector3f& def) const {
    const Eigen::Vector3d c = vec3(j, path, key, def.cast<double>());
    if ((c.array() < 0).any() || (c.array() > 1).any()) fail(path + "." + key, "colour components lie in [0, 1]");
    return c.cast<float>();
  }
  const json& array(const json& j, const std::string& path, const char* key) const {
    const json* v = find(j, path, key);
    if (!v || !v->is_array()) fail(path + "." + key, "expected an array");
    return *v;
  }
  const json& required(const json& j, const std::string& path, const char* key) const {
    const json* v = find(j, path, key);
    if (!v) fail(path, std::string("missing ") + key);
    return *v;
  }
  // Calls fn(element, its path, its time) for each element of a non-empty keyframe array whose
  // times "t" must increase.
  template <class F>
  void keyframes(const json& j, const std::string& path, const char* key, F&& fn) const {
    const json& keys = array(j, path, key);
    const std::string ap = path + "." + key;
    if (keys.empty()) fail(ap, "needs at least one keyframe");
    double last = 0;
    for (size_t i = 0; i < keys.size(); ++i) {
      const std::string kp = ap + "[" + std::to_string(i) + "]";
      const double t = number(keys[i], kp, "t", 0);
      if (i > 0 && t <= last) fail(kp + ".t", "keyframe times must increase");
      last = t;
      fn(keys[i], kp, t);
    }
  }
  // Runs a loader of another file; its error keeps its own text, prefixed with where the scene
  // referred to the file.
  template <class F>
  auto load(const std::string& path, F&& f) const {
    try {
      return f();
    } catch (const InputError& e) {
      fail(path, e.what());
    }
  }
  std::string file(const std::string& name) const {
    const fs::path p(name);
    return p.is_absolute() ? name : (fs::path(baseDir) / p).string();
  }
};

Texture parseTexture(const Reader& r, const std::string& path, const std::string& s) {
  if (s == "flat") return Texture::Flat;
  if (s == "tiles") return Texture::Tiles;
  if (s == "plaster") return Texture::Plaster;
  if (s == "wood") return Texture::Wood;
  if (s == "foliage") return Texture::Foliage;
  r.fail(path, "unknown texture '" + s + "' (flat, tiles, plaster, wood, foliage)");
}

const char* textureName(Texture t) {
  switch (t) {
    case Texture::Tiles: return "tiles";
    case Texture::Plaster: return "plaster";
    case Texture::Wood: return "wood";
    case Texture::Foliage: return "foliage";
    default: return "flat";
  }
}

SurfaceStyle parseStyle(const Reader& r, const json& j, const std::string& path, SurfaceStyle def) {
  def.color = r.color(j, path, "color", def.color);
  def.texture = parseTexture(r, path + ".texture", r.string(j, path, "texture", textureName(def.texture)));
  def.scale = float(r.positive(j, path, "scale", def.scale));
  if (const json* sway = r.find(j, path, "sway")) {
    const std::string sp = path + ".sway";
    if (!sway->is_object()) r.fail(sp, "expected an object {\"amplitude\", \"period_s\", \"wavelength\"}");
    def.sway.amplitude = float(r.nonNegative(*sway, sp, "amplitude", 0));
    def.sway.period = float(r.positive(*sway, sp, "period_s", 2));
    def.sway.wavelength = float(r.nonNegative(*sway, sp, "wavelength", 0));
    if (def.sway.amplitude > 1) r.fail(sp + ".amplitude", "a sway of more than 1 m is not a texture moving on its surface");
  }
  return def;
}

PolygonMesh parsePolygons(const Reader& r, const json& j, const std::string& path, const std::string& name) {
  PolygonMesh m;
  m.name = name;
  const json& verts = r.array(j, path, "vertices");
  for (size_t i = 0; i < verts.size(); ++i) m.vertices.push_back(r.vec3(verts[i], path + ".vertices[" + std::to_string(i) + "]"));
  const json& faces = r.array(j, path, "faces");
  for (size_t i = 0; i < faces.size(); ++i) {
    const std::string fp = path + ".faces[" + std::to_string(i) + "]";
    std::vector<uint32_t> f;
    for (double v : r.numbers(faces[i], fp, 0)) {
      if (v < 0 || v >= double(m.vertices.size()) || v != std::floor(v)) r.fail(fp, "bad vertex index");
      f.push_back(uint32_t(v));
    }
    if (f.size() < 3) r.fail(fp, "a face needs at least three vertices");
    m.faces.push_back(std::move(f));
  }
  return m;
}

StaticObstacle parseObstacle(const Reader& r, const json& j, const std::string& path) {
  StaticObstacle o;
  o.style = parseStyle(r, j, path, SurfaceStyle{{0.6f, 0.5f, 0.4f}, Texture::Flat, 0.3f, {}});
  const std::string name = r.string(j, path, "name", "obstacle");
  int kinds = 0;
  if (const json* boxes = r.find(j, path, "boxes")) {
    ++kinds;
    if (!boxes->is_array() || boxes->empty()) r.fail(path + ".boxes", "expected a non-empty array");
    o.mesh.name = name;
    for (size_t i = 0; i < boxes->size(); ++i) {
      const std::string bp = path + ".boxes[" + std::to_string(i) + "]";
      const Eigen::Vector3d lo = r.vec3((*boxes)[i], bp, "min", {0, 0, 0});
      const Eigen::Vector3d hi = r.vec3((*boxes)[i], bp, "max", {0, 0, 0});
      if ((hi.array() <= lo.array()).any()) r.fail(bp, "max must exceed min on every axis");
      const PolygonMesh b = makeBox(name, lo, hi);
      const uint32_t base = uint32_t(o.mesh.vertices.size());
      o.mesh.vertices.insert(o.mesh.vertices.end(), b.vertices.begin(), b.vertices.end());
      for (auto f : b.faces) {
        for (auto& v : f) v += base;
        o.mesh.faces.push_back(f);
      }
    }
  }
  if (const json* obj = r.find(j, path, "obj")) {
    ++kinds;
    if (!obj->is_string()) r.fail(path + ".obj", "expected a file name");
    o.mesh = r.load(path + ".obj", [&] { return readObj(r.file(obj->get<std::string>())); });
    o.mesh.name = name;
  }
  if (r.find(j, path, "vertices")) {
    ++kinds;
    o.mesh = parsePolygons(r, j, path, name);
  }
  if (kinds != 1) r.fail(path, "give exactly one of boxes, obj, or vertices + faces");
  return o;
}

void parseRobot(const Reader& r, const json& j, const std::string& path, Scene& s) {
  const std::string model = r.string(j, path, "model", "rx130");
  if (const json* dh = r.find(j, path, "dh")) {
    if (!dh->is_array() || dh->empty()) r.fail(path + ".dh", "expected a non-empty array of joints");
    s.robot = RobotModel{};
    s.robot.name = model;
    for (size_t i = 0; i < dh->size(); ++i) {
      const std::string jp = path + ".dh[" + std::to_string(i) + "]";
      const json& e = (*dh)[i];
      DhJoint dj;
      dj.a = r.number(e, jp, "a", 0);
      dj.alpha = r.number(e, jp, "alpha_deg", 0) * kDeg;
      dj.d = r.number(e, jp, "d", 0);
      dj.thetaOffset = r.number(e, jp, "theta_offset_deg", 0) * kDeg;
      dj.qMin = r.number(e, jp, "q_min_deg", -180) * kDeg;
      dj.qMax = r.number(e, jp, "q_max_deg", 180) * kDeg;
      if (dj.qMax <= dj.qMin) r.fail(jp, "q_max_deg must exceed q_min_deg");
      dj.vMax = r.positive(e, jp, "v_max_deg_s", 180) * kDeg;
      dj.aMax = r.positive(e, jp, "a_max_deg_s2", 720) * kDeg;
      s.robot.joints.push_back(dj);
    }
    generateLinkMeshes(s.robot, r.positive(j, path, "base_radius", 0.22),
                       r.positive(j, path, "link_radius", 0.11));
  } else {
    if (model != "rx130") r.fail(path + ".model", "unknown model '" + model + "' (give dh parameters)");
    s.robot = defaultArm();
  }
  if (const json* meshes = r.find(j, path, "link_meshes")) {
    if (!meshes->is_array() || meshes->size() != s.robot.dof() + 1)
      r.fail(path + ".link_meshes", "expected " + std::to_string(s.robot.dof() + 1) +
                                        " files (base, then one per link, in link frames)");
    for (size_t i = 0; i < meshes->size(); ++i) {
      if (!(*meshes)[i].is_string()) r.fail(path + ".link_meshes[" + std::to_string(i) + "]", "expected a file name");
      s.robot.links[i] = r.load(path + ".link_meshes[" + std::to_string(i) + "]",
                                [&] { return readTriangleMesh(r.file((*meshes)[i].get<std::string>())); });
    }
  }
  s.robot.color = r.color(j, path, "color", s.robot.color);
  const Eigen::Vector3d base = r.vec3(j, path, "base", {0, 0, 0});
  s.robot.base = Eigen::Translation3d(base) *
                 Eigen::AngleAxisd(r.number(j, path, "base_yaw_deg", 0) * kDeg, Eigen::Vector3d::UnitZ());
  r.keyframes(j, path, "trajectory", [&](const json& e, const std::string& kp, double t) {
    JointKeyframe k;
    k.time = t;
    const auto qs = r.numbers(r.required(e, kp, "q_deg"), kp + ".q_deg", s.robot.dof());
    for (size_t a = 0; a < qs.size(); ++a) {
      const double v = qs[a] * kDeg;
      if (v < s.robot.joints[a].qMin - 1e-9 || v > s.robot.joints[a].qMax + 1e-9)
        r.fail(kp + ".q_deg[" + std::to_string(a) + "]", "outside the joint's limits");
      k.q.push_back(v);
    }
    s.trajectory.keys.push_back(k);
  });
  if (const json* task = r.find(j, path, "task")) {
    const std::string tp = path + ".task";
    const json& goals = r.required(*task, tp, "goals_deg");
    if (!goals.is_array() || goals.empty()) r.fail(tp + ".goals_deg", "expected a non-empty array of joint vectors");
    for (size_t g = 0; g < goals.size(); ++g) {
      const std::string gp = tp + ".goals_deg[" + std::to_string(g) + "]";
      const auto qs = r.numbers(goals[g], gp, s.robot.dof());
      std::vector<double> q;
      for (size_t a = 0; a < qs.size(); ++a) {
        const double v = qs[a] * kDeg;
        if (v < s.robot.joints[a].qMin - 1e-9 || v > s.robot.joints[a].qMax + 1e-9)
          r.fail(gp + "[" + std::to_string(a) + "]", "outside the joint's limits");
        q.push_back(v);
      }
      s.task.goals.push_back(std::move(q));
    }
    s.task.dwell = r.number(*task, tp, "dwell_s", s.task.dwell);
    if (s.task.dwell < 0 || s.task.dwell > 60) r.fail(tp + ".dwell_s", "must lie in [0, 60] s");
  } else {
    for (const JointKeyframe& k : s.trajectory.keys)
      if (std::find(s.task.goals.begin(), s.task.goals.end(), k.q) == s.task.goals.end()) s.task.goals.push_back(k.q);
  }
}

PersonSpec parsePerson(const Reader& r, const json& j, const std::string& path) {
  PersonSpec p;
  p.name = r.string(j, path, "name", p.name);
  p.height = r.positive(j, path, "height", p.height);
  if (p.height < 0.5 || p.height > 2.5) r.fail(path + ".height", "must lie in [0.5, 2.5] m");
  p.shirt = r.color(j, path, "shirt", p.shirt);
  p.trousers = r.color(j, path, "trousers", p.trousers);
  p.skin = r.color(j, path, "skin", p.skin);
  r.keyframes(j, path, "path", [&](const json& e, const std::string& kp, double t) {
    PersonKeyframe k;
    k.time = t;
    const auto xy = r.numbers(r.required(e, kp, "pos"), kp + ".pos", 2);
    k.position = {xy[0], xy[1]};
    if (const json* h = r.find(e, kp, "heading_deg")) k.headingDeg = r.number(*h, kp + ".heading_deg");
    k.reach = r.number(e, kp, "reach", 0);
    if (k.reach < 0 || k.reach > 1) r.fail(kp + ".reach", "must lie in [0, 1]");
    p.path.push_back(k);
  });
  return p;
}

// Cameras on the walls, looking into the cell: four in the corners, the rest spread along the
// walls between them, all at one mounting height.
std::vector<Camera> ringCameras(const Reader& r, const json& j, const std::string& path, const Box3& cell) {
  const double count = r.number(j, path, "count", 8);
  if (count < 1 || count > 64 || count != std::floor(count)) r.fail(path + ".count", "must be an integer in [1, 64]");
  const double w = r.number(j, path, "width", 1920), h = r.number(j, path, "height", 1080);
  if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide || w != std::floor(w) || h != std::floor(h))
    r.fail(path, "width and height must be integers in [1, " + std::to_string(kMaxImageSide) + "]");
  const double fov = r.number(j, path, "hfov_deg", 80);
  const double mount = r.number(j, path, "mount_height", 2.3);
  const double inset = r.number(j, path, "inset", 0.15);
  const Eigen::Vector3d target = r.vec3(j, path, "look_at", 0.5 * (cell.lo + cell.hi));
  std::vector<double> dist(5, 0.0);
  if (const json* d = r.find(j, path, "distortion")) dist = r.numbers(*d, path + ".distortion", 5);
  const Eigen::Vector2d lo = cell.lo.head<2>() + Eigen::Vector2d::Constant(inset);
  const Eigen::Vector2d hi = cell.hi.head<2>() - Eigen::Vector2d::Constant(inset);
  // Walk the rectangle's perimeter, starting at a corner, at equal steps.
  const double perim = 2 * ((hi - lo).x() + (hi - lo).y());
  std::vector<Camera> cams;
  for (int i = 0; i < int(count); ++i) {
    double s = perim * i / count;
    const double wx = (hi - lo).x(), wy = (hi - lo).y();
    Eigen::Vector2d p;
    if (s < wx) p = {lo.x() + s, lo.y()};
    else if ((s -= wx) < wy) p = {hi.x(), lo.y() + s};
    else if ((s -= wy) < wx) p = {hi.x() - s, hi.y()};
    else p = {lo.x(), hi.y() - (s - wx)};
    Camera c;
    try {
      c = Camera::lookAt({p.x(), p.y(), mount}, target, {0, 0, 1}, uint32_t(w), uint32_t(h), fov);
    } catch (const InputError& e) {
      r.fail(path, e.what());
    }
    for (int k = 0; k < 5; ++k) c.dist[k] = dist[k];
    char name[24];
    std::snprintf(name, sizeof name, "cam_%02d", i);
    c.name = name;
    cams.push_back(c);
  }
  return cams;
}

}  // namespace

std::vector<BodyCapsule> Scene::peopleAtTime(double t) const {
  std::vector<BodyCapsule> out;
  for (const auto& p : people) {
    auto parts = personAt(p, t);
    out.insert(out.end(), parts.begin(), parts.end());
  }
  return out;
}

std::vector<Capsule> Scene::capsulesAtTime(double t) const {
  std::vector<Capsule> out;
  for (const auto& b : peopleAtTime(t)) out.push_back(b.capsule);
  return out;
}

std::vector<BodyCapsule> Scene::peopleAt(uint32_t frame) const { return peopleAtTime(time(frame)); }
std::vector<Capsule> Scene::capsulesAt(uint32_t frame) const { return capsulesAtTime(time(frame)); }

size_t Scene::staticFaceCount() const {
  size_t n = 0;
  for (const auto& o : statics) n += o.mesh.faces.size();
  return n;
}

void Scene::setImageSize(uint32_t width, uint32_t height) {
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw InputError("image size must lie in [1, " + std::to_string(kMaxImageSide) + "] on each side");
  for (auto& c : cameras) c = c.resized(width, height);
}

Scene parseScene(const json& j, const std::string& baseDir, const std::string& origin) {
  Reader r{origin, baseDir};
  if (!j.is_object()) r.fail("$", "a scene is a JSON object");
  Scene s;
  s.name = r.string(j, "$", "name", s.name);
  const double seed = r.number(j, "$", "seed", 1);
  if (seed < 0 || seed != std::floor(seed)) r.fail("$.seed", "must be a non-negative integer");
  s.seed = uint64_t(seed);
  s.fps = r.positive(j, "$", "fps", s.fps);
  if (s.fps > 1000) r.fail("$.fps", "at most 1000 frames per second");
  const double frames = r.number(j, "$", "frames", s.frames);
  if (frames < 1 || frames > 1e7 || frames != std::floor(frames)) r.fail("$.frames", "must be an integer in [1, 10^7]");
  s.frames = uint32_t(frames);
  s.startup = r.number(j, "$", "startup_s", s.startup);
  if (s.startup < 0) r.fail("$.startup_s", "must not be negative");
  if (const json* cell = r.find(j, "$", "cell")) {
    s.cell.lo = r.vec3(*cell, "$.cell", "min", s.cell.lo);
    s.cell.hi = r.vec3(*cell, "$.cell", "max", s.cell.hi);
    if ((s.cell.hi.array() <= s.cell.lo.array()).any()) r.fail("$.cell", "max must exceed min on every axis");
    if ((s.cell.lo.array().abs() > kMaxCellCoordinate).any() || (s.cell.hi.array().abs() > kMaxCellCoordinate).any() ||
        ((s.cell.hi - s.cell.lo).array() > kMaxCellSide).any())
      r.fail("$.cell", "corners must lie within " + std::to_string(int(kMaxCellCoordinate)) + " m of the origin and each side be at most " +
                           std::to_string(int(kMaxCellSide)) + " m");
  }
  s.floor = parseStyle(r, j.value("floor", json::object()), "$.floor", SurfaceStyle{{0.5f, 0.5f, 0.5f}, Texture::Tiles, 0.5f, {}});
  s.walls = parseStyle(r, j.value("walls", json::object()), "$.walls", SurfaceStyle{{0.75f, 0.72f, 0.66f}, Texture::Plaster, 0.25f, {}});
  if (const json* doors = r.find(j, "$", "doors")) {
    if (!doors->is_array()) r.fail("$.doors", "expected an array");
    for (size_t i = 0; i < doors->size(); ++i) {
      const std::string dp = "$.doors[" + std::to_string(i) + "]";
      Door d;
      d.wall = r.string((*doors)[i], dp, "wall", "");
      if (d.wall != "-x" && d.wall != "+x" && d.wall != "-y" && d.wall != "+y") r.fail(dp + ".wall", "one of -x, +x, -y, +y");
      d.from = r.number((*doors)[i], dp, "from", 0);
      d.to = r.number((*doors)[i], dp, "to", 0);
      d.height = r.positive((*doors)[i], dp, "height", 2.0);
      if (d.to <= d.from) r.fail(dp, "to must exceed from");
      s.doors.push_back(d);
    }
  }
  if (const json* obs = r.find(j, "$", "static_obstacles")) s.statics = parseStaticObstacles(*obs, baseDir, origin);
  const json* robot = r.find(j, "$", "robot");
  if (!robot) r.fail("$", "missing robot");
  parseRobot(r, *robot, "$.robot", s);
  if (const json* people = r.find(j, "$", "people")) {
    if (!people->is_array()) r.fail("$.people", "expected an array");
    for (size_t i = 0; i < people->size(); ++i)
      s.people.push_back(parsePerson(r, (*people)[i], "$.people[" + std::to_string(i) + "]"));
  }
  const json* cams = r.find(j, "$", "cameras");
  if (!cams) r.fail("$", "missing cameras");
  if (const json* ring = r.find(*cams, "$.cameras", "ring")) {
    s.cameras = ringCameras(r, *ring, "$.cameras.ring", s.cell);
  } else if (const json* files = r.find(*cams, "$.cameras", "files")) {
    if (!files->is_array() || files->empty()) r.fail("$.cameras.files", "expected a non-empty array");
    for (size_t i = 0; i < files->size(); ++i) {
      if (!(*files)[i].is_string()) r.fail("$.cameras.files[" + std::to_string(i) + "]", "expected a file name");
      s.cameras.push_back(r.load("$.cameras.files[" + std::to_string(i) + "]",
                                 [&] { return readCameraYaml(r.file((*files)[i].get<std::string>())); }));
      if (!s.cameras.back().hasExtrinsics)
        r.fail("$.cameras.files[" + std::to_string(i) + "]", "camera file has no extrinsics (rotation, translation)");
    }
  } else {
    r.fail("$.cameras", "give ring or files");
  }
  checkRig(s.cameras, s.cell, origin);
  if (const json* l = r.find(j, "$", "lighting")) {
    s.light.position = r.vec3(*l, "$.lighting", "position", s.light.position);
    s.light.intensity = r.number(*l, "$.lighting", "intensity", s.light.intensity);
    s.light.ambient = r.number(*l, "$.lighting", "ambient", s.light.ambient);
    s.light.drift = r.number(*l, "$.lighting", "drift", s.light.drift);
    s.light.driftPeriod = r.positive(*l, "$.lighting", "drift_period_s", s.light.driftPeriod);
    if (const json* off = r.find(*l, "$.lighting", "lamp_off")) {
      if (!off->is_array()) r.fail("$.lighting.lamp_off", "expected an array of [from, to] intervals in seconds");
      for (size_t i = 0; i < off->size(); ++i) {
        const std::string ip = "$.lighting.lamp_off[" + std::to_string(i) + "]";
        const json& iv = (*off)[i];
        if (!iv.is_array() || iv.size() != 2) r.fail(ip, "expected [from, to] in seconds");
        const double from = r.number(iv[0], ip + "[0]"), to = r.number(iv[1], ip + "[1]");
        if (!(to > from)) r.fail(ip, "the interval must end after it starts");
        s.light.offIntervals.emplace_back(from, to);
      }
    }
  }
  if (const json* n = r.find(j, "$", "sensor")) {
    s.sensor.noiseSigma = r.number(*n, "$.sensor", "noise_sigma", s.sensor.noiseSigma);
    s.sensor.colorDrift = r.number(*n, "$.sensor", "color_drift", s.sensor.colorDrift);
    s.sensor.driftPeriod = r.positive(*n, "$.sensor", "drift_period_s", s.sensor.driftPeriod);
    if (s.sensor.noiseSigma < 0 || s.sensor.colorDrift < 0) r.fail("$.sensor", "noise and drift must not be negative");
  }
  return s;
}

void checkRig(const std::vector<Camera>& cameras, const Box3& cell, const std::string& origin) {
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    const std::string who = origin + ": camera " + std::to_string(i) + " ('" + c.name + "')";
    if (c.width > kMaxImageSide || c.height > kMaxImageSide)
      throw InputError(who + " has " + std::to_string(c.width) + "x" + std::to_string(c.height) + " pixels; at most " +
                       std::to_string(kMaxImageSide) + " on a side are supported");
    for (size_t k = 0; k < i; ++k)
      if (cameras[k].name == c.name)
        throw InputError(who + " has the same name as camera " + std::to_string(k) + "; camera names must differ");
    if (!c.hasExtrinsics) continue;
    const Eigen::Vector3d p = c.center();
    const Eigen::Vector3d outside = (cell.lo - p).cwiseMax(p - cell.hi).cwiseMax(0.0);
    const double d = outside.norm();
    if (!std::isfinite(d) || d > kCameraReach) {
      std::ostringstream os;
      os.precision(3);
      os << who << " sits " << d << " m outside the cell; cameras must lie within " << kCameraReach << " m of it";
      throw InputError(os.str());
    }
  }
}

Scene loadScene(const std::string& path) {
  return parseScene(parseJsonFile(path, "scene description"), fs::path(path).parent_path().string(), path);
}

std::vector<StaticObstacle> parseStaticObstacles(const json& obstacles, const std::string& baseDir,
                                                const std::string& origin) {
  const Reader r{origin, baseDir};
  if (!obstacles.is_array()) r.fail("$.static_obstacles", "expected an array");
  std::vector<StaticObstacle> out;
  for (size_t i = 0; i < obstacles.size(); ++i)
    out.push_back(parseObstacle(r, obstacles[i], "$.static_obstacles[" + std::to_string(i) + "]"));
  return out;
}

const char* defaultSceneJson() { return hg_default_scene_json; }

Scene defaultScene() {
  return parseScene(json::parse(hg_default_scene_json), ".", "default scene");
}

json sceneToDatasetJson(const Scene& scene, const json& original) {
  json out = original;
  json obstacles = json::array();
  for (const auto& o : scene.statics) {
    json verts = json::array(), faces = json::array();
    for (const auto& v : o.mesh.vertices) verts.push_back({v.x(), v.y(), v.z()});
    for (const auto& f : o.mesh.faces) faces.push_back(f);
    obstacles.push_back({{"name", o.mesh.name},
                         {"color", {o.style.color.x(), o.style.color.y(), o.style.color.z()}},
                         {"texture", textureName(o.style.texture)},
                         {"scale", o.style.scale},
                         {"sway", {{"amplitude", o.style.sway.amplitude}, {"period_s", o.style.sway.period},
                                   {"wavelength", o.style.sway.wavelength}}},
                         {"vertices", verts},
                         {"faces", faces}});
  }
  out["static_obstacles"] = obstacles;
  json files = json::array();
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    char name[48];
    std::snprintf(name, sizeof name, "cameras/cam_%02u.yml", unsigned(i));
    files.push_back(name);
  }
  out["cameras"] = {{"files", files}};
  out["frames"] = scene.frames;
  return out;
}

}  // namespace hg

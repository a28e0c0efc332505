#include "host/capture/brep_export.h"

#include <cstdio>
#include <optional>
#include <filesystem>
#include <sstream>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/capture/plane_geometry.h"
#include "host/io/json_file.h"
#include "host/synth/scene.h"

namespace hg {

namespace {

struct FaceBounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
};

int findRoot(std::vector<int>& parent, int a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

}  // namespace

void writeBrepObj(const std::string& path, const CapturedBrep& brep) {
  std::ostringstream os;
  os << "# hullgraph capture: planar B-Rep of the static obstacles (faces as captured)\n";
  os << "# error bound " << brep.errorBound << " m\n";
  size_t base = 1, index = 0;
  char line[160];
  for (const auto& f : brep.faces) {
    if (f.role != FaceRole::Obstacle || f.outline.size() < 3) continue;
    std::snprintf(line, sizeof line, "o face_%zu\n# %u frames, plane sigma %.2f mm, area %.4f m^2\n", index++,
                  f.frames, f.planeSigma * 1e3, f.area);
    os << line;
    for (const auto& v : f.outline) {
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", v.x(), v.y(), v.z());
      os << line;
    }
    os << "f";
    for (size_t k = 0; k < f.outline.size(); ++k) os << ' ' << base + k;
    os << '\n';
    base += f.outline.size();
  }
  OutputFile file(path);
  file.write(os.str());
  file.commit();
}

std::vector<PolygonMesh> conservativeObstacles(const CapturedBrep& brep) {
  const double m = brep.errorBound;
  std::vector<size_t> idx;
  std::vector<FaceBounds> bounds;
  double lowest = 1e30;
  for (size_t i = 0; i < brep.faces.size(); ++i) {
    for (const auto& v : brep.faces[i].outline) lowest = std::min(lowest, v.z());
    if (brep.faces[i].role != FaceRole::Obstacle || brep.faces[i].outline.size() < 3) continue;
    FaceBounds b;
    for (const auto& v : brep.faces[i].outline) {
      b.lo = b.lo.cwiseMin(v);
      b.hi = b.hi.cwiseMax(v);
    }
    idx.push_back(i);
    bounds.push_back(b);
  }
  const double floorZ = brep.floorHeight.value_or(lowest);
  // Faces within the bound plus a gap of each other are one obstacle (a table's top and legs).
  const double join = 2 * m + kClusterGap;
  std::vector<int> parent(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) parent[i] = int(i);
  for (size_t i = 0; i < idx.size(); ++i)
    for (size_t j = i + 1; j < idx.size(); ++j) {
      const bool apart = ((bounds[i].lo.array() - join > bounds[j].hi.array()) ||
                          (bounds[j].lo.array() - join > bounds[i].hi.array())).any();
      if (!apart) parent[findRoot(parent, int(j))] = findRoot(parent, int(i));
    }
  // The prism of a group of faces (indices into idx), or nothing when it has no area.
  std::vector<PolygonMesh> out;
  auto prism = [&](const std::vector<size_t>& members) -> std::optional<PolygonMesh> {
    bg::model::multi_point<Point2> footprint;
    double top = -1e30;
    for (size_t i : members)
      for (const auto& v : brep.faces[idx[i]].outline) {
        bg::append(footprint, Point2(v.x(), v.y()));
        top = std::max(top, v.z());
      }
    // The footprint's points grown by the bound (squares around each), then their hull: a
    // cluster of vertical faces alone (a shelf's side panel) has a footprint of no area, and
    // must still become a slab, not vanish.
    MultiPolygon2 grown;
    bg::buffer(footprint, grown, bg::strategy::buffer::distance_symmetric<double>(std::max(m, kMinSlab)),
               bg::strategy::buffer::side_straight(), bg::strategy::buffer::join_miter(),
               bg::strategy::buffer::end_flat(), bg::strategy::buffer::point_square());
    Polygon2 hull;
    bg::convex_hull(grown, hull);
    bg::correct(hull);
    std::vector<Point2> ring(hull.outer().begin(), hull.outer().end());
    if (ring.size() >= 2 && bg::equals(ring.front(), ring.back())) ring.pop_back();
    if (ring.size() < 3 || bg::area(hull) <= 0) return std::nullopt;
    PolygonMesh mesh;
    const uint32_t n = uint32_t(ring.size());
    const double z0 = floorZ - m, z1 = top + m;
    for (const auto& p : ring) mesh.vertices.emplace_back(p.x(), p.y(), z0);
    for (const auto& p : ring) mesh.vertices.emplace_back(p.x(), p.y(), z1);
    std::vector<uint32_t> bottom, lid;
    for (uint32_t k = 0; k < n; ++k) {
      bottom.push_back(n - 1 - k);  // counter-clockwise seen from below
      lid.push_back(n + k);
      const uint32_t k1 = (k + 1) % n;
      mesh.faces.push_back({k, k1, n + k1, n + k});
    }
    mesh.faces.push_back(bottom);
    mesh.faces.push_back(lid);
    return mesh;
  };
  // A group spanning much of the cell is not one obstacle but faces chained together (a wall
  // left bent by drift and taken for an obstacle): its prism would hold the cameras themselves
  // and hide nothing. Its faces then become prisms one by one.
  const double cellFloor = brep.cell ? (brep.cell->hi.x() - brep.cell->lo.x()) * (brep.cell->hi.y() - brep.cell->lo.y()) : 0;
  auto emit = [&](std::optional<PolygonMesh> mesh) {
    if (!mesh) return;
    mesh->name = "captured_obstacle_" + std::to_string(out.size());
    out.push_back(std::move(*mesh));
  };
  for (size_t r = 0; r < idx.size(); ++r) {
    if (findRoot(parent, int(r)) != int(r)) continue;
    std::vector<size_t> members;
    for (size_t i = 0; i < idx.size(); ++i)
      if (findRoot(parent, int(i)) == int(r)) members.push_back(i);
    std::optional<PolygonMesh> whole = prism(members);
    double footprint = 0;
    if (whole) {  // the lid, the mesh's last face, is the footprint
      std::vector<Eigen::Vector3d> lid;
      for (uint32_t v : whole->faces.back()) lid.push_back(whole->vertices[v]);
      footprint = outlineArea(lid, Eigen::Vector3d::UnitZ());
    }
    if (cellFloor > 0 && footprint > kMaxClusterShare * cellFloor && members.size() > 1) {
      for (size_t i : members) emit(prism({i}));
    } else {
      emit(std::move(whole));
    }
  }
  return out;
}

nlohmann::json brepSceneJson(const CapturedBrep& brep) {
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& mesh : conservativeObstacles(brep)) {
    nlohmann::json verts = nlohmann::json::array(), faces = nlohmann::json::array();
    for (const auto& v : mesh.vertices) verts.push_back({v.x(), v.y(), v.z()});
    for (const auto& f : mesh.faces) faces.push_back(f);
    obstacles.push_back({{"name", mesh.name}, {"vertices", verts}, {"faces", faces}});
  }
  return {{"static_obstacles", obstacles},
          {"capture", {{"error_bound_m", brep.errorBound},
                       {"note", "the conservative closure: per obstacle (faces within 2 x bound + 5 cm of each other) "
                                "the prism of its convex footprint grown by the bound, from the floor to its top plus "
                                "the bound; the faces as captured are in the OBJ"}}}};
}

void writeBrepSceneJson(const std::string& path, const CapturedBrep& brep, const nlohmann::json& extra) {
  nlohmann::json j = brepSceneJson(brep);
  if (extra.is_object())
    for (auto it = extra.begin(); it != extra.end(); ++it) j["capture"][it.key()] = it.value();
  OutputFile file(path);
  file.write(j.dump(1) + "\n");
  file.commit();
}

std::vector<PolygonMesh> readStaticBreps(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such file");
  const std::string ext = fs::path(path).extension().string();
  std::vector<PolygonMesh> out;
  if (ext == ".obj" || ext == ".OBJ") {
    out.push_back(readObj(path));
    if (out.back().faces.empty()) throw InputError(path + ": no faces");
    return out;
  }
  const nlohmann::json j = parseJsonFile(path, "static B-Rep file");
  if (!j.is_object() || !j.contains("static_obstacles"))
    throw InputError(path + ": expected a JSON object with \"static_obstacles\" (or an .obj file)");
  const std::string base = fs::path(path).parent_path().string();
  for (auto& o : parseStaticObstacles(j["static_obstacles"], base.empty() ? "." : base, path)) out.push_back(std::move(o.mesh));
  return out;
}

}  // namespace hg

#include "host/io/mesh_io.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

void TriangleMesh::append(const TriangleMesh& other, const Eigen::Isometry3d& pose) {
  const uint32_t base = uint32_t(vertices.size());
  const Eigen::Isometry3f p = pose.cast<float>();
  for (const auto& v : other.vertices) vertices.push_back(p * v);
  for (const auto& t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

TriangleMesh PolygonMesh::triangulate() const {
  TriangleMesh m;
  for (const auto& v : vertices) m.vertices.push_back(v.cast<float>());
  for (const auto& f : faces)
    for (size_t k = 1; k + 1 < f.size(); ++k) m.triangles.push_back({f[0], f[k], f[k + 1]});
  return m;
}

PolygonMesh makeBox(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  PolygonMesh m;
  m.name = name;
  for (int k = 0; k < 8; ++k)
    m.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
  // Counter-clockwise seen from outside.
  m.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return m;
}

TriangleMesh makeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          int segments) {
  TriangleMesh m;
  const Eigen::Vector3d axis = b - a;
  if (axis.norm() < 1e-9 || radius <= 0) return m;
  const Eigen::Vector3d w = axis.normalized();
  const Eigen::Vector3d u = w.unitOrthogonal(), v = w.cross(u);
  for (int s = 0; s < segments; ++s) {
    const double phi = 2 * M_PI * s / segments;
    const Eigen::Vector3d off = radius * (std::cos(phi) * u + std::sin(phi) * v);
    m.vertices.push_back((a + off).cast<float>());
    m.vertices.push_back((b + off).cast<float>());
  }
  const uint32_t ca = uint32_t(m.vertices.size()), cb = ca + 1;
  m.vertices.push_back(a.cast<float>());
  m.vertices.push_back(b.cast<float>());
  for (int s = 0; s < segments; ++s) {
    const uint32_t i0 = 2 * s, i1 = 2 * ((s + 1) % segments);
    m.triangles.push_back({i0, i1, i0 + 1});
    m.triangles.push_back({i1, i1 + 1, i0 + 1});
    m.triangles.push_back({ca, i1, i0});
    m.triangles.push_back({cb, i0 + 1, i1 + 1});
  }
  return m;
}

namespace {

[[noreturn]] void fail(const std::string& path, size_t line, const std::string& what) {
  throw InputError(path + ":" + std::to_string(line) + ": " + what);
}

// Meshes are in metres: beyond this a coordinate is in the wrong units, and as a float it would
// stop being a usable position for Embree and the raster (1e39 is already infinite).
constexpr double kMaxCoordinate = 1e6;
constexpr size_t kMaxMeshBytes = size_t(256) << 20;

bool usable(double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinate; }

}  // namespace

PolygonMesh readObj(const std::string& path) {
  std::istringstream in(readInputFile(path, kMaxMeshBytes, "OBJ mesh"));
  PolygonMesh m;
  m.name = std::filesystem::path(path).stem().string();
  std::string line;
  size_t lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z) || !usable(x) || !usable(y) || !usable(z))
        fail(path, lineNo, "a vertex needs three coordinates within 1e6 m");
      m.vertices.emplace_back(x, y, z);
    } else if (tag == "f") {
      std::vector<uint32_t> face;
      std::string tok;
      while (ls >> tok) {
        long idx = 0;
        try {
          size_t used = 0;
          idx = std::stol(tok, &used);
          if (used < tok.size() && tok[used] != '/') throw std::invalid_argument(tok);
        } catch (const std::exception&) {
          fail(path, lineNo, "bad face index '" + tok + "'");
        }
        const long n = long(m.vertices.size());
        const long resolved = idx < 0 ? n + idx : idx - 1;
        if (idx == 0 || resolved < 0 || resolved >= n)
          fail(path, lineNo, "face index " + tok + " out of range (" + std::to_string(n) +
                                 " vertices so far)");
        face.push_back(uint32_t(resolved));
      }
      if (face.size() < 3) fail(path, lineNo, "a face needs at least three vertices");
      m.faces.push_back(std::move(face));
    }
  }
  if (m.faces.empty()) throw InputError(path + ": OBJ file has no faces");
  return m;
}

TriangleMesh readStl(const std::string& path) {
  const std::string data = readInputFile(path, kMaxMeshBytes, "STL mesh");
  TriangleMesh m;
  auto addTri = [&](const std::array<Eigen::Vector3f, 3>& t) {
    const uint32_t b = uint32_t(m.vertices.size());
    for (const auto& v : t) m.vertices.push_back(v);
    m.triangles.push_back({b, b + 1, b + 2});
  };
  // Binary STL: 80-byte header, a count, 50 bytes per triangle. Some binary files begin with
  // "solid" too, so the size decides.
  if (data.size() >= 84) {
    uint32_t count;
    std::memcpy(&count, data.data() + 80, 4);
    if (data.size() == 84 + uint64_t(count) * 50) {
      for (uint32_t i = 0; i < count; ++i) {
        std::array<Eigen::Vector3f, 3> t;
        for (int k = 0; k < 3; ++k) std::memcpy(t[k].data(), data.data() + 84 + i * 50 + 12 + k * 12, 12);
        for (const auto& v : t)
          if (!usable(v.x()) || !usable(v.y()) || !usable(v.z()))
            throw InputError(path + ": binary STL vertex not finite or beyond 1e6 m");
        addTri(t);
      }
      if (m.triangles.empty()) throw InputError(path + ": STL file has no triangles");
      return m;
    }
  }
  std::istringstream ls(data);
  std::string tok;
  if (!(ls >> tok) || tok != "solid")
    throw InputError(path + ": neither binary STL (size does not match its triangle count) nor ASCII STL");
  std::array<Eigen::Vector3f, 3> t;
  int nv = 0;
  while (ls >> tok) {
    if (tok == "vertex") {
      if (nv == 3) throw InputError(path + ": a facet with more than three vertices");
      float x, y, z;
      if (!(ls >> x >> y >> z) || !usable(x) || !usable(y) || !usable(z))
        throw InputError(path + ": bad vertex in ASCII STL (three numbers within 1e6 m)");
      t[nv++] = {x, y, z};
    } else if (tok == "endfacet") {
      if (nv != 3) throw InputError(path + ": a facet without three vertices");
      addTri(t);
      nv = 0;
    }
  }
  if (m.triangles.empty()) throw InputError(path + ": STL file has no triangles");
  return m;
}

TriangleMesh readTriangleMesh(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj" || ext == ".OBJ") return readObj(path).triangulate();
  if (ext == ".stl" || ext == ".STL") return readStl(path);
  throw InputError(path + ": unknown mesh format (expected .obj or .stl)");
}

}  // namespace hg

#pragma once
// Triangle meshes and polygonal B-Reps with Wavefront OBJ and STL (ASCII and binary) readers.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace hg {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;

  void append(const TriangleMesh& other, const Eigen::Isometry3d& pose);
  size_t size() const { return triangles.size(); }
};

// A planar polyhedron: faces are planar polygons (indices into vertices, counter-clockwise seen
// from outside). The paper's static obstacles are of this kind.
struct PolygonMesh {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<uint32_t>> faces;

  TriangleMesh triangulate() const;  // fan triangulation; faces are convex
};

// An axis-aligned box as six quads.
PolygonMesh makeBox(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
// A closed cylinder around the segment a-b, `segments` sides.
TriangleMesh makeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          int segments = 16);

// Wavefront OBJ: v and f records (f with v, v/vt, v//vn, v/vt/vn and negative indices); other
// records ignored. Throws InputError naming the file and line on malformed input.
PolygonMesh readObj(const std::string& path);
// STL, ASCII or binary.
TriangleMesh readStl(const std::string& path);
// By extension: .obj or .stl.
TriangleMesh readTriangleMesh(const std::string& path);

}  // namespace hg

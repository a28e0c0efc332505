// OBJ and STL readers: the index forms people's files use, and one clear error per bad file.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "engine/error.h"
#include "host/io/mesh_io.h"
#include "test_support.h"

namespace hg {
namespace {

std::string write(const test::TempDir& dir, const std::string& name, const std::string& text) {
  const std::string p = (dir.path() / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

void expectError(const std::string& path, const std::string& fragment) {
  try {
    readTriangleMesh(path);
    ADD_FAILURE() << path << " accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MeshIo, ObjIndexForms) {
  test::TempDir dir;
  const auto p = write(dir, "quad.obj",
                       "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                       "f 1/1/1 2/1/1 3//1 4\nf -4 -2 -1\n");
  const PolygonMesh m = readObj(p);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_EQ(m.faces[0], (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.faces[1], (std::vector<uint32_t>{0, 2, 3}));
  EXPECT_EQ(readTriangleMesh(p).size(), 3u);  // the quad fans into two triangles
}

TEST(MeshIo, BoxIsClosedAndOutwardFacing) {
  const PolygonMesh b = makeBox("b", {0, 0, 0}, {1, 2, 3});
  ASSERT_EQ(b.faces.size(), 6u);
  for (const auto& f : b.faces) {
    const Eigen::Vector3d n = (b.vertices[f[1]] - b.vertices[f[0]]).cross(b.vertices[f[2]] - b.vertices[f[0]]);
    const Eigen::Vector3d c = (b.vertices[f[0]] + b.vertices[f[2]]) / 2;
    EXPECT_GT(n.dot(c - Eigen::Vector3d(0.5, 1, 1.5)), 0);
  }
}

TEST(MeshIo, StlAsciiAndBinary) {
  test::TempDir dir;
  const auto a = write(dir, "t.stl",
                       "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                       "endloop\nendfacet\nendsolid t\n");
  EXPECT_EQ(readTriangleMesh(a).size(), 1u);
  std::string bin(80, ' ');
  bin.replace(0, 5, "solid");  // binary files may start with "solid" too
  const uint32_t n = 2;
  bin.append(reinterpret_cast<const char*>(&n), 4);
  for (uint32_t t = 0; t < n; ++t) {
    const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, float(t)};
    bin.append(reinterpret_cast<const char*>(v), sizeof v);
    bin.append(2, '\0');
  }
  const TriangleMesh m = readTriangleMesh(write(dir, "b.stl", bin));
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.vertices[5].z(), 1.0f);
}

TEST(MeshIo, RejectsBadFiles) {
  test::TempDir dir;
  expectError((dir.path() / "none.obj").string(), "no such file");
  // Issue 14: coordinates a float cannot hold, or in the wrong units, stop at the reader.
  expectError(write(dir, "huge.obj", "v 1e300 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n"), "within 1e6 m");
  expectError(write(dir, "huge.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 1e30 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid\n"),
              "within 1e6 m");
  expectError(write(dir, "v.obj", "v 0 0\n"), "v.obj:1");
  expectError(write(dir, "i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "i.obj:4");
  expectError(write(dir, "t.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"), "at least three");
  expectError(write(dir, "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 a 3\n"), "bad face index");
  expectError(write(dir, "e.obj", "# nothing\n"), "no faces");
  expectError(write(dir, "g.stl", "garbage that is not an stl"), "neither binary");
  expectError(write(dir, "f.stl", "solid x\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n"),
              "three vertices");
  expectError(write(dir, "m.ply", "ply\n"), "unknown mesh format");
}

}  // namespace
}  // namespace hg

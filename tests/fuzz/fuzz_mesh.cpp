// Static obstacle meshes: OBJ (polygons) and STL (ASCII and binary), by the first byte.
#include "host/io/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool obj = data[0] & 1;
  const std::string path = hg::fuzz::writeScratch(obj ? "mesh.obj" : "mesh.stl", data + 1, size - 1);
  hg::fuzz::expectCleanRejection([&] {
    if (obj)
      hg::readObj(path);
    else
      hg::readTriangleMesh(path);
  });
  return 0;
}

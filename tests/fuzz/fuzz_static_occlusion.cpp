// The static occlusion octree file (.hgso) that reconstruct and the server load.
#include "host/occlusion/static_occlusion.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hg::fuzz::writeScratch("so.hgso", data, size);
  hg::fuzz::expectCleanRejection([&] { hg::StaticOcclusion::load(path); });
  return 0;
}

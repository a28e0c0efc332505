// robot/joints.csv. The first byte picks the frame count the rows are checked against.
#include "host/dataset/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  hg::fuzz::expectCleanRejection([&] { hg::parseJointsCsv(hg::fuzz::text(data + 1, size - 1), "joints.csv", data[0] % 32); });
  return 0;
}

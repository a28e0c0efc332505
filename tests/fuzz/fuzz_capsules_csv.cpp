// gt/capsules.csv. The first byte picks the frame count.
#include "host/dataset/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  hg::fuzz::expectCleanRejection([&] { hg::parseCapsulesCsv(hg::fuzz::text(data + 1, size - 1), "capsules.csv", data[0] % 64 + 1); });
  return 0;
}

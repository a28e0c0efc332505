// Kernel cache entries: the envelope check that stands between a file and the driver.
#include "engine/disk_cache.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto payload = hg::openCacheEntry({data, size});
  // A payload that passes must be exactly what a seal of it would give back.
  if (payload && hg::sealCacheEntry(*payload) != std::vector<uint8_t>(data, data + size)) __builtin_trap();
  return 0;
}

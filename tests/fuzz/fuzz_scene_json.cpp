// Scene descriptions: the bounded JSON reader, then the scene parser (file references resolve
// into an empty scratch folder, so they fail cleanly).
#include "host/io/json_file.h"
#include "host/synth/scene.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > hg::kMaxJsonBytes) return 0;
  hg::fuzz::expectCleanRejection([&] {
    const auto j = hg::parseJsonText(hg::fuzz::text(data, size), "fuzz.json");
    hg::parseScene(j, hg::fuzz::scratch().string(), "fuzz.json");
  });
  return 0;
}

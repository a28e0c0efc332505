// Camera calibration YAML, through the pre-checks into OpenCV's FileStorage parser.
#include "host/io/camera_yaml.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hg::fuzz::expectCleanRejection([&] { hg::parseCameraYamlInProcess(hg::fuzz::text(data, size), "fuzz.yml"); });
  return 0;
}

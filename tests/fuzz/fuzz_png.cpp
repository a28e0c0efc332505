// PNG frames and masks, as a dataset reads them: the IHDR header check openDataset runs on every
// frame, then the decode of a frame (8-bit grey or colour) and of a ground-truth mask and depth
// image, sized by the header.
#include "host/dataset/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hg;
  const std::string frame = fuzz::writeScratch("frames/cam_00/000000.png", data, size);
  for (const char* kind : {"person", "depth"})
    fuzz::writeScratch(std::string("gt/cam_00/000000_") + kind + ".png", data, size);
  fuzz::expectCleanRejection([&] {
    uint32_t w = 0, h = 0;
    pngImageSize(frame, w, h);
    if (w == 0 || h == 0 || uint64_t(w) * h > (1u << 22)) return;  // openDataset's calibration bounds this
    Dataset ds;
    ds.dir = fuzz::scratch().string();
    DatasetCamera dc;
    dc.camera.name = "cam_00";
    dc.camera.width = w;
    dc.camera.height = h;
    dc.framesDir = (fuzz::scratch() / "frames" / "cam_00").string();
    ds.cameras.push_back(dc);
    ds.frameCount = 1;
    ds.hasGroundTruth = true;
    fuzz::expectCleanRejection([&] { readDatasetFrame(ds, 0, 0); });
    fuzz::expectCleanRejection([&] { readGtMask(ds, 0, 0, "person"); });
    readGtDepth(ds, 0, 0);
  });
  return 0;
}

// Why background pixels come out foreground: for one camera of a dataset, every pixel outside
// the person and robot masks that the silhouette calls foreground after frame 40, classified by
// what the per-pixel network saw with the model as it was before the frame (no neuron fires; a
// neuron fires but its weight is too low; the network says background and the spatial network
// filled it). Usage: foreground_causes DATASET CAMERA BLEND_WEIGHT WEIGHT_GATE_OWN [PATTERNS]
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <cstdlib>
#include "kernels/segment/segment.h"
#include "kernels/segment/segment_core.h"
using namespace hg;
int main(int argc, char** argv) {
  const char* dir = argv[1];
  int cam = atoi(argv[2]);
  // The bench scenes' 8 fps and 4.5 s start-up.
  SegmentOptions o; o.setFrameRate(8); o.trainingFrames = 36;
  o.blendWeight = atof(argv[3]); o.weightGateOwn = atoi(argv[4]);
  if (argc > 5) o.patterns = atoi(argv[5]);
  char path[512];
  snprintf(path, sizeof path, "%s/frames/cam_%02d/%06d.png", dir, cam, 0);
  cv::Mat first = cv::imread(path);
  const int W = first.cols, H = first.rows;
  SegmentReference ref(o, W, H);
  long fgWall=0, unmatched=0, matchedWeak=0, spatialOnly=0, tot=0;
  for (int f = 0; f < 120; ++f) {
    snprintf(path, sizeof path, "%s/frames/cam_%02d/%06d.png", dir, cam, f);
    cv::Mat bgr = cv::imread(path), rgb; cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    snprintf(path, sizeof path, "%s/gt/cam_%02d/%06d_person.png", dir, cam, f);
    cv::Mat person = cv::imread(path, cv::IMREAD_GRAYSCALE);
    snprintf(path, sizeof path, "%s/gt/cam_%02d/%06d_robot.png", dir, cam, f);
    cv::Mat robot = cv::imread(path, cv::IMREAD_GRAYSCALE);
    std::vector<uint8_t> modelBefore(reinterpret_cast<const uint8_t*>(ref.model().data()), reinterpret_cast<const uint8_t*>(ref.model().data()) + ref.model().size()*4);
    std::vector<uint8_t> prevSil = ref.silhouette();
    ref.run(rgb.data, robot.data);
    if (f < 40) continue;
    const size_t plane = ((W*H+3)/4)*4;
    const SegmentBnnParams bp = segmentBnnParams(o, W, H, f, true);
    for (int i = 0; i < W*H; ++i) {
      if (person.data[i] || robot.data[i]) continue;
      ++tot;
      if (!ref.silhouette()[i]) continue;
      ++fgWall;
      if (modelBefore.empty()) continue;
      SegPixel m = segmentLoadPixel(modelBefore.data(), plane, o.patterns, i);
      const uint8_t* x = rgb.data + 3*i;
      uint32_t bestAct = 0, bestW = 0;
      for (uint32_t k = 0; k < o.patterns; ++k) { uint32_t a = segActivation(bp, segAbsDiff(x[0], m.r[k]), segAbsDiff(x[1], m.g[k]), segAbsDiff(x[2], m.b[k])); if (a > bestAct) { bestAct = a; bestW = m.w[k]; } }
      SegResult r = segmentPixel(bp, m, x[0], x[1], x[2], false, prevSil.empty() ? false : prevSil[i] != 0, false);
      if (r.prob < bp.fgThreshold) ++spatialOnly;
      else if (bestAct < bp.activationMin) ++unmatched;
      else ++matchedWeak;
    }
  }
  printf("background pixels fg %.3f of %ld; of those: no neuron fires %.3f, fires but weights too low %.3f, own bg but spatial fg %.3f\n",
         double(fgWall)/tot, tot, double(unmatched)/fgWall, double(matchedWeak)/fgWall, double(spatialOnly)/fgWall);
}

// Per camera: share of the image whose grey level moves by >= 40 over the first 16 frames (the
// start-up: nobody in view; robot-mask pixels excluded), the median of that range, and the sway's
// amplitude in pixels there (amplitude * focal / depth) as quartiles.
// Usage: scene_motion DATASET CAMERAS AMPLITUDE_M FOCAL_PX
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>
int main(int argc, char** argv) {
  const char* dir = argv[1];
  const int cams = atoi(argv[2]);
  const double amp = atof(argv[3]), focal = atof(argv[4]);
  for (int c = 0; c < cams; ++c) {
    cv::Mat lo, hi, robotAny;
    char path[512];
    for (int f = 0; f < 16; ++f) {
      snprintf(path, sizeof path, "%s/frames/cam_%02d/%06d.png", dir, c, f);
      cv::Mat g = cv::imread(path, cv::IMREAD_GRAYSCALE);
      snprintf(path, sizeof path, "%s/gt/cam_%02d/%06d_robot.png", dir, c, f);
      cv::Mat r = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (f == 0) { lo = g.clone(); hi = g.clone(); robotAny = r.clone(); }
      else { cv::min(lo, g, lo); cv::max(hi, g, hi); cv::max(robotAny, r, robotAny); }
    }
    snprintf(path, sizeof path, "%s/gt/cam_%02d/%06d_depth.png", dir, c, 0);
    cv::Mat depth = cv::imread(path, cv::IMREAD_UNCHANGED);
    std::vector<int> ranges;
    std::vector<double> px;
    const int n = lo.rows * lo.cols;
    for (int i = 0; i < n; ++i) {
      if (robotAny.data[i]) continue;
      const int range = hi.data[i] - lo.data[i];
      if (range < 40) continue;
      ranges.push_back(range);
      px.push_back(amp * focal / (depth.ptr<uint16_t>()[i] / 1000.0));
    }
    std::sort(ranges.begin(), ranges.end());
    std::sort(px.begin(), px.end());
    auto q = [](auto& v, double f) { return v.empty() ? 0.0 : double(v[size_t(f * (v.size() - 1))]); };
    printf("cam %d: moving %.1f %% of the image, range median %.0f levels, sway %.1f / %.1f / %.1f px (quartiles)\n", c,
           100.0 * ranges.size() / n, q(ranges, 0.5), q(px, 0.25), q(px, 0.5), q(px, 0.75));
  }
}

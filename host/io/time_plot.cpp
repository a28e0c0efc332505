#include "host/io/time_plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/io/png.h"

namespace hg {

void writeTimePlot(const std::string& path, const std::vector<double>& t, const std::vector<PlotPanel>& panels,
                   int width, int panelHeight) {
  const int left = 70, right = 170, top = 28, bottom = 26;
  const int height = int(panels.size()) * panelHeight;
  cv::Mat img(std::max(1, height), width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = t.empty() ? 0 : t.front(), t1 = t.empty() ? 1 : std::max(t.back(), t0 + 1e-9);
  const cv::Scalar grey(200, 200, 200), ink(40, 40, 40);
  for (size_t p = 0; p < panels.size(); ++p) {
    const PlotPanel& pn = panels[p];
    const int y0 = int(p) * panelHeight + top, y1 = int(p + 1) * panelHeight - bottom;
    const int x0 = left, x1 = width - right;
    auto X = [&](double s) { return x0 + int(std::lround((s - t0) / (t1 - t0) * (x1 - x0))); };
    auto Y = [&](double v) {
      const double f = (std::clamp(v, pn.lo, pn.hi) - pn.lo) / std::max(1e-12, pn.hi - pn.lo);
      return y1 - int(std::lround(f * (y1 - y0)));
    };
    cv::rectangle(img, {x0, y0}, {x1, y1}, grey);
    for (int k = 0; k <= 4; ++k) {
      const double v = pn.lo + (pn.hi - pn.lo) * k / 4;
      char txt[32];
      std::snprintf(txt, sizeof txt, "%.2f", v);
      cv::line(img, {x0, Y(v)}, {x1, Y(v)}, grey);
      cv::putText(img, txt, {4, Y(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
    }
    for (int k = 0; k <= 10; ++k) {
      const double s = t0 + (t1 - t0) * k / 10;
      char txt[32];
      std::snprintf(txt, sizeof txt, "%.1fs", s);
      cv::putText(img, txt, {X(s) - 14, y1 + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
    }
    cv::putText(img, pn.title, {x0, y0 - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink);
    for (size_t si = 0; si < pn.series.size(); ++si) {
      const PlotSeries& s = pn.series[si];
      // OpenCV draws BGR; the image is converted to RGB when written.
      const cv::Scalar c(255 * s.color.z(), 255 * s.color.y(), 255 * s.color.x());
      for (size_t i = 1; i < std::min(s.values.size(), t.size()); ++i)
        if (std::isfinite(s.values[i - 1]) && std::isfinite(s.values[i]))
          cv::line(img, {X(t[i - 1]), Y(s.values[i - 1])}, {X(t[i]), Y(s.values[i])}, c, 2, cv::LINE_AA);
      cv::line(img, {x1 + 10, y0 + 10 + 18 * int(si)}, {x1 + 30, y0 + 10 + 18 * int(si)}, c, 2);
      cv::putText(img, s.label, {x1 + 36, y0 + 14 + 18 * int(si)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
    }
  }
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  RgbImage png(uint32_t(rgb.cols), uint32_t(rgb.rows));
  std::copy(rgb.data, rgb.data + png.rgb.size(), png.rgb.begin());
  writePng(path, png);
}

}  // namespace hg

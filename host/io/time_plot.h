#pragma once
// Line plots of time series as a PNG, stacked panels sharing the time axis: what a person reads
// a closed-loop run from (distance, speed, true separation over time).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace hg {

struct PlotSeries {
  std::string label;
  std::vector<double> values;          // one per time sample; non-finite values leave a gap
  Eigen::Vector3f color{0, 0, 0};      // 0..1 RGB
};

struct PlotPanel {
  std::string title;
  std::vector<PlotSeries> series;
  double lo = 0, hi = 1;               // the value axis
};

// Writes the panels over times `t` (seconds) to a PNG of the given size. Throws InputError when
// the file cannot be written.
void writeTimePlot(const std::string& path, const std::vector<double>& t, const std::vector<PlotPanel>& panels,
                   int width = 1200, int panelHeight = 220);

}  // namespace hg

#pragma once
// The per-frame distribution of a measure over a run (server time, nodes checked): the tail is
// what a planner waiting for the next reconstruction feels, so reports carry p50, p95 and max
// beside the mean.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <nlohmann/json.hpp>

namespace hg {

struct Distribution {
  double mean = 0, p50 = 0, p95 = 0, p99 = 0, max = 0;
  size_t count = 0;

  // Nearest-rank percentiles (p95 of 20 values is the 19th smallest): a value that occurred.
  static Distribution of(std::vector<double> v) {
    Distribution d;
    d.count = v.size();
    if (v.empty()) return d;
    std::sort(v.begin(), v.end());
    auto rank = [&](double q) { return v[size_t(std::max(1.0, std::ceil(q * double(v.size())))) - 1]; };
    d.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    d.p50 = rank(0.50);
    d.p95 = rank(0.95);
    d.p99 = rank(0.99);
    d.max = v.back();
    return d;
  }
  nlohmann::json toJson() const { return {{"mean", mean}, {"p50", p50}, {"p95", p95}, {"p99", p99}, {"max", max}, {"frames", count}}; }
};

}  // namespace hg

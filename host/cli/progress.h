#pragma once
// A one-line progress bar on stderr for long CLI work; silent when stderr is not a terminal,
// so logs and CI output stay clean.
#include <chrono>
#include <string>

namespace hg {

class ProgressBar {
 public:
  ProgressBar(std::string label, size_t total);
  ~ProgressBar();
  void update(size_t done);
  void finish();

 private:
  std::string label_;
  size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, lastDraw_;
};

}  // namespace hg

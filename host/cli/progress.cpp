#include "host/cli/progress.h"

#include <unistd.h>

#include <cstdio>

namespace hg {

ProgressBar::ProgressBar(std::string label, size_t total)
    : label_(std::move(label)),
      total_(total ? total : 1),
      enabled_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(size_t done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  const int width = 30;
  const int filled = static_cast<int>(width * done / total_);
  const double secs = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%-24s [%.*s%*s] %zu/%zu %.1fs", label_.c_str(), filled,
               "##############################", width - filled, "", done, total_, secs);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\r%*s\r", 80, "");
  std::fflush(stderr);
}

}  // namespace hg

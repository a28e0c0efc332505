#pragma once
// Third-party libraries that print to stderr on their own (libpng's "libpng error: Read
// Error" under cv::imread, OctoMap's " done." after every write, GStreamer's pipeline warnings)
// would put lines before and after hullgraph's one-line error. While a QuietStderr lives, file
// descriptor 2 points at /dev/null; instances nest and may live on several threads at once (a
// count, under a lock). What is printed meanwhile by hullgraph itself is lost too, so scopes
// stay around single library calls, and the errors those calls report come back as exceptions.
namespace hg {

class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;
};

}  // namespace hg

#include "engine/quiet_stderr.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>

namespace hg {

namespace {
std::mutex gMutex;
int gDepth = 0;
int gSaved = -1;
}  // namespace

QuietStderr::QuietStderr() {
  std::lock_guard<std::mutex> lock(gMutex);
  if (gDepth++ > 0) return;
  std::fflush(stderr);
  gSaved = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (gSaved >= 0 && null >= 0) ::dup2(null, 2);
  if (null >= 0) ::close(null);
}

QuietStderr::~QuietStderr() {
  std::lock_guard<std::mutex> lock(gMutex);
  if (--gDepth > 0) return;
  std::fflush(stderr);
  if (gSaved >= 0) {
    ::dup2(gSaved, 2);
    ::close(gSaved);
    gSaved = -1;
  }
}

}  // namespace hg

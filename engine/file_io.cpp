#include "engine/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "engine/error.h"

namespace hg {

namespace {

std::string reason(int err) { return std::strerror(err); }

std::string bytesText(size_t n) {
  if (n >= (size_t(1) << 20)) return std::to_string(n >> 20) + " MiB";
  if (n >= 1024) return std::to_string(n >> 10) + " KiB";
  return std::to_string(n) + " bytes";
}

}  // namespace

std::string readInputFile(const std::string& path, size_t maxBytes, const char* what) {
  auto fail = [&](const std::string& why) -> std::string {
    throw InputError(path + ": " + why);
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return errno == ENOENT ? fail(std::string("no such file (") + what + ")")
                           : fail("cannot read (" + reason(errno) + ")");
  if (S_ISDIR(st.st_mode)) return fail(std::string("is a folder, expected a file (") + what + ")");
  if (!S_ISREG(st.st_mode)) return fail(std::string("not a regular file (") + what + ")");
  if (uint64_t(st.st_size) > maxBytes)
    return fail("is " + bytesText(size_t(st.st_size)) + ", more than the " + bytesText(maxBytes) +
                " a " + what + " may have");
  // O_NONBLOCK: the file may have been swapped for a FIFO since the stat.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail("cannot read (" + reason(errno) + ")");
  std::string out;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return fail("cannot read (" + reason(err) + ")");
    }
    if (n == 0) break;
    out.append(buf, size_t(n));
    if (out.size() > maxBytes) {
      ::close(fd);
      return fail(std::string("grew past the size limit while being read (") + what + ")");
    }
  }
  ::close(fd);
  return out;
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw InputError(path_ + ": is a folder, cannot write a file there");
    file_ = std::fopen(path_.c_str(), "wb");
    if (!file_) fail(errno);
    return;
  }
  static std::atomic<unsigned> counter{0};
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    tmp_.clear();
    fail(err);
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int err = errno;
    ::close(fd);
    fail(err);
  }
}

OutputFile::~OutputFile() {
  if (file_) std::fclose(file_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void OutputFile::fail(int err) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
  throw InputError(path_ + ": cannot write (" + reason(err) + ")");
}

void OutputFile::write(const void* data, size_t bytes) {
  if (!file_) throw InputError(path_ + ": cannot write (already closed)");
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) fail(errno ? errno : EIO);
}

void OutputFile::commit() {
  if (!file_) throw InputError(path_ + ": cannot write (already closed)");
  errno = 0;
  if (std::fflush(file_) != 0 || std::ferror(file_)) fail(errno ? errno : EIO);
  FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail(errno ? errno : EIO);
  if (tmp_.empty()) return;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail(errno);
  tmp_.clear();
}

void writeFileWhole(const std::string& path, std::string_view bytes) {
  OutputFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace hg

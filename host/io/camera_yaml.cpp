#include "host/io/camera_yaml.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <sstream>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

std::string inQuotes(const std::string& key) { return "'" + key + "'"; }

std::string shape(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

bool isVector(const cv::Mat& m, int n) {
  return (m.rows == n && m.cols == 1) || (m.rows == 1 && m.cols == n);
}

// The matrix under key as doubles; empty when the key is absent.
cv::Mat readMatrix(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.isNone()) return {};
  if (!node.isMap()) fail(path, inQuotes(key) + " must be an !!opencv-matrix");
  // Checked before OpenCV reads it: cv::read allocates rows x cols as the file claims before it
  // looks at the data (a fuzzer's "rows: 2^30" asked for 16 GiB). Calibration matrices are small.
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || int(rows) < 1 || int(cols) < 1 || int(rows) > 16 || int(cols) > 16)
    fail(path, inQuotes(key) + " must give 'rows' and 'cols' as integers in [1, 16]");
  if (!data.isSeq() || data.size() != size_t(int(rows)) * size_t(int(cols)))
    fail(path, inQuotes(key) + " must give 'data' as a list of rows x cols numbers");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    fail(path, inQuotes(key) + " is not a valid !!opencv-matrix (" + e.err + ")");
  }
  if (m.empty() || m.dims != 2 || m.channels() != 1)
    fail(path, inQuotes(key) + " must be a non-empty single-channel matrix");
  m.convertTo(m, CV_64F);
  if (!cv::checkRange(m)) fail(path, inQuotes(key) + " holds a value that is not finite");
  return m;
}

uint32_t readPositiveInt(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode node = fs[key];
  if (node.isNone()) fail(path, std::string("missing required key ") + inQuotes(key));
  if (!node.isInt() || int(node) <= 0) fail(path, inQuotes(key) + " must be a positive integer");
  if (uint32_t(int(node)) > kMaxImageSide)
    fail(path, inQuotes(key) + " is " + std::to_string(int(node)) + "; at most " + std::to_string(kMaxImageSide) +
                   " pixels on a side are supported");
  return uint32_t(int(node));
}

// Which one of several alternative spellings of a key the file uses; empty when none. Two at
// once are refused: silently preferring one would hide a file that contradicts itself.
std::string pickKey(const cv::FileStorage& fs, const std::string& path,
                    std::initializer_list<const char*> keys) {
  std::string found;
  for (const char* key : keys) {
    if (fs[key].isNone()) continue;
    if (!found.empty()) fail(path, "both " + inQuotes(found) + " and " + inQuotes(key) + " given");
    found = key;
  }
  return found;
}

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r) {
  // Our own instead of cv::Rodrigues: that lives in calib3d, which this project does not link.
  const double angle = r.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

void readExtrinsics(const cv::FileStorage& fs, const std::string& path, Camera& cam) {
  const std::string rKey = pickKey(fs, path, {"rotation_matrix", "R", "rvec"});
  const std::string tKey = pickKey(fs, path, {"translation_vector", "T", "tvec"});
  if (rKey.empty() && tKey.empty()) {
    cam.hasExtrinsics = false;
    return;
  }
  if (rKey.empty())
    fail(path, inQuotes(tKey) + " given without a rotation (rotation_matrix, R or rvec)");
  if (tKey.empty())
    fail(path, inQuotes(rKey) + " given without a translation (translation_vector, T or tvec)");

  const cv::Mat r = readMatrix(fs, path, rKey);
  if (rKey == "rvec") {
    if (!isVector(r, 3)) fail(path, "'rvec' must be 3x1, found " + shape(r));
    cam.R = rodrigues({r.at<double>(0), r.at<double>(1), r.at<double>(2)});
  } else {
    if (r.rows != 3 || r.cols != 3) fail(path, inQuotes(rKey) + " must be 3x3, found " + shape(r));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) cam.R(i, j) = r.at<double>(i, j);
    // OpenCV writes 16 digits: beyond 1e-6 the matrix is wrong or hand-edited, not rounded.
    const double err =
        (cam.R.transpose() * cam.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const double det = cam.R.determinant();
    if (err > 1e-6 || det <= 0) {
      std::ostringstream os;
      os.precision(3);
      os << inQuotes(rKey) << " is not a rotation (|R^T R - I| = " << err << ", det = " << det
         << ")";
      fail(path, os.str());
    }
  }
  const cv::Mat t = readMatrix(fs, path, tKey);
  if (!isVector(t, 3)) fail(path, inQuotes(tKey) + " must be 3x1, found " + shape(t));
  cam.t = {t.at<double>(0), t.at<double>(1), t.at<double>(2)};
  cam.hasExtrinsics = true;
}

Camera parse(const cv::FileStorage& fs, const std::string& path) {
  if (!fs.root().isMap()) fail(path, "not an OpenCV FileStorage file (top level is not a map)");
  Camera cam;
  cam.width = readPositiveInt(fs, path, "image_width");
  cam.height = readPositiveInt(fs, path, "image_height");

  const cv::Mat K = readMatrix(fs, path, "camera_matrix");
  if (K.empty()) fail(path, "missing required key 'camera_matrix'");
  if (K.rows != 3 || K.cols != 3) fail(path, "'camera_matrix' must be 3x3, found " + shape(K));
  // Camera has no skew term; dropping a non-zero one would silently move every projection.
  if (K.at<double>(0, 1) != 0 || K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 ||
      K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1)
    fail(path, "'camera_matrix' must have the form [fx 0 cx; 0 fy cy; 0 0 1]");
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  if (cam.fx <= 0 || cam.fy <= 0) fail(path, "'camera_matrix' focal lengths must be positive");

  const cv::Mat d = readMatrix(fs, path, "distortion_coefficients");
  if (d.empty()) fail(path, "missing required key 'distortion_coefficients'");
  const int n = int(d.total());
  if (!(isVector(d, 4) || isVector(d, 5) || isVector(d, 8) || isVector(d, 12) || isVector(d, 14)))
    fail(path,
         "'distortion_coefficients' must have 4, 5, 8, 12 or 14 elements in one row or "
         "column, found " +
             shape(d));
  for (int i = 0; i < n; ++i) {
    const double v = d.at<double>(i);
    if (i < 5)
      cam.dist[size_t(i)] = v;
    else if (v != 0)
      fail(path, "'distortion_coefficients' has a non-zero coefficient " + std::to_string(i + 1) +
                     " of " + std::to_string(n) + "; hullgraph supports k1 k2 p1 p2 k3 only");
  }

  readExtrinsics(fs, path, cam);

  const cv::FileNode name = fs["camera_name"];
  if (!name.isNone() && !name.isString()) fail(path, "'camera_name' must be a string");
  cam.name = name.isString() ? std::string(name) : std::string();
  if (cam.name.empty()) cam.name = std::filesystem::path(path).stem().string();
  return cam;
}

// OpenCV's parse errors carry "<name>(<line>): <problem>" in func (the name is empty for a
// memory buffer) and the parser's function name in err (the two are swapped in
// CV_PARSE_ERROR_CPP); other errors describe themselves in err.
std::string describe(const cv::Exception& e) {
  if (e.code != cv::Error::StsParseError) return e.err;
  const std::string& where = e.func;
  const size_t open = where.find('(');
  const size_t close = where.find("): ", open == std::string::npos ? 0 : open);
  if (open == std::string::npos || close == std::string::npos || close <= open + 1) return where;
  return "line " + where.substr(open + 1, close - open - 1) + ": " + where.substr(close + 3);
}

cv::Mat toMat(const Eigen::MatrixXd& m) {
  cv::Mat out(int(m.rows()), int(m.cols()), CV_64F);
  for (int i = 0; i < out.rows; ++i)
    for (int j = 0; j < out.cols; ++j) out.at<double>(i, j) = m(i, j);
  return out;
}

}  // namespace

namespace {

// Refuses what OpenCV's parser would mishandle before it sees it: NUL bytes (it reads a C
// string and would stop early) and flow collections nested deeper than kMaxCameraYamlNesting.
// Quoted scalars and comments are skipped, so a bracket inside them does not count.
void checkYamlText(std::string_view text, const std::string& path) {
  if (text.find('\0') != std::string_view::npos) fail(path, "holds a NUL byte; not a YAML text file");
  int depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n')) {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      for (++i; i < text.size() && text[i] != c && text[i] != '\n'; ++i)
        if (c == '"' && text[i] == '\\') ++i;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxCameraYamlNesting)
        fail(path, "collections nested deeper than " + std::to_string(kMaxCameraYamlNesting) +
                       " levels; not a camera calibration");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}



Camera parseInProcess(std::string_view text, const std::string& path) {
  try {
    // FileStorage tells YAML from XML and JSON by the first bytes (or the name): a memory
    // buffer needs the "%YAML" header OpenCV writes or it may take the text for another format.
    const std::string buffer(text);
    cv::FileStorage fs(buffer, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) fail(path, "not a valid OpenCV FileStorage YAML file");
    return parse(fs, path);
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    fail(path, "not a valid OpenCV FileStorage YAML file (" + describe(e) + ")");
  } catch (const std::exception& e) {
    // OpenCV 4.6's YAML parser lets std::length_error escape on some malformed keys (found by
    // tests/fuzz/fuzz_camera_yaml; the repro is tests/fuzz/regressions/camera_yaml/length_error.yml).
    fail(path, std::string("not a valid OpenCV FileStorage YAML file (the parser failed: ") + e.what() + ")");
  }
}

// The child's answer on the pipe: 'C' and the camera's fields, or 'E' and the error text.
void writeAll(int fd, const void* p, size_t n) {
  const char* c = static_cast<const char*>(p);
  while (n) {
    const ssize_t k = ::write(fd, c, n);
    if (k <= 0) return;
    c += k;
    n -= size_t(k);
  }
}

// OpenCV 4.6's YAML parser can loop forever on some malformed input (found by
// tests/fuzz/fuzz_camera_yaml, repro tests/fuzz/regressions/camera_yaml/parser_hang.yml), so it
// runs in a child process with a time limit: a file that hangs it is refused, not waited on.
Camera parseInChild(std::string_view text, const std::string& path) {
  int fds[2];
  if (::pipe(fds) != 0) return parseInProcess(text, path);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return parseInProcess(text, path);
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::string out;
    try {
      const Camera c = parseInProcess(text, path);
      out.assign(1, 'C');
      const uint32_t nameBytes = uint32_t(c.name.size());
      auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
      put(&nameBytes, 4);
      out += c.name;
      put(&c.width, 4);
      put(&c.height, 4);
      for (double v : {c.fx, c.fy, c.cx, c.cy}) put(&v, 8);
      put(c.dist.data(), 40);
      put(c.R.data(), 72);
      put(c.t.data(), 24);
      const char ext = c.hasExtrinsics;
      put(&ext, 1);
    } catch (const std::exception& e) {
      out.assign(1, 'E');
      out.append(e.what());
    }
    writeAll(fds[1], out.data(), out.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string in;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  bool timedOut = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, int(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      timedOut = r == 0;
      break;
    }
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    in.append(buf, size_t(n));
  }
  ::close(fds[0]);
  if (timedOut) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timedOut) fail(path, "OpenCV's YAML parser did not finish within 5 s; not a camera calibration");
  if (in.empty() || (in[0] != 'C' && in[0] != 'E'))
    fail(path, "OpenCV's YAML parser failed on this file (no answer from the parsing process)");
  if (in[0] == 'E') throw InputError(in.substr(1));
  Camera c;
  size_t at = 1;
  auto get = [&](void* p, size_t n) {
    if (at + n > in.size()) fail(path, "OpenCV's YAML parser failed on this file (a short answer)");
    std::memcpy(p, in.data() + at, n);
    at += n;
  };
  uint32_t nameBytes = 0;
  get(&nameBytes, 4);
  c.name.resize(nameBytes);
  get(c.name.data(), nameBytes);
  get(&c.width, 4);
  get(&c.height, 4);
  for (double* v : {&c.fx, &c.fy, &c.cx, &c.cy}) get(v, 8);
  get(c.dist.data(), 40);
  get(c.R.data(), 72);
  get(c.t.data(), 24);
  char ext = 0;
  get(&ext, 1);
  c.hasExtrinsics = ext != 0;
  return c;
}

}  // namespace

Camera parseCameraYaml(std::string_view text, const std::string& path) {
  if (text.empty()) fail(path, "empty file");
  checkYamlText(text, path);
  return parseInChild(text, path);
}

Camera parseCameraYamlInProcess(std::string_view text, const std::string& path) {
  if (text.empty()) fail(path, "empty file");
  checkYamlText(text, path);
  return parseInProcess(text, path);
}

Camera readCameraYaml(const std::string& path) {
  return parseCameraYaml(readInputFile(path, kMaxCameraYamlBytes, "camera calibration"), path);
}


void writeCameraYaml(const std::string& path, const Camera& cam) {
  try {
    // Encoded in memory and written whole: FileStorage checks neither its writes nor its close.
    cv::FileStorage fs;
    if (!fs.open(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML))
      fail(path, "cannot encode");
    fs << "image_width" << int(cam.width) << "image_height" << int(cam.height);
    fs << "camera_name" << cam.name;
    fs << "camera_matrix" << toMat(cam.cameraMatrix());
    Eigen::VectorXd dist(5);
    for (int i = 0; i < 5; ++i) dist[i] = cam.dist[size_t(i)];
    // FileStorage writes doubles as %.16e: 17 significant digits, enough to round-trip exactly.
    fs << "distortion_coefficients" << toMat(dist);
    if (cam.hasExtrinsics) {
      fs << "rotation_matrix" << toMat(cam.R);
      fs << "translation_vector" << toMat(cam.t);
    }
    writeFileWhole(path, fs.releaseAndGetString());
  } catch (const cv::Exception& e) {
    fail(path, "cannot write (" + e.err + ")");
  }
}

}  // namespace hg

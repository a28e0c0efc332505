#include "host/capture/sweep_reader.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/io/camera_yaml.h"
#include "host/io/json_file.h"
#include "host/synth/depth_sensor_model.h"

namespace hg {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// A text index file of a few hundred thousand lines at most (TUM's longest is ~10 MB).
constexpr size_t kMaxIndexBytes = size_t(256) << 20;

void requireFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": no such folder");
}

std::vector<fs::path> filesWithExtension(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && it->path().extension() == ext) out.push_back(it->path());
  if (ec) throw InputError(dir.string() + ": cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

// ---- sweep.json ----

double number(const json& j, const char* key, const std::string& origin) {
  if (!j.contains(key)) throw InputError(origin + ": missing \"" + key + "\"");
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InputError(origin + ": \"" + key + "\" must be a finite number");
  return v.get<double>();
}

uint64_t count(const json& j, const char* key, const std::string& origin) {
  const double v = number(j, key, origin);
  if (v < 0 || v != std::floor(v) || v > 1e9) throw InputError(origin + ": \"" + key + "\" must be a count");
  return uint64_t(v);
}

Eigen::Isometry3d isometryFromRows(const json& j, const std::string& origin) {
  if (!j.is_array() || j.size() != 16)
    throw InputError(origin + ": \"tracker_to_world\" must be 16 numbers (a 4x4 matrix, row-major)");
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
      throw InputError(origin + ": \"tracker_to_world\" must be 16 finite numbers");
    m(k / 4, k % 4) = j[k].get<double>();
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9 ||
      (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0)
    throw InputError(origin + ": \"tracker_to_world\" is not a rigid transform (rotation and translation)");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

Camera readPose(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": missing (every depth image needs its pose)");
  Camera c = readCameraYaml(path.string());
  if (!c.hasExtrinsics) throw InputError(path.string() + ": no extrinsics (a sweep's cameras need their poses)");
  return c;
}

// ---- TUM RGB-D ----

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

bool parseDouble(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && !s.empty() && std::isfinite(v);
}

// Calls f(lineNumber, fields) for every line that is neither empty nor a '#' comment.
template <class F>
void forEachRecord(const fs::path& path, const char* what, F&& f) {
  std::istringstream in(readInputFile(path.string(), kMaxIndexBytes, what));
  size_t number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    f(number, tokens(line));
  }
}

struct PoseSample {
  double t;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

struct DepthEntry {
  double t;
  std::string file;
  std::string where;  // "associations.txt:12", for errors
};

std::vector<PoseSample> readGroundTruth(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": missing (the sequence's poses)");
  std::vector<PoseSample> samples;
  forEachRecord(path, "TUM ground truth", [&](size_t line, const std::vector<std::string>& f) {
    double v[8];
    bool ok = f.size() == 8;
    for (size_t k = 0; ok && k < 8; ++k) ok = parseDouble(f[k], v[k]);
    const std::string where = path.string() + ":" + std::to_string(line);
    if (!ok) throw InputError(where + ": expected 'timestamp tx ty tz qx qy qz qw' (8 numbers)");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1) > 0.01) throw InputError(where + ": the rotation quaternion is not of unit length");
    samples.push_back({v[0], {v[1], v[2], v[3]}, q.normalized()});
  });
  if (samples.empty()) throw InputError(path.string() + ": no poses");
  std::stable_sort(samples.begin(), samples.end(), [](const PoseSample& a, const PoseSample& b) { return a.t < b.t; });
  return samples;
}

std::vector<DepthEntry> readDepthList(const fs::path& dir) {
  std::error_code ec;
  std::vector<DepthEntry> out;
  const fs::path assoc = dir / "associations.txt", list = dir / "depth.txt";
  auto isDepth = [](const std::string& f) { return f.rfind("depth/", 0) == 0; };
  if (fs::is_regular_file(assoc, ec)) {
    forEachRecord(assoc, "TUM associations", [&](size_t line, const std::vector<std::string>& f) {
      const std::string where = "associations.txt:" + std::to_string(line);
      double t1, t2;
      if (f.size() < 4 || !parseDouble(f[0], t1) || !parseDouble(f[2], t2))
        throw InputError((dir / where).string() + ": expected 't1 file1 t2 file2'");
      if (isDepth(f[1]))
        out.push_back({t1, f[1], where});
      else if (isDepth(f[3]))
        out.push_back({t2, f[3], where});
      else
        throw InputError((dir / where).string() + ": neither file is under depth/");
    });
  } else if (fs::is_regular_file(list, ec)) {
    forEachRecord(list, "TUM depth list", [&](size_t line, const std::vector<std::string>& f) {
      const std::string where = "depth.txt:" + std::to_string(line);
      double t;
      if (f.size() != 2 || !parseDouble(f[0], t)) throw InputError((dir / where).string() + ": expected 'timestamp filename'");
      out.push_back({t, f[1], where});
    });
  } else {
    throw InputError(dir.string() + ": neither associations.txt nor depth.txt (the list of depth images)");
  }
  return out;
}

// The ground truth at time t, or nothing when t lies outside its range or too far from a sample.
std::optional<Eigen::Isometry3d> poseAt(const std::vector<PoseSample>& gt, double t) {
  auto after = std::upper_bound(gt.begin(), gt.end(), t, [](double v, const PoseSample& s) { return v < s.t; });
  if (after == gt.begin()) return std::nullopt;
  const PoseSample& a = *(after - 1);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (after == gt.end() || a.t == t) {
    if (a.t != t) return std::nullopt;  // past the last sample
    pose.linear() = a.q.toRotationMatrix();
    pose.translation() = a.p;
    return pose;
  }
  const PoseSample& b = *after;
  if (std::min(t - a.t, b.t - t) > kTumMaxPoseGap) return std::nullopt;
  const double alpha = (t - a.t) / (b.t - a.t);
  pose.linear() = a.q.slerp(alpha, b.q).toRotationMatrix();
  pose.translation() = (1 - alpha) * a.p + alpha * b.p;
  return pose;
}

}  // namespace

std::vector<float> DepthSweep::depth(size_t i) const {
  if (i >= depthFiles.size())
    throw std::out_of_range("depth frame " + std::to_string(i) + " of a sweep of " + std::to_string(size()));
  const std::string& path = depthFiles[i];
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": missing");
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) throw InputError(path + ": cannot read the image");
  if (img.type() != CV_16UC1)
    throw InputError(path + ": " + std::to_string(img.elemSize1() * 8) + "-bit image with " +
                     std::to_string(img.channels()) + " channel(s), expected 16-bit single-channel depth");
  const Camera& cam = cameras.at(i);
  if (uint32_t(img.cols) != cam.width || uint32_t(img.rows) != cam.height)
    throw InputError(path + ": " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", expected " +
                     std::to_string(cam.width) + "x" + std::to_string(cam.height) + " (its camera's size)");
  const cv::Mat dense = img.isContinuous() ? img : img.clone();
  return depthToMetres(dense.ptr<uint16_t>(0), dense.total(), depthScale);
}

DepthSweep readSweepFolder(const std::string& dirArg) {
  fs::path dir(dirArg);
  requireFolder(dir);
  std::error_code ec;
  // A synth dataset folder holding its sweep.
  if (!fs::is_directory(dir / "depth", ec) && fs::is_directory(dir / "sweep" / "depth", ec)) dir /= "sweep";
  if (!fs::is_directory(dir / "depth", ec))
    throw InputError(dir.string() + ": not a depth sweep (no depth/ folder)");
  if (!fs::is_directory(dir / "cameras", ec))
    throw InputError(dir.string() + ": not a depth sweep (no cameras/ folder with the poses)");
  DepthSweep sweep;
  sweep.dir = dir.string();
  const auto images = filesWithExtension(dir / "depth", ".png");
  if (images.empty()) throw InputError((dir / "depth").string() + ": no PNG depth images");
  const bool hasTruth = fs::is_directory(dir / "truth", ec);
  for (const auto& img : images) {
    const std::string stem = img.stem().string();
    sweep.depthFiles.push_back(img.string());
    sweep.cameras.push_back(readPose(dir / "cameras" / (stem + ".yml")));
    if (hasTruth) sweep.truth.push_back(readPose(dir / "truth" / (stem + ".yml")));
  }

  const fs::path meta = dir / "sweep.json";
  if (!fs::exists(meta, ec)) {
    // The older layout: world poses, millimetres.
    sweep.worldFrame = true;
    return sweep;
  }
  const std::string origin = meta.string();
  const json j = parseJsonFile(origin, "sweep description");
  if (!j.is_object()) throw InputError(origin + ": not a JSON object");
  const uint64_t frames = count(j, "frames", origin);
  if (frames != sweep.size())
    throw InputError(origin + ": states " + std::to_string(frames) + " frames, depth/ holds " +
                     std::to_string(sweep.size()));
  const uint64_t width = count(j, "width", origin), height = count(j, "height", origin);
  for (size_t i = 0; i < sweep.size(); ++i)
    if (sweep.cameras[i].width != width || sweep.cameras[i].height != height)
      throw InputError(dir.string() + "/cameras/" + fs::path(sweep.depthFiles[i]).stem().string() + ".yml: " +
                       std::to_string(sweep.cameras[i].width) + "x" + std::to_string(sweep.cameras[i].height) +
                       ", sweep.json states " + std::to_string(width) + "x" + std::to_string(height));
  if (j.contains("depth_scale")) {
    sweep.depthScale = number(j, "depth_scale", origin);
    if (!(sweep.depthScale > 0)) throw InputError(origin + ": \"depth_scale\" must be positive");
  }
  const std::string frame = j.value("frame", std::string("world"));
  if (frame != "world" && frame != "tracker")
    throw InputError(origin + ": \"frame\" must be \"tracker\" or \"world\", not \"" + frame + "\"");
  sweep.worldFrame = frame == "world";
  if (j.contains("tracker_to_world")) sweep.trackerToWorld = isometryFromRows(j.at("tracker_to_world"), origin);
  return sweep;
}

Camera tumDefaultIntrinsics() {
  Camera c;
  c.name = "tum_default";
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 525.0;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

DepthSweep readTumSequence(const std::string& dirArg, const Camera* intrinsics) {
  const fs::path dir(dirArg);
  requireFolder(dir);
  const std::vector<PoseSample> gt = readGroundTruth(dir / "groundtruth.txt");
  const std::vector<DepthEntry> list = readDepthList(dir);
  const Camera model = intrinsics ? *intrinsics : tumDefaultIntrinsics();
  DepthSweep sweep;
  sweep.dir = dir.string();
  sweep.depthScale = 1.0 / 5000.0;
  sweep.worldFrame = true;
  std::error_code ec;
  for (const DepthEntry& e : list) {
    const fs::path file = dir / e.file;
    if (!fs::is_regular_file(file, ec))
      throw InputError(file.string() + ": missing (listed in " + (dir / e.where).string() + ")");
    const auto pose = poseAt(gt, e.t);  // camera to world
    if (!pose) {
      ++sweep.skipped;
      continue;
    }
    Camera c = model;
    c.name = fs::path(e.file).stem().string();
    c.R = pose->linear().transpose();
    c.t = -c.R * pose->translation();
    c.hasExtrinsics = true;
    sweep.cameras.push_back(c);
    sweep.depthFiles.push_back(file.string());
  }
  if (sweep.depthFiles.empty()) {
    char why[160];
    std::snprintf(why, sizeof why, ": none of the %zu depth images has a ground-truth pose within %g s", list.size(),
                  kTumMaxPoseGap);
    throw InputError(dir.string() + why);
  }
  return sweep;
}

}  // namespace hg

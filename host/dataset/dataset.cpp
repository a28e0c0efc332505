#include "host/dataset/dataset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <stdexcept>

#include "engine/error.h"
#include "engine/file_io.h"
#include "engine/quiet_stderr.h"
#include "host/io/camera_yaml.h"
#include "host/io/json_file.h"

namespace fs = std::filesystem;

namespace hg {
std::string frameStem(uint32_t frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06u", frame);
  return buf;
}

namespace {

// libpng and GStreamer print their own lines on a bad file; ours is the one that counts.
cv::Mat quietImread(const std::string& path, int flags) {
  const QuietStderr quiet;
  return cv::imread(path, flags);
}
cv::VideoCapture quietOpen(const std::string& path) {
  const QuietStderr quiet;
  return cv::VideoCapture(path);
}

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

std::string camName(uint32_t cam) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "cam_%02u", cam);
  return buf;
}


std::string sizeText(uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); }

const char* const kVideoExtensions[] = {".avi", ".mp4", ".mkv"};

bool isDigits(const std::string& s, size_t from, size_t count) {
  if (s.size() < from + count) return false;
  return std::all_of(s.begin() + from, s.begin() + from + count,
                     [](char c) { return c >= '0' && c <= '9'; });
}

// The NN of a name "cam_NN<suffix>", or -1.
int camIndex(const std::string& name, const std::string& suffix) {
  if (name.size() != 6 + suffix.size() || name.compare(0, 4, "cam_") != 0 ||
      !isDigits(name, 4, 2) || name.compare(6, std::string::npos, suffix) != 0)
    return -1;
  return std::stoi(name.substr(4, 2));
}

nlohmann::json readScene(const fs::path& path) {
  if (!fs::exists(path)) fail(path, "missing (every dataset needs a scene description)");
  nlohmann::json scene = parseJsonFile(path.string(), "scene description");
  if (!scene.is_object())
    fail(path, std::string("must hold a JSON object, found ") + scene.type_name());
  return scene;
}

// Reads every cameras/cam_NN.yml; a gap in the numbering (cam_01 missing while cam_02.yml or
// frames/cam_02 exists) names the first missing file.
std::vector<DatasetCamera> readCameras(const fs::path& dir) {
  const fs::path camDir = dir / "cameras";
  if (!fs::is_directory(camDir))
    fail(camDir, "missing (one calibration file per camera, cam_00.yml, ...)");
  const fs::path first = camDir / "cam_00.yml";
  if (!fs::exists(first)) fail(first, "missing (cameras are numbered from cam_00)");

  int last = 0;
  fs::path lastSeen = first;
  auto note = [&](int index, const fs::path& seen) {
    if (index > last) last = index, lastSeen = seen;
  };
  for (const auto& e : fs::directory_iterator(camDir))
    note(camIndex(e.path().filename().string(), ".yml"), e.path());
  if (fs::is_directory(dir / "frames"))
    for (const auto& e : fs::directory_iterator(dir / "frames")) {
      const std::string name = e.path().filename().string();
      note(camIndex(name, ""), e.path());
      for (const char* ext : kVideoExtensions) note(camIndex(name, ext), e.path());
    }
  for (int i = 1; i <= last; ++i) {
    const fs::path yml = camDir / (camName(uint32_t(i)) + ".yml");
    if (!fs::exists(yml))
      fail(yml,
           "missing, but " + lastSeen.string() + " exists (cameras are numbered consecutively)");
  }

  std::vector<DatasetCamera> cameras(size_t(last) + 1);
  for (size_t i = 0; i < cameras.size(); ++i)
    cameras[i].camera = readCameraYaml((camDir / (camName(uint32_t(i)) + ".yml")).string());
  return cameras;
}

// Finds the frames of one camera and returns how many there are.
uint32_t findFrames(const fs::path& dir, uint32_t index, DatasetCamera& cam) {
  const std::string name = camName(index);
  const fs::path folder = dir / "frames" / name;
  std::vector<fs::path> sources;
  if (fs::is_directory(folder)) sources.push_back(folder);
  for (const char* ext : kVideoExtensions)
    if (fs::is_regular_file(dir / "frames" / (name + ext)))
      sources.push_back(dir / "frames" / (name + ext));
  if (sources.empty())
    fail(folder, "no frames: neither this folder nor " + name + ".avi, .mp4 or .mkv exists");
  if (sources.size() > 1)
    fail(sources[0], "both this and " + sources[1].string() + " exist; keep one");

  if (sources[0] != folder) {
    cam.videoPath = sources[0].string();
    cv::VideoCapture video = quietOpen(cam.videoPath);
    if (!video.isOpened()) fail(sources[0], "cannot open the video");
    const double count = video.get(cv::CAP_PROP_FRAME_COUNT);
    if (!(count >= 1)) fail(sources[0], "the video reports no frames");
    return uint32_t(count);
  }

  cam.framesDir = folder.string();
  std::map<std::string, std::vector<uint32_t>> byExtension;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string file = e.path().filename().string();
    const std::string ext = file.size() == 10 ? file.substr(6) : std::string();
    if (isDigits(file, 0, 6) && (ext == ".png" || ext == ".jpg"))
      byExtension[ext].push_back(uint32_t(std::stoul(file.substr(0, 6))));
  }
  if (byExtension.empty()) fail(folder, "no frames (expected 000000.png, 000001.png, ...)");
  if (byExtension.size() > 1) fail(folder, "mixes .png and .jpg frames; use one kind per camera");
  cam.frameExtension = byExtension.begin()->first;
  std::vector<uint32_t>& frames = byExtension.begin()->second;
  std::sort(frames.begin(), frames.end());
  for (uint32_t i = 0; i < frames.size(); ++i)
    if (frames[i] != i)
      fail(folder / (frameStem(i) + cam.frameExtension),
           "missing, but " + (folder / (frameStem(frames.back()) + cam.frameExtension)).string() +
               " exists (frames are numbered consecutively from 000000)");
  return uint32_t(frames.size());
}

uint32_t bigEndian32(const unsigned char* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

// Width and height from the IHDR chunk, which the PNG format puts first: checking every frame
// of a long recording this way costs one small read per file instead of a decode.
void pngSize(const fs::path& path, uint32_t& width, uint32_t& height) {
  unsigned char head[26] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != sizeof head || std::memcmp(head, kSignature, 8) != 0 ||
      std::memcmp(head + 12, "IHDR", 4) != 0)
    fail(path, "not a PNG file");
  if (head[24] > 8) fail(path, std::to_string(head[24]) + "-bit PNG; frames must be 8-bit");
  width = bigEndian32(head + 16);
  height = bigEndian32(head + 20);
}

void checkFrameSizes(const fs::path& dir, uint32_t index, const DatasetCamera& dc,
                     uint32_t frameCount) {
  const Camera& cam = dc.camera;
  const std::string calib = (dir / "cameras" / (camName(index) + ".yml")).string();
  auto check = [&](const fs::path& file, uint32_t w, uint32_t h) {
    if (w != cam.width || h != cam.height)
      fail(file, "image is " + sizeText(w, h) + ", but " + calib + " says " +
                     sizeText(cam.width, cam.height));
  };
  if (!dc.videoPath.empty()) {
    cv::VideoCapture video = quietOpen(dc.videoPath);
    check(dc.videoPath, uint32_t(video.get(cv::CAP_PROP_FRAME_WIDTH)),
          uint32_t(video.get(cv::CAP_PROP_FRAME_HEIGHT)));
    return;
  }
  if (dc.frameExtension == ".jpg") {
    // No header shortcut for JPEG; the first frame stands for all.
    const fs::path file = fs::path(dc.framesDir) / (frameStem(0) + ".jpg");
    const cv::Mat first = quietImread(file.string(), cv::IMREAD_UNCHANGED);
    if (first.empty()) fail(file, "cannot read the image");
    check(file, uint32_t(first.cols), uint32_t(first.rows));
    return;
  }
  for (uint32_t f = 0; f < frameCount; ++f) {
    const fs::path file = fs::path(dc.framesDir) / (frameStem(f) + ".png");
    uint32_t w = 0, h = 0;
    pngSize(file, w, h);
    check(file, w, h);
  }
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

template <class T>
bool parseNumber(const std::string& s, T& value) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return false;
  if constexpr (std::is_floating_point_v<T>) return std::isfinite(value);
  return true;
}

// A CSV file as lines, through the same bounded reader as every other input.
std::string readCsv(const fs::path& path, const char* what) {
  if (!fs::exists(path)) fail(path, std::string("missing (") + what + ")");
  return readInputFile(path.string(), size_t(1) << 28, what);
}

}  // namespace

std::vector<JointRow> parseJointsCsv(std::string_view text, const std::string& path, uint32_t frameCount) {
  std::istringstream in{std::string(text)};
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = splitCsv(trim(line));
  bool headerOk = header.size() >= 3 && header[0] == "frame" && header[1] == "time_s";
  for (size_t k = 2; headerOk && k < header.size(); ++k) {
    // Compared without building "q" + N: GCC 12 reports a false -Wrestrict on that concatenation.
    headerOk = header[k].size() > 1 && header[k][0] == 'q' && header[k].substr(1) == std::to_string(k - 1);
  }
  if (!headerOk)
    fail(path, "line 1: the header must be 'frame,time_s,q1,...,qN' with N >= 1, found '" +
                   trim(line) + "'");

  std::vector<JointRow> rows;
  for (size_t lineNo = 2; std::getline(in, line); ++lineNo) {
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = splitCsv(trim(line));
    const std::string at = "line " + std::to_string(lineNo) + ": ";
    if (fields.size() != header.size())
      fail(path, at + "expected " + std::to_string(header.size()) + " columns, found " +
                     std::to_string(fields.size()));
    JointRow row{};
    if (!parseNumber(fields[0], row.frame))
      fail(path, at + "frame index '" + fields[0] + "' is not a non-negative integer");
    if (row.frame != rows.size())
      fail(path, at + "frame index " + fields[0] + " out of order (expected " +
                     std::to_string(rows.size()) + ")");
    row.q.resize(fields.size() - 2);
    for (size_t k = 1; k < fields.size(); ++k) {
      double& v = k == 1 ? row.time : row.q[k - 2];
      if (!parseNumber(fields[k], v))
        fail(path, at + "'" + fields[k] + "' in column " + header[k] + " is not a number");
    }
    if (!rows.empty() && row.time < rows.back().time)
      fail(path, at + "time " + fields[1] + " goes back (previous row: " + std::to_string(rows.back().time) + ")");
    rows.push_back(std::move(row));
  }
  if (rows.size() != frameCount)
    fail(path, std::to_string(rows.size()) + " rows, but the cameras have " +
                   std::to_string(frameCount) + " frames");
  return rows;
}

std::vector<CapsuleRow> parseCapsulesCsv(std::string_view text, const std::string& path, uint32_t frameCount) {
  static const char* const kHeader[] = {"frame", "person", "part", "ax", "ay", "az", "bx", "by", "bz", "radius"};
  std::istringstream in{std::string(text)};
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = splitCsv(trim(line));
  if (header.size() != std::size(kHeader) || !std::equal(header.begin(), header.end(), std::begin(kHeader)))
    fail(path, "line 1: the header must be 'frame,person,part,ax,ay,az,bx,by,bz,radius', found '" + trim(line) + "'");
  std::vector<CapsuleRow> rows;
  for (size_t lineNo = 2; std::getline(in, line); ++lineNo) {
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = splitCsv(trim(line));
    const std::string at = "line " + std::to_string(lineNo) + ": ";
    if (fields.size() != header.size())
      fail(path, at + "expected " + std::to_string(header.size()) + " columns, found " + std::to_string(fields.size()));
    CapsuleRow row{};
    if (!parseNumber(fields[0], row.frame) || row.frame >= frameCount)
      fail(path, at + "frame '" + fields[0] + "' is not a frame index below " + std::to_string(frameCount));
    if (!rows.empty() && row.frame < rows.back().frame) fail(path, at + "frames out of order");
    if (!parseNumber(fields[1], row.person)) fail(path, at + "person '" + fields[1] + "' is not a non-negative integer");
    if (fields[2].empty()) fail(path, at + "empty body part name");
    row.part = fields[2];
    double v[7];
    for (size_t k = 0; k < 7; ++k)
      if (!parseNumber(fields[3 + k], v[k]) || std::abs(v[k]) > 1e6)
        fail(path, at + "'" + fields[3 + k] + "' in column " + header[3 + k] + " is not a number within 1e6 m");
    row.a = {v[0], v[1], v[2]};
    row.b = {v[3], v[4], v[5]};
    row.radius = v[6];
    if (!(row.radius > 0)) fail(path, at + "radius must be positive");
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {

std::vector<JointRow> readJoints(const fs::path& path, uint32_t frameCount) {
  return parseJointsCsv(readCsv(path, "the robot's joint angles per frame"), path.string(), frameCount);
}

const char* const kGtKinds[] = {"person", "robot", "static", "depth"};

void checkGroundTruth(const Dataset& ds) {
  const fs::path gt = fs::path(ds.dir) / "gt";
  if (!fs::is_directory(gt)) fail(gt, "not a folder");
  for (uint32_t c = 0; c < ds.cameras.size(); ++c) {
    const fs::path folder = gt / camName(c);
    if (!fs::is_directory(folder)) fail(folder, "missing (gt/ exists, so every camera needs one)");
    // Every frame, by name (a stat each); verifyDatasetContents decodes them.
    for (uint32_t f = 0; f < ds.frameCount; ++f)
      for (const char* kind : kGtKinds)
        if (const std::string p = ds.gtPath(c, f, kind); !fs::is_regular_file(p))
          fail(p, "missing");
  }
  if (!fs::is_regular_file(gt / "capsules.csv")) fail(gt / "capsules.csv", "missing");
}

void checkIndex(const Dataset& ds, uint32_t cam, uint32_t frame) {
  if (cam >= ds.cameras.size())
    fail(ds.dir, "camera " + std::to_string(cam) + " out of range (" +
                     std::to_string(ds.cameras.size()) + " cameras)");
  if (frame >= ds.frameCount)
    fail(ds.dir, "frame " + std::to_string(frame) + " out of range (" +
                     std::to_string(ds.frameCount) + " frames)");
}

// One open capture per video and thread, so reading a video's frames in order decodes each once
// and no capture is shared between threads. Skipping uses grab() rather than seeking, which is
// not frame-exact on every codec and container.
cv::Mat readVideoFrame(const std::string& path, uint32_t frame) {
  struct Reader {
    cv::VideoCapture capture;
    fs::file_time_type modified;
    uint32_t next = 0;
  };
  thread_local std::map<std::string, Reader> readers;
  std::error_code ec;
  const fs::file_time_type modified = fs::last_write_time(path, ec);
  Reader& r = readers[path];
  if (!r.capture.isOpened() || r.modified != modified || frame < r.next) {
    r.capture.release();
    bool opened;
    {
      const QuietStderr quiet;
      opened = r.capture.open(path);
    }
    if (!opened) {
      readers.erase(path);
      fail(path, "cannot open the video");
    }
    r.modified = modified;
    r.next = 0;
  }
  cv::Mat image;
  for (; r.next < frame; ++r.next)
    if (!r.capture.grab()) break;
  if (r.next != frame || !r.capture.read(image)) {
    readers.erase(path);
    fail(path, "cannot read frame " + std::to_string(frame));
  }
  r.next = frame + 1;
  return image;
}

void checkSize(const cv::Mat& image, const std::string& where, const Camera& cam) {
  if (uint32_t(image.cols) != cam.width || uint32_t(image.rows) != cam.height)
    fail(where, "image is " + sizeText(uint32_t(image.cols), uint32_t(image.rows)) +
                    ", but the calibration says " + sizeText(cam.width, cam.height));
}

template <class T>
std::vector<T> pixels(const cv::Mat& image) {
  const cv::Mat c = image.isContinuous() ? image : image.clone();
  const T* p = c.ptr<T>();
  return std::vector<T>(p, p + c.total());
}

cv::Mat readGtImage(const Dataset& ds, uint32_t cam, uint32_t frame, const char* kind, int type) {
  checkIndex(ds, cam, frame);
  if (!ds.hasGroundTruth) fail(ds.dir, "has no ground truth (no gt/ folder)");
  const std::string path = ds.gtPath(cam, frame, kind);
  const cv::Mat image = quietImread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) fail(path, "cannot read the image");
  if (image.type() != type)
    fail(path, type == CV_16UC1 ? "must be a 16-bit grey PNG" : "must be an 8-bit grey PNG");
  checkSize(image, path, ds.cameras[cam].camera);
  return image;
}

}  // namespace

std::string Dataset::framePath(uint32_t cam, uint32_t frame) const {
  const DatasetCamera& c = cameras.at(cam);
  if (c.framesDir.empty()) return {};
  return (fs::path(c.framesDir) / (frameStem(frame) + c.frameExtension)).string();
}

std::string Dataset::gtPath(uint32_t cam, uint32_t frame, const char* kind) const {
  if (std::none_of(std::begin(kGtKinds), std::end(kGtKinds),
                   [&](const char* k) { return std::strcmp(k, kind) == 0; }))
    throw std::invalid_argument(std::string("unknown ground-truth kind '") + kind + "'");
  return (fs::path(dir) / "gt" / camName(cam) / (frameStem(frame) + "_" + kind + ".png")).string();
}

Dataset openDataset(const std::string& dir) {
  if (!fs::exists(dir)) fail(dir, "no such folder");
  if (!fs::is_directory(dir)) fail(dir, "not a folder");
  Dataset ds;
  ds.dir = dir;
  ds.scene = readScene(fs::path(dir) / "scene.json");
  ds.cameras = readCameras(dir);

  std::vector<uint32_t> counts;
  for (uint32_t c = 0; c < ds.cameras.size(); ++c)
    counts.push_back(findFrames(dir, c, ds.cameras[c]));
  for (uint32_t c = 1; c < ds.cameras.size(); ++c)
    if (counts[c] != counts[0]) {
      const DatasetCamera& dc = ds.cameras[c];
      fail(dc.videoPath.empty() ? dc.framesDir : dc.videoPath,
           camName(c) + " has " + std::to_string(counts[c]) + " frames, cam_00 has " +
               std::to_string(counts[0]));
    }
  ds.frameCount = counts[0];
  for (uint32_t c = 0; c < ds.cameras.size(); ++c)
    checkFrameSizes(dir, c, ds.cameras[c], ds.frameCount);

  ds.joints = readJoints(fs::path(dir) / "robot" / "joints.csv", ds.frameCount);
  if (fs::exists(fs::path(dir) / "gt")) {
    checkGroundTruth(ds);
    ds.hasGroundTruth = true;
  }
  return ds;
}

RgbImage readDatasetFrame(const Dataset& ds, uint32_t cam, uint32_t frame) {
  checkIndex(ds, cam, frame);
  const DatasetCamera& dc = ds.cameras[cam];
  cv::Mat image;
  std::string where;
  if (!dc.videoPath.empty()) {
    image = readVideoFrame(dc.videoPath, frame);
    where = dc.videoPath + " frame " + std::to_string(frame);
  } else {
    where = ds.framePath(cam, frame);
    image = quietImread(where, cv::IMREAD_UNCHANGED);
    if (image.empty()) fail(where, "cannot read the image");
  }
  if (image.depth() != CV_8U) fail(where, "must be an 8-bit image");
  checkSize(image, where, dc.camera);
  cv::Mat rgb;
  switch (image.channels()) {
    case 1:
      cv::cvtColor(image, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      fail(where, std::to_string(image.channels()) + " channels; expected grey or colour");
  }
  RgbImage out(dc.camera.width, dc.camera.height);
  const cv::Mat c = rgb.isContinuous() ? rgb : rgb.clone();
  std::memcpy(out.rgb.data(), c.ptr<uint8_t>(), out.rgb.size());
  return out;
}

std::vector<uint8_t> readGtMask(const Dataset& ds, uint32_t cam, uint32_t frame, const char* kind) {
  if (std::strcmp(kind, "depth") == 0)
    throw std::invalid_argument("readGtMask: 'depth' is not a mask; use readGtDepth");
  const cv::Mat image = readGtImage(ds, cam, frame, kind, CV_8UC1);
  std::vector<uint8_t> mask = pixels<uint8_t>(image);
  for (uint8_t v : mask)
    if (v != 0 && v != 255)
      fail(ds.gtPath(cam, frame, kind),
           "mask value " + std::to_string(v) + "; masks hold 0 or 255");
  return mask;
}

std::vector<uint16_t> readGtDepth(const Dataset& ds, uint32_t cam, uint32_t frame) {
  return pixels<uint16_t>(readGtImage(ds, cam, frame, "depth", CV_16UC1));
}

void verifyDatasetContents(const Dataset& ds, const std::function<void(uint32_t, uint32_t)>& progress) {
  const uint32_t cams = uint32_t(ds.cameras.size());
  for (uint32_t c = 0; c < cams; ++c) {
    for (uint32_t f = 0; f < ds.frameCount; ++f) {
      readDatasetFrame(ds, c, f);
      if (!ds.hasGroundTruth) continue;
      for (const char* kind : {"person", "robot", "static"}) readGtMask(ds, c, f, kind);
      readGtDepth(ds, c, f);
    }
    if (progress) progress(c + 1, cams);
  }
  if (ds.hasGroundTruth) {
    const fs::path path = fs::path(ds.dir) / "gt" / "capsules.csv";
    parseCapsulesCsv(readCsv(path, "the people's capsules per frame"), path.string(), ds.frameCount);
  }
}

void pngImageSize(const std::string& path, uint32_t& width, uint32_t& height) { pngSize(path, width, height); }

}  // namespace hg

#include "host/synth/synth_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <sstream>

#include <unistd.h>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/io/camera_yaml.h"
#include "host/io/contact_sheet.h"
#include "host/io/png.h"

namespace hg {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string indexName(const char* fmt, uint32_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, i);
  return buf;
}

void makeDirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw InputError(p.string() + ": cannot create folder: " + ec.message());
}

// A folder synth may replace: absent, empty, or an earlier dataset (which is replaced whole, so
// no frame or ground truth of another scene survives beside the new one).
void checkReplaceable(const fs::path& out) {
  std::error_code ec;
  const auto st = fs::status(out, ec);
  if (st.type() == fs::file_type::not_found) return;
  if (st.type() != fs::file_type::directory) throw InputError(out.string() + ": exists and is not a folder");
  if (fs::is_empty(out, ec)) return;
  if (fs::is_regular_file(out / "scene.json") && fs::is_directory(out / "cameras") &&
      fs::is_directory(out / "frames"))
    return;
  throw InputError(out.string() +
                   ": not empty and not a hullgraph dataset; refusing to write into it (choose a new or empty folder)");
}

// Everything is written into a staging folder beside the target and moved into place at the
// end: a failed run leaves the earlier dataset as it was.
struct StagingFolder {
  fs::path final, staging;
  explicit StagingFolder(const fs::path& out)
      : final(out), staging(out.string() + ".partial-" + std::to_string(::getpid())) {
    checkReplaceable(final);
    std::error_code ec;
    fs::remove_all(staging, ec);
  }
  ~StagingFolder() {
    std::error_code ec;
    if (!staging.empty()) fs::remove_all(staging, ec);
  }
  void commit() {
    std::error_code ec;
    const fs::path old = final.string() + ".old-" + std::to_string(::getpid());
    const bool had = fs::exists(final, ec);
    if (had) {
      fs::rename(final, old, ec);
      if (ec) throw InputError(final.string() + ": cannot replace the earlier dataset (" + ec.message() + ")");
    }
    fs::rename(staging, final, ec);
    if (ec) {
      std::error_code back;
      if (had) fs::rename(old, final, back);
      throw InputError(final.string() + ": cannot move the new dataset into place (" + ec.message() + ")");
    }
    staging.clear();
    if (had) fs::remove_all(old, ec);
  }
};

}  // namespace

json SynthStats::toJson() const {
  return {{"frames", frames},           {"cameras", cameras},
          {"width", width},             {"height", height},
          {"render_s", renderSeconds},  {"write_s", writeSeconds},
          {"total_s", totalSeconds},    {"rays", rays},
          {"megarays_per_s", megaraysPerSecond()},
          {"render_s_per_frame", frames ? renderSeconds / frames : 0.0}};
}

SynthStats writeDataset(const Scene& scene, const json& sceneJson, const SynthOptions& opt) {
  const auto t0 = Clock::now();
  if (scene.cameras.empty()) throw InputError("scene has no cameras");
  StagingFolder folder(opt.outDir);
  const fs::path out = folder.staging;
  makeDirs(out / "cameras");
  makeDirs(out / "robot");
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    makeDirs(out / "frames" / indexName("cam_%02u", uint32_t(c)));
    if (opt.groundTruth) makeDirs(out / "gt" / indexName("cam_%02u", uint32_t(c)));
  }
  writeFileWhole((out / "scene.json").string(), sceneToDatasetJson(scene, sceneJson).dump(2) + "\n");
  for (size_t c = 0; c < scene.cameras.size(); ++c)
    writeCameraYaml((out / "cameras" / indexName("cam_%02u.yml", uint32_t(c))).string(), scene.cameras[c]);

  std::ostringstream joints;
  joints << "frame,time_s";
  for (size_t k = 0; k < scene.robot.dof(); ++k) joints << ",q" << k + 1;
  joints << "\n";
  std::ostringstream capsules;
  if (opt.groundTruth) {
    capsules << "frame,person,part,ax,ay,az,bx,by,bz,radius\n";
  }

  WorkcellRenderer renderer(scene, opt.threads);
  SynthStats st;
  st.frames = scene.frames;
  st.cameras = uint32_t(scene.cameras.size());
  st.width = scene.cameras[0].width;
  st.height = scene.cameras[0].height;
  // Encoding PNGs overlaps the rendering of the next camera on its own thread.
  std::future<double> pending;
  auto waitPending = [&] {
    if (pending.valid()) st.writeSeconds += pending.get();
  };
  const uint32_t total = scene.frames * st.cameras;
  for (uint32_t f = 0; f < scene.frames; ++f) {
    renderer.setFrame(f);
    char row[64];
    std::snprintf(row, sizeof row, "%u,%.6f", f, scene.time(f));
    joints << row;
    for (double q : scene.jointsAt(f)) {
      std::snprintf(row, sizeof row, ",%.12g", q);
      joints << row;
    }
    joints << "\n";
    if (opt.groundTruth) {
      const auto parts = scene.peopleAt(f);
      for (size_t i = 0; i < parts.size(); ++i) {
        const Capsule& c = parts[i].capsule;
        char line[256];
        std::snprintf(line, sizeof line, "%u,%zu,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", f,
                      i / size_t(BodyPart::Count), bodyPartName(parts[i].part), c.a.x(), c.a.y(),
                      c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius);
        capsules << line;
      }
    }
    for (uint32_t c = 0; c < st.cameras; ++c) {
      const auto tr = Clock::now();
      auto image = std::make_shared<CameraImage>(renderer.render(c));
      st.renderSeconds += secondsSince(tr);
      waitPending();
      const std::string stem = indexName("%06u", f), cam = indexName("cam_%02u", c);
      const Camera& camera = scene.cameras[c];
      pending = std::async(std::launch::async, [=, &opt] {
        const auto tw = Clock::now();
        writePng((out / "frames" / cam / (stem + ".png")).string(), image->rgb, opt.pngLevel);
        if (opt.groundTruth) {
          const fs::path gt = out / "gt" / cam;
          writePngGray((gt / (stem + "_person.png")).string(), camera.width, camera.height, image->person, opt.pngLevel);
          writePngGray((gt / (stem + "_robot.png")).string(), camera.width, camera.height, image->robot, opt.pngLevel);
          writePngGray((gt / (stem + "_static.png")).string(), camera.width, camera.height, image->statics, opt.pngLevel);
          writePngGray16((gt / (stem + "_depth.png")).string(), camera.width, camera.height, image->depthMm, opt.pngLevel);
        }
        return secondsSince(tw);
      });
      if (opt.progress) opt.progress(f * st.cameras + c + 1, total);
    }
  }
  waitPending();
  writeFileWhole((out / "robot" / "joints.csv").string(), joints.str());
  if (opt.groundTruth) writeFileWhole((out / "gt" / "capsules.csv").string(), capsules.str());
  folder.commit();
  st.rays = renderer.raysCast();
  st.totalSeconds = secondsSince(t0);
  return st;
}

RgbImage contactSheet(const Scene& scene, WorkcellRenderer& renderer, uint32_t frame, uint32_t thumbWidth) {
  if (scene.cameras.empty()) throw InputError("scene has no cameras");
  renderer.setFrame(frame);
  std::vector<CameraImage> images;
  for (uint32_t c = 0; c < scene.cameras.size(); ++c) images.push_back(renderer.render(c));
  std::vector<SheetTile> tiles;
  for (const auto& img : images)
    tiles.push_back({&img.rgb,
                     {{&img.robot, {40, 90, 255}, 0.45f, false},
                      {&img.person, {255, 30, 30}, 0.55f, false},
                      {&img.statics, {0, 255, 0}, 1.0f, true}}});
  return contactSheet(tiles, thumbWidth);
}

std::vector<Camera> depthSweepPath(const Scene& scene, uint32_t count, uint32_t width, uint32_t height) {
  std::vector<Camera> path;
  const Eigen::Vector3d centre = 0.5 * (scene.cell.lo + scene.cell.hi);
  const Eigen::Vector3d ext = scene.cell.hi - scene.cell.lo;
  for (uint32_t i = 0; i < count; ++i) {
    // A person carrying the sensor around the cell at chest height, bobbing a little, aiming
    // across the cell and scanning it up and down (from the floor to the tops of shelves, nine
    // times a loop) and side to side, as one does to cover furniture from several heights.
    const double a = 2 * M_PI * i / std::max(1u, count);
    const Eigen::Vector3d eye(centre.x() + 0.38 * ext.x() * std::cos(a), centre.y() + 0.38 * ext.y() * std::sin(a),
                              scene.cell.lo.z() + 1.35 + 0.15 * std::sin(3 * a));
    const Eigen::Vector3d tangent(-std::sin(a), std::cos(a), 0);
    const Eigen::Vector3d target =
        Eigen::Vector3d(centre.x() - 0.1 * ext.x() * std::cos(a), centre.y() - 0.1 * ext.y() * std::sin(a),
                        scene.cell.lo.z() + 0.6 + 0.5 * std::sin(9 * a)) +
        0.15 * std::min(ext.x(), ext.y()) * std::sin(4 * a) * tangent;
    Camera c = Camera::lookAt(eye, target, {0, 0, 1}, width, height, 58);
    c.name = indexName("sweep_%06u", i);
    path.push_back(c);
  }
  return path;
}

SweepOptions SweepOptions::perfect() {
  SweepOptions o;
  o.noise = DepthNoiseModel::perfect();
  o.tracking = TrackingErrorModel::perfect();
  return o;
}

namespace {

constexpr uint64_t kSweepTrackingSalt = 0x7377656570747261ull;  // "sweeptra"
constexpr uint64_t kSweepNoiseSalt = 0x73776565706e6f69ull;     // "sweepnoi"
constexpr double kSweepDepthScale = 0.001;                      // millimetres

// The folder a sweep may replace: absent, empty, or an earlier sweep.
void checkSweepReplaceable(const fs::path& out) {
  std::error_code ec;
  const auto st = fs::status(out, ec);
  if (st.type() == fs::file_type::not_found) return;
  if (st.type() != fs::file_type::directory) throw InputError(out.string() + ": exists and is not a folder");
  if (fs::is_empty(out, ec) || fs::is_directory(out / "depth", ec)) return;
  throw InputError(out.string() + ": not empty and not a depth sweep; refusing to write into it");
}

}  // namespace

SweepStats writeDepthSweep(WorkcellRenderer& renderer, const std::vector<Camera>& path, const std::string& outDir,
                           const SynthOptions& opt, const SweepOptions& sw) {
  if (path.empty()) throw InputError("a depth sweep needs at least one pose");
  const fs::path final = fs::path(outDir) / "sweep";
  checkSweepReplaceable(final);
  // Written beside the target and moved into place at the end, so no frame of a longer earlier
  // sweep survives next to the new one and a failed run leaves the earlier sweep whole.
  const fs::path out = final.string() + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(out, ec);
  struct Cleanup {
    const fs::path& p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{out};
  makeDirs(out / "cameras");
  makeDirs(out / "truth");
  makeDirs(out / "depth");

  SweepStats st;
  st.frames = uint32_t(path.size());
  st.width = path[0].width;
  st.height = path[0].height;
  const std::vector<Camera> tracked = applyTrackingError(path, sw.tracking, mixSeed(sw.seed, kSweepTrackingSalt));
  // The tracker's frame is where tracking started: the first true pose (no drift yet).
  st.trackerToWorld = sw.worldFrame ? Eigen::Isometry3d::Identity() : trackerFrame(path[0]);

  uint64_t missing = 0, pixels = 0;
  // Noise and PNG encoding overlap the rendering of the next frame on their own thread.
  std::future<uint64_t> pending;
  auto waitPending = [&] {
    if (pending.valid()) missing += pending.get();
  };
  for (uint32_t i = 0; i < path.size(); ++i) {
    const std::string stem = indexName("%06u", i);
    const Camera& truth = path[i];
    writeCameraYaml((out / "cameras" / (stem + ".yml")).string(),
                    sw.worldFrame ? tracked[i] : expressInFrame(tracked[i], st.trackerToWorld));
    writeCameraYaml((out / "truth" / (stem + ".yml")).string(), truth);
    auto mm = std::make_shared<std::vector<uint16_t>>(renderer.renderDepth(truth));
    pixels += mm->size();
    waitPending();
    pending = std::async(std::launch::async, [=, &sw, &opt] {
      const std::vector<float> clean = depthToMetres(mm->data(), mm->size(), kSweepDepthScale);
      const std::vector<uint16_t> noisy =
          depthToUnits(applyDepthNoise(truth, clean, sw.noise, mixSeed(sw.seed, kSweepNoiseSalt + i)), kSweepDepthScale);
      writePngGray16((out / "depth" / (stem + ".png")).string(), truth.width, truth.height, noisy, opt.pngLevel);
      return uint64_t(std::count(noisy.begin(), noisy.end(), uint16_t(0)));
    });
    if (opt.progress) opt.progress(i + 1, uint32_t(path.size()));
  }
  waitPending();
  st.missingFraction = pixels ? double(missing) / pixels : 0;

  json rows = json::array();
  const Eigen::Matrix4d m = st.trackerToWorld.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rows.push_back(m(r, c));
  const json meta = {{"frames", st.frames},
                     {"width", st.width},
                     {"height", st.height},
                     {"depth_scale", kSweepDepthScale},
                     {"frame", sw.worldFrame ? "world" : "tracker"},
                     {"tracker_to_world", rows},
                     {"noise", toJson(sw.noise)},
                     {"tracking", toJson(sw.tracking)},
                     {"seed", sw.seed}};
  writeFileWhole((out / "sweep.json").string(), meta.dump(2) + "\n");

  if (fs::exists(final, ec)) {
    fs::remove_all(final, ec);
    if (ec) throw InputError(final.string() + ": cannot replace the earlier sweep (" + ec.message() + ")");
  }
  fs::rename(out, final, ec);
  if (ec) throw InputError(final.string() + ": cannot move the new sweep into place (" + ec.message() + ")");
  return st;
}

}  // namespace hg

#include "host/synth/synth_writer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>

#include "engine/error.h"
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

std::ofstream openText(const fs::path& p) {
  std::ofstream out(p);
  if (!out) throw InputError(p.string() + ": cannot write");
  return out;
}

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
  const fs::path out(opt.outDir);
  makeDirs(out / "cameras");
  makeDirs(out / "robot");
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    makeDirs(out / "frames" / indexName("cam_%02u", uint32_t(c)));
    if (opt.groundTruth) makeDirs(out / "gt" / indexName("cam_%02u", uint32_t(c)));
  }
  openText(out / "scene.json") << sceneToDatasetJson(scene, sceneJson).dump(2) << "\n";
  for (size_t c = 0; c < scene.cameras.size(); ++c)
    writeCameraYaml((out / "cameras" / indexName("cam_%02u.yml", uint32_t(c))).string(), scene.cameras[c]);

  std::ofstream joints = openText(out / "robot" / "joints.csv");
  joints << "frame,time_s";
  for (size_t k = 0; k < scene.robot.dof(); ++k) joints << ",q" << k + 1;
  joints << "\n";
  std::ofstream capsules;
  if (opt.groundTruth) {
    capsules = openText(out / "gt" / "capsules.csv");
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
  if (!joints || (opt.groundTruth && !capsules)) throw InputError(opt.outDir + ": write failed");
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

std::vector<Camera> depthSweepPath(const Scene& scene, uint32_t count) {
  std::vector<Camera> path;
  const Eigen::Vector3d centre = 0.5 * (scene.cell.lo + scene.cell.hi);
  const Eigen::Vector3d ext = scene.cell.hi - scene.cell.lo;
  for (uint32_t i = 0; i < count; ++i) {
    // A person carrying the sensor around the cell at chest height, bobbing a little and
    // aiming at the lower half of the cell, where tables and shelves stand.
    const double a = 2 * M_PI * i / std::max(1u, count);
    const Eigen::Vector3d eye(centre.x() + 0.38 * ext.x() * std::cos(a), centre.y() + 0.38 * ext.y() * std::sin(a),
                              scene.cell.lo.z() + 1.35 + 0.15 * std::sin(3 * a));
    const Eigen::Vector3d target(centre.x() - 0.1 * ext.x() * std::cos(a), centre.y() - 0.1 * ext.y() * std::sin(a),
                                 scene.cell.lo.z() + 0.5);
    Camera c = Camera::lookAt(eye, target, {0, 0, 1}, 320, 240, 58);
    c.name = indexName("sweep_%06u", i);
    path.push_back(c);
  }
  return path;
}

void writeDepthSweep(WorkcellRenderer& renderer, const std::vector<Camera>& path,
                     const std::string& outDir, const SynthOptions& opt) {
  const fs::path out = fs::path(outDir) / "sweep";
  makeDirs(out / "cameras");
  makeDirs(out / "depth");
  for (uint32_t i = 0; i < path.size(); ++i) {
    const std::string stem = indexName("%06u", i);
    writeCameraYaml((out / "cameras" / (stem + ".yml")).string(), path[i]);
    writePngGray16((out / "depth" / (stem + ".png")).string(), path[i].width, path[i].height,
                   renderer.renderDepth(path[i]), opt.pngLevel);
    if (opt.progress) opt.progress(i + 1, uint32_t(path.size()));
  }
}

}  // namespace hg

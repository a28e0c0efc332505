// The hullgraph command line.
#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>

#include "backends/backends.h"
#include "engine/error.h"
#include "engine/file_io.h"
#include "host/cli/progress.h"
#include "host/cli/cli_common.h"
#include "host/cli/occlusion_command.h"
#include "host/cli/distance_command.h"
#include "host/cli/camera_node_command.h"
#include "host/cli/run_command.h"
#include "host/cli/reconstruct_command.h"
#include "host/cli/segment_command.h"
#include "host/cli/synth_command.h"
#include "host/cli/capture_command.h"
#include "host/cli/quadtree_preview.h"
#include "host/conformance/conformance.h"
#include "host/conformance/fault_injection.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

using json = nlohmann::json;

struct GlobalOptions {
  BackendOptions backend;
  int threads = 0;
};

// ---------------------------------------------------------------- devices

int cmdDevices(const GlobalOptions& g, const std::string& report) {
  json j = json::array();
  std::printf("%-8s %-11s %s\n", "backend", "status", "device / reason");
  for (const auto& p : probeBackends(g.backend)) {
    if (p.available) {
      std::printf("%-8s %-11s %s | %s | %s\n", std::string(backendName(p.kind)).c_str(),
                  "available", p.info.deviceName.c_str(), p.info.driver.c_str(),
                  p.info.api.c_str());
      json d = deviceJson(p.info);
      d["available"] = true;
      j.push_back(d);
    } else {
      std::printf("%-8s %-11s %s\n", std::string(backendName(p.kind)).c_str(), "unavailable",
                  p.reason.c_str());
      j.push_back({{"backend", backendName(p.kind)}, {"available", false}, {"reason", p.reason}});
    }
  }
  writeReport(report, {{"backends", j}});
  return 0;
}

// ---------------------------------------------------------------- conformance

int cmdConformance(const GlobalOptions& g, const std::vector<std::string>& backends,
                   const std::string& kernel, bool injectFault, const std::string& report) {
  const auto families = conformanceFamilies();
  if (!kernel.empty() && std::find(families.begin(), families.end(), kernel) == families.end()) {
    std::string all;
    for (const auto& f : families) all += (all.empty() ? "" : ", ") + f;
    throw InputError("unknown kernel family '" + kernel + "' (choose " + all + ")");
  }
  std::vector<BackendKind> kinds;
  for (const auto& b : backends) kinds.push_back(parseBackend(b));
  const bool explicitBackends = !kinds.empty();
  if (!explicitBackends) kinds.assign(std::begin(kAllBackends), std::end(kAllBackends));

  BackendOptions opt = g.backend;
  opt.vulkanValidation = true;  // conformance counts any validation message as a failure
  json j = json::array();
  size_t passed = 0, failed = 0, skipped = 0;
  std::printf("%-8s %-9s %-28s %-6s %8s  %s\n", "backend", "family", "case", "result", "seconds",
              "detail");
  for (BackendKind kind : kinds) {
    std::unique_ptr<Device> dev;
    try {
      dev = explicitBackends ? requireDevice(kind, opt) : createDevice(kind, opt);
    } catch (const BackendUnavailable& e) {
      std::printf("%-8s %-9s %-28s %-6s %8s  %s\n", std::string(backendName(kind)).c_str(), "-",
                  "-", "skip", "-", e.what());
      j.push_back({{"backend", backendName(kind)}, {"skipped", e.what()}});
      ++skipped;
      continue;
    }
    std::unique_ptr<Device> faulty;
    Device* target = dev.get();
    if (injectFault) {
      faulty = makeCorruptingDevice(*dev);
      target = faulty.get();
    }
    ProgressBar bar(std::string("conformance ") + std::string(backendName(kind)),
                    conformanceCases(kernel).size());
    const auto results = runConformance(*target, kernel, [&](size_t d, size_t) { bar.update(d); });
    bar.finish();
    for (const auto& r : results) {
      std::printf("%-8s %-9s %-28s %-6s %8.3f  %s\n", std::string(backendName(kind)).c_str(),
                  r.family.c_str(), r.name.c_str(), r.passed ? "ok" : "FAIL", r.seconds,
                  r.detail.c_str());
      (r.passed ? passed : failed)++;
      j.push_back({{"backend", backendName(kind)}, {"device", dev->info().deviceName},
                   {"family", r.family}, {"case", r.name}, {"passed", r.passed},
                   {"detail", r.detail}, {"seconds", r.seconds}});
    }
  }
  std::printf("conformance: %zu passed, %zu failed, %zu backends skipped\n", passed, failed,
              skipped);
  writeReport(report, {{"results", j}, {"passed", passed}, {"failed", failed}});
  return failed ? 1 : 0;
}

// ---------------------------------------------------------------- quadtree

// A test mask that moves like people in a cell: a few ellipses drifting across the image.
void drawTestMask(std::vector<uint8_t>& m, uint32_t w, uint32_t h, uint32_t frame) {
  std::fill(m.begin(), m.end(), 0);
  for (int k = 0; k < 3; ++k) {
    const double t = frame * 0.02 + k * 2.1;
    const double cx = w * (0.5 + 0.35 * std::sin(t)), cy = h * (0.55 + 0.2 * std::cos(1.3 * t));
    const double rx = w * (0.04 + 0.01 * k), ry = h * (0.22 + 0.03 * k);
    const int y0 = std::max(0, int(cy - ry)), y1 = std::min(int(h), int(cy + ry) + 1);
    for (int y = y0; y < y1; ++y) {
      const double dy = (y - cy) / ry;
      const double half = rx * std::sqrt(std::max(0.0, 1 - dy * dy));
      const int x0 = std::max(0, int(cx - half)), x1 = std::min(int(w), int(cx + half) + 1);
      std::fill(m.begin() + size_t(y) * w + x0, m.begin() + size_t(y) * w + x1, 255);
    }
  }
}

int cmdQuadtree(const GlobalOptions& g, const std::string& backend, uint32_t width,
                uint32_t height, uint32_t frames, const std::string& report,
                const std::string& dotFile, const std::string& preview) {
  if (frames == 0) throw InputError("--frames must be at least 1");
  {
    // The mask twice (host and device), the pyramid five times (device, its read-back, the
    // previous frame's copy, the reference and the encoding).
    const QuadtreeLayout layout(width, height);
    requireMemory(2 * uint64_t(width) * height + 5 * uint64_t(layout.bytes()),
                  "quadtree " + std::to_string(width) + "x" + std::to_string(height),
                  "2 bytes per pixel and 5 copies of the pyramid");
  }
  auto dev = requireDevice(parseBackend(backend), g.backend);
  QuadtreeBuilder builder(*dev, width, height);
  const QuadtreeLayout& layout = builder.layout();
  if (!dotFile.empty()) {
    writeFileWhole(dotFile, builder.graph().graphviz());
  }
  std::vector<uint8_t> mask(size_t(width) * height);
  std::vector<double> wallMs;
  std::map<std::string, double> passNs;
  std::vector<std::string> passOrder;
  size_t encodedBytes = 0;
  std::vector<uint32_t> prevWords;
  bool verified = true;
  ProgressBar bar("quadtree " + backend, frames);
  for (uint32_t f = 0; f < frames; ++f) {
    drawTestMask(mask, width, height, f);
    const auto t0 = std::chrono::steady_clock::now();
    const QuadtreePyramid& p = builder.build(mask.data());
    wallMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    for (const auto& t : builder.graph().passTimings()) {
      if (!passNs.count(t.name)) passOrder.push_back(t.name);
      passNs[t.name] += t.gpuNs;
    }
    encodedBytes += encodeQuadtree(p).size();
    if (f == 0 || f + 1 == frames) {  // check against the reference at both ends of the run
      auto want = quadtreeReference(layout, mask.data(), f ? prevWords.data() : nullptr);
      verified &= p.words() == want;
    }
    prevWords = p.words();
    bar.update(f + 1);
  }
  bar.finish();
  if (!preview.empty()) writeQuadtreePreview(preview, builder.pyramid(), 640, 5);
  // The first frame builds pipelines and warms caches; report the steady state when we can.
  const size_t skip = frames > 1 ? 1 : 0;
  std::vector<double> steady(wallMs.begin() + long(skip), wallMs.end());
  std::sort(steady.begin(), steady.end());
  const double median = steady[steady.size() / 2];
  const double mean = std::accumulate(steady.begin(), steady.end(), 0.0) / steady.size();
  double buildNs = 0;
  std::printf("quadtree %ux%u, %u levels, %u frames on %s (%s)\n", width, height,
              layout.levelCount(), frames, backend.c_str(), dev->info().deviceName.c_str());
  std::printf("  %-22s %12s\n", "pass", "device ms");
  for (const auto& name : passOrder) {
    const double ms = passNs[name] / frames / 1e6;
    if (name.rfind("quadtree.", 0) == 0) buildNs += passNs[name] / frames;
    std::printf("  %-22s %12.4f\n", name.c_str(), ms);
  }
  std::printf("  %-22s %12.4f\n", "build (base+levels)", buildNs / 1e6);
  std::printf("  wall per frame: median %.3f ms, mean %.3f ms (upload + build + download)\n",
              median, mean);
  std::printf("  pyramid %zu bytes raw, %.0f bytes encoded per frame on average\n",
              layout.bytes(), double(encodedBytes) / frames);
  std::printf("  matches the CPU reference: %s\n", verified ? "yes" : "NO");
  if (!preview.empty()) std::printf("  preview of the last frame: %s\n", preview.c_str());
  json passes = json::object();
  for (const auto& name : passOrder) passes[name] = passNs[name] / frames / 1e6;
  writeReport(report, {{"command", "quadtree"},
                       {"device", deviceJson(dev->info())},
                       {"width", width}, {"height", height}, {"frames", frames},
                       {"levels", layout.levelCount()},
                       {"pass_device_ms", passes},
                       {"build_device_ms", buildNs / 1e6},
                       {"wall_ms_median", median}, {"wall_ms_mean", mean},
                       {"pyramid_bytes", layout.bytes()},
                       {"encoded_bytes_mean", double(encodedBytes) / frames},
                       {"matches_reference", verified}});
  return verified ? 0 : 1;
}

int run(int argc, char** argv) {
  CLI::App app{"hullgraph: GPU-compute pipeline for real-time workcell reconstruction"};
  app.require_subcommand(1);
  GlobalOptions g;
  app.add_option("--vk-device", g.backend.vulkanDevice,
                 "Vulkan physical device index (default $HULLGRAPH_VK_DEVICE, else 0)")
      ->check(CLI::Range(0, 10000000));
  app.add_option("--cl-platform", g.backend.openclPlatform,
                 "OpenCL platform index (default $HULLGRAPH_CL_PLATFORM, else first with a device)")
      ->check(CLI::Range(0, 10000000));
  app.add_option("--cl-device", g.backend.openclDevice,
                 "OpenCL device index (default $HULLGRAPH_CL_DEVICE, else 0)")
      ->check(CLI::Range(0, 10000000));
  app.add_option("--threads", g.threads, "CPU backend threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--vk-validation", g.backend.vulkanValidation, "Enable Vulkan validation layers");

  std::string report;
  auto* devices = app.add_subcommand("devices", "List the backends: available or why not");
  devices->add_option("--report", report, "Write a JSON report to FILE");

  std::vector<std::string> backends;
  std::string kernel;
  bool injectFault = false;
  auto* conf = app.add_subcommand(
      "conformance", "Run every kernel family on the backends against the CPU reference");
  conf->add_option("--backend", backends, "Backend(s): cpu, vulkan, opencl (default: all available)");
  conf->add_option("--kernel", kernel, "Only this kernel family (quadtree, util)");
  conf->add_option("--report", report, "Write a JSON report to FILE");
  conf->add_flag("--inject-fault", injectFault,
                 "Corrupt one bit of every download, to show that the harness catches it");

  std::string backend = "cpu", dot, preview;
  uint32_t width = 1920, height = 1080, frames = 60;
  auto* qt = app.add_subcommand("quadtree",
                                "Build quadtree pyramids of a generated moving mask and time it");
  qt->add_option("--backend", backend, "cpu, vulkan or opencl");
  qt->add_option("--width", width, "Mask width in pixels")->check(CLI::Range(1, 65536));
  qt->add_option("--height", height, "Mask height in pixels")->check(CLI::Range(1, 65536));
  qt->add_option("--frames", frames, "Frames to run")->check(CLI::Range(1, 1000000));
  qt->add_option("--report", report, "Write a JSON report to FILE");
  qt->add_option("--dot", dot, "Write the compiled frame graph as graphviz to FILE");
  qt->add_option("--preview", preview,
                 "Write a PNG of the last frame: mask, changes (green/red), pyramid level 5");

  SynthArgs synth;
  auto* synthCmd = addSynthCommand(app, synth);
  DatasetArgs datasetArgs;
  auto* datasetCmd = addDatasetCommand(app, datasetArgs);
  OcclusionArgs occlusionArgs;
  auto* occlusionCmd = addOcclusionCommand(app, occlusionArgs);
  StaticOcclusionArgs staticArgs;
  auto* staticCmd = addStaticOcclusionCommand(app, staticArgs);
  SegmentArgs segmentArgs;
  auto* segmentCmd = addSegmentCommand(app, segmentArgs);
  ReconstructArgs reconstructArgs;
  auto* reconstructCmd = addReconstructCommand(app, reconstructArgs);
  DistanceArgs distanceArgs;
  auto* distanceCmd = addDistanceCommand(app, distanceArgs);
  RunArgs runArgs;
  auto* runCmd = addRunCommand(app, runArgs);
  ReconstructArgs serverArgs;
  auto* serverCmd = addServerCommand(app, serverArgs);
  CameraNodeArgs nodeArgs;
  auto* nodeCmd = addCameraNodeCommand(app, nodeArgs);
  CaptureArgs captureArgs;
  auto* captureCmd = addCaptureCommand(app, captureArgs);

  // CLI11 reports a mistyped subcommand as "A subcommand is required"; name it instead.
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--vk-device" || arg == "--cl-platform" || arg == "--cl-device" || arg == "--threads") {
      ++i;  // the option's value
      continue;
    }
    if (arg.empty() || arg[0] == '-') continue;
    const auto all = app.get_subcommands([](const CLI::App*) { return true; });
    if (std::any_of(all.begin(), all.end(), [&](const CLI::App* s) { return s->get_name() == arg; })) break;
    std::string names;
    for (const CLI::App* s : all)
      names += (names.empty() ? "" : ", ") + s->get_name();
    std::fprintf(stderr, "hullgraph: error: unknown subcommand '%s' (choose %s; see hullgraph --help)\n", arg.c_str(),
                 names.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "hullgraph: error: %s (see hullgraph --help)\n", e.what());
    return 2;
  }
  if (g.threads) g.backend.cpuThreads = static_cast<unsigned>(g.threads);
  if (*devices) return cmdDevices(g, report);
  if (*conf) return cmdConformance(g, backends, kernel, injectFault, report);
  if (*qt) return cmdQuadtree(g, backend, width, height, frames, report, dot, preview);
  if (*synthCmd) return runSynth(synth, g.threads);
  if (*datasetCmd) return runDataset(datasetArgs);
  if (*occlusionCmd) return runOcclusion(occlusionArgs, g.backend, g.threads);
  if (*staticCmd) return runStaticOcclusion(staticArgs, g.threads);
  if (*segmentCmd) return runSegment(segmentArgs, g.backend);
  if (*reconstructCmd) return runReconstruct(reconstructArgs, g.backend, g.threads);
  if (*distanceCmd) return runDistance(distanceArgs, g.backend, g.threads);
  if (*runCmd) return runClosedLoop(runArgs, g.backend, g.threads);
  if (*serverCmd) return runReconstruct(serverArgs, g.backend, g.threads);
  if (*nodeCmd) return runCameraNode(nodeArgs, g.backend, g.threads);
  if (*captureCmd) return runCapture(captureArgs, g.threads);
  return 2;
}

}  // namespace
}  // namespace hg

int main(int argc, char** argv) {
  // OpenCV's own WARN/ERROR lines (videoio backends it tries and drops) would come before ours;
  // its failures reach us as return values and exceptions.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    return hg::run(argc, argv);
  } catch (const hg::InputError& e) {
    std::fprintf(stderr, "hullgraph: error: %s\n", e.what());
    return 2;
  } catch (const hg::BackendUnavailable& e) {
    std::fprintf(stderr, "hullgraph: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hullgraph: failed: %s\n", e.what());
    return 1;
  }
}

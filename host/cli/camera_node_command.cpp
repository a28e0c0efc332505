#include "host/cli/camera_node_command.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <chrono>
#include <cstdio>
#include <thread>

#include "engine/error.h"
#include "host/cli/cli_common.h"
#include "host/cli/sequence_replay.h"
#include "host/net/camera_endpoint.h"
#include "host/net/joint_state_feed.h"
#include "host/net/replay_camera.h"

namespace hg {

namespace {
std::atomic<bool> gStop{false};
void onSignal(int) { gStop = true; }

double systemNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

CLI::App* addCameraNodeCommand(CLI::App& app, CameraNodeArgs& a) {
  auto* c = app.add_subcommand("camera-node",
                               "One camera PC: segment its camera of a dataset and serve the latest result to the server's "
                               "pulls over ZeroMQ");
  ReconstructArgs& s = a.segmentation;
  c->add_option("--camera", a.camera, "The camera of the dataset this node is (rig order)")->required();
  c->add_option("--dataset", s.dataset, "Dataset folder (default: the default workcell at 960x540)");
  auto* video = c->add_option("--video", a.video, "The camera's frames from this video file instead of the dataset's");
  c->add_option("--images", a.images, "The camera's frames from this folder (NNNNNN.png or .jpg) instead of the dataset's")
      ->excludes(video);
  c->add_option("--listen", a.listen, "ZeroMQ endpoint to bind (tcp://HOST:PORT; a port of * lets the system pick)");
  c->add_option("--backend", s.backend, "cpu, vulkan or opencl");
  c->add_option("--silhouettes", s.silhouettes, "segment (the camera node) or gt (the dataset's, grown by a pixel)")
      ->check(CLI::IsMember({"segment", "gt"}));
  c->add_option("--codec", a.codec, "Compression of the pyramids on the wire: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  c->add_option("--frames", s.frames, "Only the first N frames")->check(CLI::Range(1u, 10000000u));
  c->add_flag("--lockstep", a.lockstep,
              "Replay on dataset time: frame n is made when a pull asks for it (the distributed run then equals the "
              "in-process one); default: live, at the dataset's frame rate on the wall clock");
  c->add_option("--epoch", a.epoch,
                "Live: wall-clock time (s, system clock) of frame 0, the same on every node (default: the frame time of "
                "the server's first pull)");
  c->add_option("--delay-ms", a.delayMs, "Live: serve each result this long after its capture (a slow camera PC)")
      ->check(CLI::Range(0.0, 60000.0));
  c->add_option("--robot-state", a.robotState,
                "Live: the robot controller's joint-state publisher (ZeroMQ endpoint); each frame's arm mask is rendered "
                "at the pose interpolated to its capture time (default: the recording's joint angles)");
  c->add_option("--announce-fd", a.announceFd, "Write the bound endpoint and a newline to this file descriptor")
      ->check(CLI::Range(0, 1024));
  addNodeSegmentationOptions(c, s);
  return c;
}

int runCameraNode(const CameraNodeArgs& a, const BackendOptions& backendOptions, int threads) {
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);
  const ReconstructArgs& s = a.segmentation;
  auto dev = requireDevice(parseBackend(s.backend), backendOptions);
  const std::string dir = s.dataset.empty() ? defaultDataset(threads) : s.dataset;
  DatasetScene d = openDatasetScene(dir);
  if (a.camera < d.dataset.cameras.size() && (!a.video.empty() || !a.images.empty())) {
    // Another source for this camera's frames; the first and the last frame are read here, so a
    // short or unreadable source is bad input now, not a node that dies mid-run.
    DatasetCamera& dc = d.dataset.cameras[a.camera];
    if (s.silhouettes == "gt") throw InputError("--video / --images have no ground truth: use --silhouettes segment");
    namespace fs = std::filesystem;
    const std::string& source = a.video.empty() ? a.images : a.video;
    if (!fs::exists(source)) throw InputError(source + ": no such file or folder");
    dc.videoPath = a.video;
    dc.framesDir = a.images;
    if (!a.images.empty()) {
      dc.frameExtension = fs::exists(fs::path(a.images) / (frameStem(0) + ".jpg")) ? ".jpg" : ".png";
    }
    const uint32_t last = (s.frames ? std::min(s.frames, d.dataset.frameCount) : d.dataset.frameCount) - 1;
    readDatasetFrame(d.dataset, a.camera, 0);
    readDatasetFrame(d.dataset, a.camera, last);
  }
  const WireCodec codec = parseWireCodec(a.codec);
  const SegmentOptions so = reconstructSegmentOptions(d.scene, s);
  const bool segment = s.silhouettes == "segment";
  ReplayCamera camera(*dev, d, a.camera, s.silhouettes, so, segment && !s.noAbstain, abstainBlockLevel(s));
  const uint32_t frames = s.frames ? std::min(s.frames, d.dataset.frameCount) : d.dataset.frameCount;
  std::unique_ptr<JointStateSubscriber> feed;
  if (!a.robotState.empty()) feed = std::make_unique<JointStateSubscriber>(a.robotState);
  CameraEndpoint endpoint(a.listen);
  const std::string line = endpoint.endpoint() + "\n";
  if (a.announceFd >= 0) {
    if (write(a.announceFd, line.data(), line.size()) != ssize_t(line.size())) throw InputError("--announce-fd: cannot write");
    close(a.announceFd);
  } else {
    std::printf("camera-node %u: listening on %s", a.camera, line.c_str());
    std::fflush(stdout);
  }

  // A node that starts (or restarts) after frame 0 learns its background with the cell in use:
  // it vouches for nothing until its start-up period has passed (the server counts it absent).
  int64_t startedAt = -1;
  auto serveFrame = [&](uint32_t f, double captureTime) {
    if (startedAt < 0) startedAt = f;
    std::shared_ptr<const std::vector<uint8_t>> bytes;
    std::optional<std::vector<double>> q;
    if (feed) {
      // Without the arm's pose at the capture time the node can neither mask the arm nor vouch
      // for its pixels: it abstains from the frame.
      q = feed->at(captureTime, std::chrono::milliseconds(100));
      if (!q) {
        endpoint.publish(f, nullptr);
        return;
      }
    }
    CameraMessage m = q ? camera.frame(f, *q) : camera.frame(f);
    m.captureTime = captureTime;
    if (!(segment && startedAt > 0 && int64_t(f) - startedAt < int64_t(so.trainingFrames)))
      bytes = std::make_shared<const std::vector<uint8_t>>(encodeCameraMessage(m, codec));
    if (a.delayMs > 0) {
      const double wait = captureTime + a.delayMs / 1000 - systemNow();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    endpoint.publish(f, std::move(bytes));
  };

  uint32_t next = 0;
  if (a.lockstep) {
    bool first = true;
    while (!gStop && next < frames) {
      if (!endpoint.waitForDemand(next, std::chrono::milliseconds(200))) continue;
      if (first) next = uint32_t(std::min<uint64_t>(endpoint.demanded(), frames - 1));
      first = false;
      serveFrame(next, d.dataset.joints[next].time);
      ++next;
    }
  } else {
    double epoch = a.epoch;
    while (epoch <= 0 && !gStop)
      if (const auto t = endpoint.firstPullTime(std::chrono::milliseconds(200))) epoch = *t;
    const double t0 = d.dataset.joints[0].time;
    auto at = [&](uint32_t f) { return epoch + (d.dataset.joints[f].time - t0); };
    while (!gStop && next < frames) {
      const double now = systemNow();
      if (at(next) > now) {
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.05, at(next) - now)));
        continue;
      }
      // A camera PC that falls behind takes the newest frame, as a real one would.
      uint32_t f = next;
      while (f + 1 < frames && at(f + 1) <= now) ++f;
      serveFrame(f, at(f));
      next = f + 1;
    }
  }
  while (!gStop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return 0;
}

}  // namespace hg

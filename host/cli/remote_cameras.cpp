#include "host/cli/remote_cameras.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <cstdio>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/cli/cli_common.h"
#include "host/common/distribution.h"
#include "host/io/camera_yaml.h"

namespace hg {

using json = nlohmann::json;

RigFile readRigFile(const std::string& path, const std::vector<Camera>& cameras) {
  json rig;
  try {
    rig = json::parse(readInputFile(path, size_t(1) << 20, "rig file"));
  } catch (const json::exception& e) {
    throw InputError(path + ": not JSON: " + e.what());
  }
  if (!rig.is_object() || !rig.contains("cameras") || !rig["cameras"].is_array() || rig["cameras"].size() != cameras.size())
    throw InputError(path + ": \"cameras\" must list " + std::to_string(cameras.size()) + " cameras, one per camera of the rig");
  RigFile out;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (size_t c = 0; c < cameras.size(); ++c) {
    const json& e = rig["cameras"][c];
    if (!e.is_object() || !e.contains("endpoint") || !e["endpoint"].is_string())
      throw InputError(path + ": camera " + std::to_string(c) + " needs an \"endpoint\" string");
    out.endpoints.push_back(e["endpoint"].get<std::string>());
    std::optional<Camera> cal;
    if (e.contains("calibration")) {
      if (!e["calibration"].is_string()) throw InputError(path + ": camera " + std::to_string(c) + "'s \"calibration\" must be a file name");
      const std::filesystem::path f = dir / e["calibration"].get<std::string>();
      cal = readCameraYaml(f.string());
      if (cal->width != cameras[c].width || cal->height != cameras[c].height)
        throw InputError(f.string() + ": " + std::to_string(cal->width) + "x" + std::to_string(cal->height) +
                         ", but camera " + std::to_string(c) + "'s frames are " + std::to_string(cameras[c].width) + "x" +
                         std::to_string(cameras[c].height));
      cal->name = cameras[c].name;  // the rig position names the camera (passes, reports), not the file
    }
    out.calibrations.push_back(std::move(cal));
  }
  return out;
}

RemoteCameras::RemoteCameras(const ReconstructArgs& a, const std::string& dataset, const std::vector<Camera>& cameras,
                             const std::vector<JointRow>& joints)
    : a_(a), cams_(cameras.size()) {
  std::vector<std::string> endpoints;
  if (!a.rig.empty()) {
    endpoints = readRigFile(a.rig, cameras).endpoints;
  } else {
    for (const std::string& f : a.faults) faults_.push_back(parseNodeFault(f));
    std::vector<std::string> delays(cameras.size());
    for (const std::string& d : a.nodeDelays) {
      const size_t colon = d.find(':');
      size_t cam = cameras.size();
      try {
        cam = std::stoul(d.substr(0, colon));
        (void)std::stod(d.substr(colon + 1));
      } catch (const std::logic_error&) {
      }
      if (colon == std::string::npos || cam >= cameras.size()) throw InputError("--node-delay '" + d + "': expected CAMERA:MS");
      delays[cam] = d.substr(colon + 1);
    }
    for (const NodeFault& f : faults_)
      if (f.camera >= cameras.size()) throw InputError("fault on camera " + std::to_string(f.camera) + ": no such camera");
    if (a.live) {
      joints_ = joints;
      feed_ = std::make_unique<JointStatePublisher>("tcp://127.0.0.1:*");
    }
    std::vector<std::vector<std::string>> args;
    for (size_t c = 0; c < cameras.size(); ++c) {
      std::vector<std::string> v = {"--camera", std::to_string(c), "--dataset", dataset, "--backend", a.backend,
                                    "--silhouettes", a.silhouettes, "--codec", a.codec};
      if (!a.live) v.push_back("--lockstep");
      if (!delays[c].empty()) v.insert(v.end(), {"--delay-ms", delays[c]});
      if (feed_) v.insert(v.end(), {"--robot-state", feed_->endpoint()});
      if (a.frames) v.insert(v.end(), {"--frames", std::to_string(a.frames)});
      const std::vector<std::string> seg = nodeSegmentationArgv(a);
      v.insert(v.end(), seg.begin(), seg.end());
      args.push_back(std::move(v));
    }
    nodes_ = std::make_unique<NodeProcesses>(std::move(args));
    endpoints = nodes_->endpoints();
  }
  std::vector<uint64_t> ids;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  for (const Camera& c : cameras) {
    ids.push_back(calibrationId(c));
    sizes.push_back({c.width, c.height});
  }
  puller_ = std::make_unique<CameraPuller>(endpoints, ids, sizes);
}

RemoteCameras::~RemoteCameras() {
  feedStop_ = true;
  if (feedThread_.joinable()) feedThread_.join();
}

void RemoteCameras::startFeed(double epoch) {
  if (!feed_ || feedThread_.joinable() || joints_.empty()) return;
  // A controller's 100 Hz joint states, interpolated between the recording's rows, and every row
  // at its own time (the camera frames are captured then).
  feedThread_ = std::thread([this, epoch] {
    const double t0 = joints_.front().time, period = 0.01;
    auto sleepUntil = [&](double t) {
      const auto at = std::chrono::system_clock::time_point(
          std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(t)));
      while (!feedStop_ && std::chrono::system_clock::now() < at)
        std::this_thread::sleep_for(std::min<std::chrono::system_clock::duration>(at - std::chrono::system_clock::now(),
                                                                                   std::chrono::milliseconds(20)));
    };
    size_t row = 0;
    for (double tick = 0; !feedStop_ && row < joints_.size();) {
      const double rowAt = joints_[row].time - t0;
      JointSample s;
      if (rowAt <= tick) {
        s = {epoch + rowAt, joints_[row].q};
        if (rowAt == tick) tick += period;
        ++row;
      } else {
        const JointRow& lo = joints_[row - (row ? 1 : 0)];
        const double w = row ? (tick - (lo.time - t0)) / (rowAt - (lo.time - t0)) : 0;
        s.time = epoch + tick;
        s.q = lo.q;
        for (size_t j = 0; j < s.q.size(); ++j) s.q[j] += w * (joints_[row].q[j] - lo.q[j]);
        tick += period;
      }
      sleepUntil(s.time);
      feed_->publish(s);
    }
  });
}

std::chrono::microseconds RemoteCameras::deadline() const {
  const double ms = a_.pullDeadlineMs > 0 ? a_.pullDeadlineMs : a_.live ? 50.0 : 60000.0;
  return std::chrono::microseconds(int64_t(ms * 1000));
}

void RemoteCameras::startPull() {
  for (const NodeFault& fault : faults_) {
    if (fault.frame != steps_ || !nodes_) continue;
    switch (fault.kind) {
      case NodeFault::Kind::Kill: nodes_->kill(fault.camera); break;
      case NodeFault::Kind::Restart: nodes_->restart(fault.camera); break;
      case NodeFault::Kind::Stall: nodes_->stall(fault.camera); break;
      case NodeFault::Kind::Resume: nodes_->resume(fault.camera); break;
    }
  }
  // This frame's pyramids go where the frame before last's were; the last frame's are the base.
  messages_.resize(cams_.size());
  for (size_t c = 0; c < cams_.size(); ++c) {
    Camera_& k = cams_[c];
    if (k.outcome != PullOutcome::Frame) continue;
    std::swap(k.lastSilhouette, messages_[c].silhouette);
    k.hasLast = true;
    if (messages_[c].abstain) {
      std::swap(k.lastAbstain, *messages_[c].abstain);
      k.hasLastAbstain = true;
    }
  }
}

void RemoteCameras::finishPull(std::vector<CameraPull>& pulls) {
  // Decoding and the change flags, a camera per thread.
  const auto u = Clock::now();
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  puller_->decode(pulls, messages_, threads);
  std::atomic<size_t> next{0};
  auto rebase = [&] {
    for (size_t c; (c = next++) < cams_.size();) {
      if (pulls[c].outcome != PullOutcome::Frame) continue;
      Camera_& k = cams_[c];
      messages_[c].silhouette.rebaseChanges(k.hasLast ? &k.lastSilhouette : nullptr);
      if (messages_[c].abstain) messages_[c].abstain->rebaseChanges(k.hasLastAbstain ? &k.lastAbstain : nullptr);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(rebase);
  rebase();
  for (auto& th : pool) th.join();
  unpackMs_.push_back(msSince(u));
  for (size_t c = 0; c < cams_.size(); ++c) {
    Camera_& k = cams_[c];
    k.outcome = pulls[c].outcome;
    if (k.outcome != PullOutcome::Frame) {
      ++k.absent;
      if (k.outcome == PullOutcome::Rejected) {
        ++k.rejected;
        k.lastProblem = pulls[c].problem;
      }
      continue;
    }
    ++k.frames;
    bytes_.push_back(double(pulls[c].bytes.size()));
    if (const auto z = peekCameraMessageSizes(pulls[c].bytes)) {
      silBytes_.push_back(double(z->silhouettePacked));
      absBytes_.push_back(double(z->abstainPacked));
    }
    decodeMs_.push_back(pulls[c].decodeMs);
  }
  ++steps_;
}

void RemoteCameras::pull(uint32_t f) {
  // The first pull, and the one after a restart, wait for connections being made.
  bool connecting = pullMs_.empty();
  for (const NodeFault& fault : faults_)
    if (fault.frame == steps_ && fault.kind == NodeFault::Kind::Restart) connecting = true;
  startPull();
  std::vector<PullRequest> requests(cams_.size());
  const auto limit = deadline();
  for (PullRequest& r : requests) {
    r.lockstep = true;
    r.wanted = f;
    r.waitMs = uint32_t(limit.count() / 1000);
  }
  const auto t = Clock::now();
  std::vector<CameraPull> pulls = puller_->pull(std::move(requests), limit, connecting ? limit : std::chrono::microseconds(0));
  lastPullMs_ = msSince(t);
  pullMs_.push_back(lastPullMs_);
  finishPull(pulls);
}

int64_t RemoteCameras::pullLive() {
  bool connecting = pullMs_.empty();
  for (const NodeFault& fault : faults_)
    if (fault.frame == steps_ && fault.kind == NodeFault::Kind::Restart) connecting = true;
  startPull();
  const auto limit = deadline();
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  if (!liveStarted_) {
    startFeed(now);  // the nodes' clock starts with this pull
    lastAnswer_ = Clock::now();
    liveStarted_ = true;
  }
  std::vector<PullRequest> requests(cams_.size());
  for (PullRequest& r : requests) {
    r.wanted = uint64_t(lastLive_ + 1);
    r.waitMs = 1000;  // held by the node until it has a new frame: a camera behind answers late, not old
    r.frameTime = now;
  }
  const auto t = Clock::now();
  // The first pull also tells nodes without an epoch when the rig's time starts: give them a
  // moment to start their first frame.
  // Wait (up to a second) for a new frame, then give every camera the deadline to send its own.
  std::vector<CameraPull> pulls = puller_->pull(requests, std::chrono::microseconds(connecting ? 5000000 : 1000000),
                                                connecting ? limit : std::chrono::microseconds(0), limit);
  int64_t ref = -1;
  double tRef = 0;
  for (const CameraPull& p : pulls)
    if (p.outcome == PullOutcome::Frame && (ref < 0 || p.header.captureTime > tRef)) {
      ref = int64_t(p.header.sequence);
      tRef = p.header.captureTime;
    }
  if (ref <= lastLive_) {  // nothing newer than the last frame (answers at the deadline carry old ones)
    lastPullMs_ = msSince(t);
    for (Camera_& k : cams_) k.outcome = PullOutcome::NoFrame;  // nothing used: the last frames stay the base
    if (std::chrono::duration<double>(Clock::now() - lastAnswer_).count() > 30)
      throw InputError("no camera node has answered with a frame for thirty seconds");
    return -1;
  }
  lastAnswer_ = Clock::now();
  const double tolerance = a_.toleranceMs / 1000;
  auto late = [&](const CameraPull& p) { return p.outcome == PullOutcome::Frame && tRef - p.header.captureTime > tolerance; };
  // From the first frame's arrival: the server's own wait for the rig.
  double first = 1e30;
  for (const CameraPull& p : pulls)
    if (p.outcome == PullOutcome::Frame) first = std::min(first, p.latencyMs);
  waitMs_.push_back(first);
  const auto collectStart = t + std::chrono::microseconds(int64_t(first * 1000));
  if (std::any_of(pulls.begin(), pulls.end(), late)) {
    // Once more, for the reference frame itself, those that sent an older one (a camera that sent
    // nothing has had its deadline), in one more deadline.
    const auto left = limit;
    {
      for (PullRequest& r : requests) {
        r.lockstep = true;
        r.wanted = uint64_t(ref);
        r.waitMs = uint32_t(std::max<int64_t>(1, left.count() / 1000));
      }
      std::vector<CameraPull> again = puller_->pull(requests, left);
      for (size_t c = 0; c < pulls.size(); ++c)
        if (late(pulls[c]) && again[c].outcome == PullOutcome::Frame) pulls[c] = std::move(again[c]);
      ++secondRounds_;
    }
  }
  double spread = 0;
  for (CameraPull& p : pulls) {
    if (late(p)) {
      p.outcome = PullOutcome::Stale;
      ++stale_;
    } else if (p.outcome == PullOutcome::Frame) {
      spread = std::max(spread, tRef - p.header.captureTime);
    }
  }
  lastPullMs_ = msSince(collectStart);
  pullMs_.push_back(lastPullMs_);
  spreadMs_.push_back(spread * 1000);
  finishPull(pulls);
  lastLive_ = ref;
  return ref;
}

json RemoteCameras::frameJson() const {
  json absent = json::array();
  for (size_t c = 0; c < cams_.size(); ++c)
    if (cams_[c].outcome != PullOutcome::Frame) absent.push_back({{"camera", c}, {"why", pullOutcomeName(cams_[c].outcome)}});
  return {{"pull_ms", lastPullMs_}, {"absent", absent}};
}

const QuadtreePyramid* RemoteCameras::silhouette(size_t c) const {
  return cams_[c].outcome == PullOutcome::Frame ? &messages_[c].silhouette : nullptr;
}

const QuadtreePyramid* RemoteCameras::abstain(size_t c) const {
  return cams_[c].outcome == PullOutcome::Frame && messages_[c].abstain ? &*messages_[c].abstain : nullptr;
}

json RemoteCameras::report() const {
  const PullerStats& s = puller_->stats();
  json cams = json::array();
  for (size_t c = 0; c < cams_.size(); ++c)
    cams.push_back({{"camera", c},
                    {"frames", cams_[c].frames},
                    {"absent", cams_[c].absent},
                    {"rejected", cams_[c].rejected},
                    {"last_problem", cams_[c].lastProblem}});
  return {{"codec", a_.codec},
          {"pull_ms", Distribution::of(pullMs_).toJson()},
          {"bytes_per_camera_frame", Distribution::of(bytes_).toJson()},
          {"decode_ms_per_camera_frame", Distribution::of(decodeMs_).toJson()},
          {"silhouette_bytes_per_camera_frame", Distribution::of(silBytes_).toJson()},
          {"abstention_bytes_per_camera_frame", Distribution::of(absBytes_).toJson()},
          {"unpack_ms_per_frame", Distribution::of(unpackMs_).toJson()},
          {"mode", a_.live ? "live" : "lockstep"},
          {"tolerance_ms", a_.toleranceMs},
          {"capture_spread_ms", Distribution::of(spreadMs_).toJson()},
          {"live_wait_for_frame_ms", Distribution::of(waitMs_).toJson()},
          {"stale", stale_},
          {"second_rounds", secondRounds_},
          {"late_replies", s.late},
          {"rejected", s.rejected},
          {"timeouts", s.timeouts},
          {"unreachable", s.unreachable},
          {"cameras", cams}};
}

std::string RemoteCameras::summary() const {
  const Distribution p = Distribution::of(pullMs_), b = Distribution::of(bytes_), dm = Distribution::of(decodeMs_),
                     um = Distribution::of(unpackMs_);
  const PullerStats& s = puller_->stats();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  transport (%s): pull p50 %.2f / p99 %.2f ms (%s), %.0f bytes per "
                "camera and frame at the median (max %.0f), decode %.3f ms per camera (%.2f ms per frame with the change "
                "flags, all cameras); %llu timeouts, %llu unreachable, %llu rejected, %llu late replies dropped\n",
                a_.codec.c_str(), p.p50, p.p99,
                a_.live ? "from the first camera's answer" : "lockstep: the nodes' work on the frame included", b.p50, b.max, dm.mean, um.mean, (unsigned long long)s.timeouts,
                (unsigned long long)s.unreachable, (unsigned long long)s.rejected, (unsigned long long)s.late);
  std::string text = buf;
  if (a_.live) {
    const Distribution w = Distribution::of(waitMs_);
    std::snprintf(buf, sizeof buf,
                  "  live: %zu frames (the pull counted from the first camera's answer; before it the server waited "
                  "p50 %.1f ms for a new frame), %llu camera frames stale (capture more than %.1f ms off the frame's)\n",
                  pullMs_.size(), w.p50, (unsigned long long)stale_, a_.toleranceMs);
    text += buf;
  }
  text += "  frames used per camera:";
  for (const Camera_& k : cams_) text += " " + std::to_string(k.frames);
  text += "\n";
  return text;
}

}  // namespace hg

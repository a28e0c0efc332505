#include "host/cli/remote_cameras.h"

#include <atomic>
#include <chrono>
#include <thread>
#include <cstdio>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/cli/cli_common.h"
#include "host/common/distribution.h"

namespace hg {

using json = nlohmann::json;

RemoteCameras::RemoteCameras(const ReconstructArgs& a, const std::string& dataset, const std::vector<Camera>& cameras)
    : a_(a), cams_(cameras.size()) {
  std::vector<std::string> endpoints;
  if (!a.rig.empty()) {
    json rig;
    try {
      rig = json::parse(readInputFile(a.rig, size_t(1) << 20, "rig file"));
    } catch (const json::exception& e) {
      throw InputError(a.rig + ": not JSON: " + e.what());
    }
    if (!rig.contains("cameras") || !rig["cameras"].is_array() || rig["cameras"].size() != cameras.size())
      throw InputError(a.rig + ": \"cameras\" must list " + std::to_string(cameras.size()) + " cameras, one per camera of " +
                       dataset);
    for (const json& c : rig["cameras"]) {
      if (!c.is_object() || !c.contains("endpoint") || !c["endpoint"].is_string())
        throw InputError(a.rig + ": every camera needs an \"endpoint\" string");
      endpoints.push_back(c["endpoint"].get<std::string>());
    }
  } else {
    for (const std::string& f : a.faults) faults_.push_back(parseNodeFault(f));
    for (const NodeFault& f : faults_)
      if (f.camera >= cameras.size()) throw InputError("fault on camera " + std::to_string(f.camera) + ": no such camera");
    std::vector<std::vector<std::string>> args;
    for (size_t c = 0; c < cameras.size(); ++c) {
      std::vector<std::string> v = {"--camera", std::to_string(c), "--dataset", dataset, "--backend", a.backend,
                                    "--silhouettes", a.silhouettes, "--codec", a.codec, "--lockstep"};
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

RemoteCameras::~RemoteCameras() = default;

void RemoteCameras::pull(uint32_t f) {
  // The first pull, and the one after a restart, wait for connections being made.
  bool connecting = pullMs_.empty();
  for (const NodeFault& fault : faults_) {
    if (fault.frame != f || !nodes_) continue;
    switch (fault.kind) {
      case NodeFault::Kind::Kill: nodes_->kill(fault.camera); break;
      case NodeFault::Kind::Restart:
        nodes_->restart(fault.camera);
        connecting = true;
        break;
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
  std::vector<PullRequest> requests(cams_.size());
  for (PullRequest& r : requests) {
    r.lockstep = true;
    r.wanted = f;
    r.waitMs = uint32_t(a_.pullDeadlineMs);
  }
  const auto deadline = std::chrono::microseconds(int64_t(a_.pullDeadlineMs * 1000));
  const auto t = Clock::now();
  std::vector<CameraPull> pulls = puller_->pull(std::move(requests), deadline, connecting ? deadline : std::chrono::microseconds(0));
  lastPullMs_ = msSince(t);
  pullMs_.push_back(lastPullMs_);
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
    decodeMs_.push_back(pulls[c].decodeMs);
  }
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
          {"unpack_ms_per_frame", Distribution::of(unpackMs_).toJson()},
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
                "  transport (%s): pull p50 %.2f / p99 %.2f ms (lockstep: the nodes' segmentation included), %.0f bytes per "
                "camera and frame at the median (max %.0f), decode %.3f ms per camera (%.2f ms per frame with the change "
                "flags, all cameras); %llu timeouts, %llu unreachable, %llu rejected, %llu late replies dropped\n",
                a_.codec.c_str(), p.p50, p.p99, b.p50, b.max, dm.mean, um.mean, (unsigned long long)s.timeouts,
                (unsigned long long)s.unreachable, (unsigned long long)s.rejected, (unsigned long long)s.late);
  std::string text = buf;
  text += "  frames used per camera:";
  for (const Camera_& k : cams_) text += " " + std::to_string(k.frames);
  text += "\n";
  return text;
}

}  // namespace hg

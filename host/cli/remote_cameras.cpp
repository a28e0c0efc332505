#include "host/cli/remote_cameras.h"

#include <chrono>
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
  std::vector<PullRequest> requests(cams_.size());
  for (PullRequest& r : requests) {
    r.lockstep = true;
    r.wanted = f;
    r.waitMs = uint32_t(a_.pullDeadlineMs);
  }
  const auto t = Clock::now();
  std::vector<CameraPull> pulls =
      puller_->pull(std::move(requests), std::chrono::microseconds(int64_t(a_.pullDeadlineMs * 1000)),
                    connecting ? std::chrono::microseconds(int64_t(a_.pullDeadlineMs * 1000)) : std::chrono::microseconds(0));
  lastPullMs_ = msSince(t);
  pullMs_.push_back(lastPullMs_);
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
    bytes_.push_back(double(pulls[c].bytes));
    decodeMs_.push_back(pulls[c].decodeMs);
    const auto r0 = Clock::now();
    k.message = std::move(pulls[c].message);
    k.silhouette = std::move(k.message.silhouette);
    k.silhouette.rebaseChanges(k.hasLast ? &k.lastSilhouette : nullptr);
    k.lastSilhouette = k.silhouette;
    k.hasLast = true;
    if (k.message.abstain) {
      k.abstain = std::move(*k.message.abstain);
      k.message.abstain.reset();
      k.abstain.rebaseChanges(k.hasLastAbstain ? &k.lastAbstain : nullptr);
      k.lastAbstain = k.abstain;
      k.hasLastAbstain = true;
    }
    rebaseMs_.push_back(msSince(r0));
  }
}

json RemoteCameras::frameJson() const {
  json absent = json::array();
  for (size_t c = 0; c < cams_.size(); ++c)
    if (cams_[c].outcome != PullOutcome::Frame) absent.push_back({{"camera", c}, {"why", pullOutcomeName(cams_[c].outcome)}});
  return {{"pull_ms", lastPullMs_}, {"absent", absent}};
}

const QuadtreePyramid* RemoteCameras::silhouette(size_t c) const {
  return cams_[c].outcome == PullOutcome::Frame ? &cams_[c].silhouette : nullptr;
}

const QuadtreePyramid* RemoteCameras::abstain(size_t c) const {
  return cams_[c].outcome == PullOutcome::Frame && cams_[c].hasLastAbstain ? &cams_[c].abstain : nullptr;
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
          {"rebase_ms_per_camera_frame", Distribution::of(rebaseMs_).toJson()},
          {"late_replies", s.late},
          {"rejected", s.rejected},
          {"timeouts", s.timeouts},
          {"unreachable", s.unreachable},
          {"cameras", cams}};
}

std::string RemoteCameras::summary() const {
  const Distribution p = Distribution::of(pullMs_), b = Distribution::of(bytes_), dm = Distribution::of(decodeMs_);
  const PullerStats& s = puller_->stats();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  transport (%s): pull p50 %.2f / p99 %.2f ms (lockstep: the nodes' segmentation included), %.0f bytes per "
                "camera and frame at the median (max %.0f), decode %.3f ms per camera; %llu timeouts, %llu unreachable, %llu "
                "rejected, %llu late replies dropped\n",
                a_.codec.c_str(), p.p50, p.p99, b.p50, b.max, dm.mean, (unsigned long long)s.timeouts,
                (unsigned long long)s.unreachable, (unsigned long long)s.rejected, (unsigned long long)s.late);
  std::string text = buf;
  text += "  frames used per camera:";
  for (const Camera_& k : cams_) text += " " + std::to_string(k.frames);
  text += "\n";
  return text;
}

}  // namespace hg

#pragma once
// The silhouettes of `reconstruct --distributed` and `server --rig`: pulled every frame from
// camera node processes over ZeroMQ (host/net), their change flags made again against what this
// server last used of each camera, with the transport's figures kept for the report.
#include <nlohmann/json.hpp>

#include <atomic>
#include <memory>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/cli/node_processes.h"
#include "host/cli/reconstruct_command.h"
#include "host/dataset/dataset.h"
#include "host/net/camera_puller.h"
#include "host/net/joint_state_feed.h"

namespace hg {

// A rig file: {"cameras": [{"endpoint": "tcp://HOST:PORT", "calibration": "cam_00.yml"}, ...]},
// one entry per camera in the dataset's order; "calibration" (OpenCV YAML, relative to the rig
// file) is optional and replaces the dataset's calibration of that camera (same image size).
struct RigFile {
  std::vector<std::string> endpoints;
  std::vector<std::optional<Camera>> calibrations;
};
// Throws InputError naming the file for anything that does not fit `cameras`.
RigFile readRigFile(const std::string& path, const std::vector<Camera>& cameras);

class RemoteCameras {
 public:
  // --distributed: starts a node per camera of `dataset` (lockstep replay); with `a.rig`: the
  // rig file's endpoints. Throws InputError for a rig file that does not fit the cameras.
  // Live --distributed also stands in for the robot controller: it publishes the recording's
  // joint states (`joints`) on the wall clock from the first pull on, and the nodes take the
  // arm's pose from that feed.
  RemoteCameras(const ReconstructArgs& a, const std::string& dataset, const std::vector<Camera>& cameras,
                const std::vector<JointRow>& joints);
  ~RemoteCameras();

  // Lockstep: frame f from every camera, as long as the pull deadline allows.
  void pull(uint32_t f);
  // Live: the newest frame after the last one, from every camera that has it in time. The time
  // rule: the frame's time is the newest capture among the answers; a camera whose capture time
  // is further than the tolerance from it is asked once more for that very frame (its node keeps
  // the last few), and abstains (Stale) if it cannot give it before the deadline. Returns the
  // frame's sequence number, or -1 when no camera had a new frame in time. Throws InputError
  // when none has answered with a frame for thirty seconds.
  int64_t pullLive();
  // This frame's pyramids of camera c, change flags against the last frame used; null: the
  // camera abstains this frame (no answer, no frame, rejected).
  const QuadtreePyramid* silhouette(size_t c) const;
  const QuadtreePyramid* abstain(size_t c) const;
  const CameraMessage& message(size_t c) const { return messages_[c]; }
  PullOutcome outcome(size_t c) const { return cams_[c].outcome; }
  double pullMs() const { return lastPullMs_; }
  // This frame's pull: its time and the cameras that abstained, and why.
  nlohmann::json frameJson() const;

  // The transport's figures: pull latency, bytes per camera and frame, decode cost, outcomes.
  nlohmann::json report() const;
  std::string summary() const;

 private:
  struct Camera_ {
    PullOutcome outcome = PullOutcome::Timeout;
    // The last frame used (the change flags' base); this frame's is in messages_[c].
    QuadtreePyramid lastSilhouette, lastAbstain;
    bool hasLast = false, hasLastAbstain = false;
    uint64_t frames = 0, absent = 0, rejected = 0;
    std::string lastProblem;
  };
  const ReconstructArgs& a_;
  void startFeed(double epoch);
  std::vector<JointRow> joints_;
  std::unique_ptr<JointStatePublisher> feed_;
  std::thread feedThread_;
  std::atomic<bool> feedStop_{false};
  std::unique_ptr<NodeProcesses> nodes_;
  std::unique_ptr<CameraPuller> puller_;
  std::vector<NodeFault> faults_;
  std::vector<Camera_> cams_;
  std::vector<CameraMessage> messages_;
  void startPull();
  void finishPull(std::vector<CameraPull>& pulls);
  std::chrono::microseconds deadline() const;
  std::vector<double> pullMs_, bytes_, silBytes_, absBytes_, decodeMs_, unpackMs_, spreadMs_, waitMs_;
  double lastPullMs_ = 0;
  uint32_t steps_ = 0;
  int64_t lastLive_ = -1;
  bool liveStarted_ = false;
  std::chrono::steady_clock::time_point lastAnswer_ = std::chrono::steady_clock::now();
  uint64_t stale_ = 0, secondRounds_ = 0;
};

}  // namespace hg

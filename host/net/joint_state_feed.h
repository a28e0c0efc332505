#pragma once
// The robot controller's joint states to the camera nodes. A node must render the arm's mask at
// the pose of its own capture time (the arm must never be learned as background, and the server
// masks it at the pose the node reports), so the controller publishes every joint state it sets,
// timestamped on the rig's clock, and each node interpolates to its capture time.
//
// ZeroMQ PUB/SUB: one publisher, any number of nodes, a node that joins late needs only the
// recent past, and a slow node must never hold the controller up (PUB drops for a subscriber that
// does not keep up). A message is one frame: "HGJS" | u16 version | u16 joints | f64 time (s) |
// f64 q[joints] (radians), little endian.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hg {

struct JointSample {
  double time = 0;
  std::vector<double> q;
};

std::vector<uint8_t> encodeJointSample(const JointSample& s);
std::optional<JointSample> decodeJointSample(const uint8_t* data, size_t size);

class JointStatePublisher {
 public:
  // Binds (tcp://127.0.0.1:* for a port the system picks). Throws InputError when it cannot.
  explicit JointStatePublisher(const std::string& endpoint);
  ~JointStatePublisher();
  const std::string& endpoint() const { return bound_; }
  void publish(const JointSample& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string bound_;
};

class JointStateSubscriber {
 public:
  // Connects to the controller's publisher; keeps the last `keep` samples.
  explicit JointStateSubscriber(const std::string& endpoint, size_t keep = 512);
  ~JointStateSubscriber();
  // The joints at time t: interpolated between the samples either side of it (exactly a sample's
  // when one is at t). Waits up to `wait` for a sample at or after t; nullopt when none came, or
  // when t is older than what is kept (the node cannot mask the arm: it must abstain).
  std::optional<std::vector<double>> at(double t, std::chrono::milliseconds wait);
  uint64_t received() const;
  uint64_t rejected() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hg

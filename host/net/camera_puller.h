#pragma once
// The server's side of the pull transport (camera_endpoint.h has the node's and why the sockets
// are what they are): one DEALER per camera, every camera asked at once, the replies taken as
// they come until every camera has answered or the pull's deadline passes. A camera that does
// not answer in time, is not connected, or answers with something that fails its checks
// abstains from the frame; none of it blocks the others.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/net/camera_wire.h"

namespace hg {

enum class PullOutcome : uint8_t {
  Frame,        // a message that passed its checks
  NoFrame,      // the node has no frame (yet, or not the one asked for)
  Timeout,      // no answer before the deadline
  Unreachable,  // not connected: the request could not even be queued
  Rejected,     // an answer that failed its checks (garbage, truncated, wrong version or camera)
  Stale,        // a frame captured too far from the others to be combined with them
};
const char* pullOutcomeName(PullOutcome o);

struct CameraPull {
  PullOutcome outcome = PullOutcome::Timeout;
  std::vector<uint8_t> bytes;   // with Frame: the message as it came (header checked, see decode)
  CameraMessageHeader header;   // with Frame
  std::string problem;          // with Rejected: why
  double latencyMs = 0;         // request sent -> reply received (Frame, NoFrame, Rejected)
  double decodeMs = 0;          // decode(): decompressing and decoding it
};

struct PullerStats {
  uint64_t pulls = 0, late = 0, rejected = 0, timeouts = 0, unreachable = 0;
};

struct PullerOptions {
  // How long a connection may go without traffic before ZeroMQ drops it (heartbeats every
  // third of it); a dead node machine is also caught by every pull's deadline.
  int heartbeatMs = 300;
  int reconnectMs = 50;  // first reconnection attempt after a node went away
};

class CameraPuller {
 public:
  // One camera per endpoint, in rig order; `calibrations[c]` is what camera c's messages must
  // carry (calibrationId of the rig file's camera), `sizes[c]` its image size.
  CameraPuller(std::vector<std::string> endpoints, std::vector<uint64_t> calibrations,
               std::vector<std::pair<uint32_t, uint32_t>> sizes, PullerOptions options = {});
  ~CameraPuller();
  CameraPuller(const CameraPuller&) = delete;
  CameraPuller& operator=(const CameraPuller&) = delete;

  size_t cameras() const;
  // One pull: request r[c] to camera c (r[c].id is set here), all at once; returns when every
  // camera has answered or `deadline` has passed. A camera without a connection is unreachable
  // at once, unless `connectGrace` (at most the deadline) lets the pull wait for its
  // connection: the first pull, or one right after a node was restarted.
  // With `afterFirst` > 0 the pull also ends that long after the first frame came (a live
  // server waits for a new frame, then gives the other cameras that long to send theirs).
  std::vector<CameraPull> pull(std::vector<PullRequest> requests, std::chrono::microseconds deadline,
                               std::chrono::microseconds connectGrace = std::chrono::microseconds(0),
                               std::chrono::microseconds afterFirst = std::chrono::microseconds(0));
  // The pulled frames decoded into messages[c] (their storage reused frame after frame), on up
  // to `threads` threads; a message that fails to decode or has another image size than camera
  // c's turns its pull Rejected.
  void decode(std::vector<CameraPull>& pulls, std::vector<CameraMessage>& messages, unsigned threads);
  const PullerStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hg

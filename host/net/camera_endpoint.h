#pragma once
// The camera node's side of the pull transport: a ROUTER socket bound to the node's endpoint,
// served by a thread of its own, answering every pull from a small ring of the latest encoded
// messages. The node's frame loop publishes into it and never waits for the network; a pull is
// answered with bytes encoded once, at publish time.
//
// Why ROUTER here and one DEALER per camera on the server (camera_puller.h): the server asks every
// camera at once and must never be stuck on a camera that does not answer. REQ/REP would be
// (a REQ socket whose reply is lost cannot send again), and ZeroMQ's CONFLATE, the built-in
// "latest only" queue, drops multipart messages and does not work on ROUTER or DEALER; so the
// one-slot latest buffer is ours, on the node, and the sockets only carry a request and its
// reply. Requests carry an id; the server drops a reply to an older request.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace hg {

struct EndpointStats {
  uint64_t requests = 0, replies = 0, rejected = 0, held = 0;
};

class CameraEndpoint {
 public:
  // Binds to `endpoint` (e.g. tcp://127.0.0.1:5600, tcp://*:5600, or tcp://127.0.0.1:* for a
  // port the system picks); keeps the latest `keep` messages (lockstep pulls ask for one by
  // number). Throws InputError when the endpoint cannot be bound.
  explicit CameraEndpoint(const std::string& endpoint, size_t keep = 4);
  ~CameraEndpoint();
  CameraEndpoint(const CameraEndpoint&) = delete;
  CameraEndpoint& operator=(const CameraEndpoint&) = delete;

  // The endpoint as bound (a wildcard port resolved).
  const std::string& endpoint() const { return bound_; }
  // A new frame, sequence numbers increasing; wakes pulls held for it. A null message: the node
  // has no result it vouches for at this frame (it abstains; the pull is told "no frame").
  void publish(uint64_t sequence, std::shared_ptr<const std::vector<uint8_t>> message);
  // The highest frame a pull has asked for (0 before any).
  uint64_t demanded() const;
  // Blocks until the first pull has come (or `timeout`); its frame time, the server's clock's
  // origin for a live node that was given none.
  std::optional<double> firstPullTime(std::chrono::milliseconds timeout);
  // Lockstep: blocks until some pull has asked for frame `next` or later, or `timeout` passes;
  // true when one has.
  bool waitForDemand(uint64_t next, std::chrono::milliseconds timeout);
  EndpointStats stats() const;

 private:
  struct Impl;
  void serve();
  std::unique_ptr<Impl> impl_;
  std::string bound_;
  std::thread thread_;
};

}  // namespace hg

#include "host/net/camera_puller.h"

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <algorithm>
#include <atomic>
#include <thread>

#include "engine/error.h"

namespace hg {

namespace {
using Clock = std::chrono::steady_clock;
double msBetween(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }
}  // namespace

const char* pullOutcomeName(PullOutcome o) {
  switch (o) {
    case PullOutcome::Frame: return "frame";
    case PullOutcome::NoFrame: return "no frame";
    case PullOutcome::Timeout: return "timeout";
    case PullOutcome::Unreachable: return "unreachable";
    case PullOutcome::Rejected: return "rejected";
    case PullOutcome::Stale: return "stale";
  }
  return "?";
}

struct CameraPuller::Impl {
  zmq::context_t context{1};
  std::vector<zmq::socket_t> sockets;
  std::vector<uint64_t> calibrations;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  uint64_t nextId = 1;
  PullerStats stats;
};

CameraPuller::CameraPuller(std::vector<std::string> endpoints, std::vector<uint64_t> calibrations,
                           std::vector<std::pair<uint32_t, uint32_t>> sizes, PullerOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (endpoints.size() != calibrations.size() || endpoints.size() != sizes.size())
    throw InputError("camera puller: endpoints, calibrations and sizes differ in count");
  impl_->calibrations = std::move(calibrations);
  impl_->sizes = std::move(sizes);
  for (const std::string& e : endpoints) {
    zmq::socket_t s(impl_->context, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    // Queue a request only on a live connection: a dead node's pulls fail at once instead of
    // piling up for it (and being answered, stale, when it comes back).
    s.set(zmq::sockopt::immediate, 1);
    s.set(zmq::sockopt::reconnect_ivl, options.reconnectMs);
    s.set(zmq::sockopt::reconnect_ivl_max, std::max(options.reconnectMs, 200));
    s.set(zmq::sockopt::heartbeat_ivl, std::max(1, options.heartbeatMs / 3));
    s.set(zmq::sockopt::heartbeat_timeout, options.heartbeatMs);
    s.set(zmq::sockopt::heartbeat_ttl, options.heartbeatMs);
    s.set(zmq::sockopt::maxmsgsize, int64_t(kMaxCameraMessageBytes));
    try {
      s.connect(e);
    } catch (const zmq::error_t& err) {
      throw InputError("camera puller: bad endpoint '" + e + "': " + err.what());
    }
    impl_->sockets.push_back(std::move(s));
  }
}

CameraPuller::~CameraPuller() = default;

size_t CameraPuller::cameras() const { return impl_->sockets.size(); }
const PullerStats& CameraPuller::stats() const { return impl_->stats; }

void CameraPuller::decode(std::vector<CameraPull>& pulls, std::vector<CameraMessage>& messages, unsigned threads) {
  Impl& m = *impl_;
  messages.resize(pulls.size());
  std::vector<size_t> todo;
  for (size_t c = 0; c < pulls.size(); ++c)
    if (pulls[c].outcome == PullOutcome::Frame) todo.push_back(c);
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next++) < todo.size();) {
      const size_t c = todo[i];
      CameraPull& p = pulls[c];
      const auto t = Clock::now();
      try {
        decodeCameraMessage(p.bytes, messages[c]);
        if (messages[c].silhouette.layout().width() != m.sizes[c].first ||
            messages[c].silhouette.layout().height() != m.sizes[c].second)
          throw InputError("camera " + std::to_string(c) + " sent another image size");
      } catch (const std::exception& e) {
        p.outcome = PullOutcome::Rejected;
        p.problem = e.what();
      }
      p.decodeMs = msBetween(t, Clock::now());
    }
  };
  const unsigned n = std::max(1u, std::min<unsigned>(threads, unsigned(todo.size())));
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < n; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const size_t c : todo)
    if (pulls[c].outcome == PullOutcome::Rejected) ++m.stats.rejected;
}

std::vector<CameraPull> CameraPuller::pull(std::vector<PullRequest> requests, std::chrono::microseconds deadline,
                                           std::chrono::microseconds connectGrace, std::chrono::microseconds afterFirst) {
  Impl& m = *impl_;
  const size_t n = m.sockets.size();
  if (requests.size() != n) throw InputError("camera puller: one request per camera");
  std::vector<CameraPull> out(n);
  std::vector<bool> waiting(n, false);
  const auto start = Clock::now();
  auto end = start + deadline;
  bool anyFrame = false;
  ++m.stats.pulls;
  size_t open = 0;
  std::vector<bool> unsent(n, true);
  auto trySend = [&](size_t c) {
    const std::vector<uint8_t> bytes = encodePullRequest(requests[c]);
    bool sent = false;
    try {
      sent = bool(m.sockets[c].send(zmq::buffer(bytes), zmq::send_flags::dontwait));
    } catch (const zmq::error_t&) {
    }
    if (!sent) return;
    unsent[c] = false;
    waiting[c] = true;
    ++open;
  };
  for (size_t c = 0; c < n; ++c) {
    requests[c].id = m.nextId++;
    trySend(c);
  }
  const auto graceEnd = start + std::min(connectGrace, deadline);
  while (Clock::now() < graceEnd && std::find(unsent.begin(), unsent.end(), true) != unsent.end()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    for (size_t c = 0; c < n; ++c)
      if (unsent[c]) trySend(c);
  }
  for (size_t c = 0; c < n; ++c)
    if (unsent[c]) {
      out[c].outcome = PullOutcome::Unreachable;
      ++m.stats.unreachable;
    }
  std::vector<zmq::pollitem_t> items(n);
  std::vector<zmq::message_t> parts;
  while (open > 0) {
    const auto now = Clock::now();
    if (now >= end) break;
    for (size_t c = 0; c < n; ++c) items[c] = {m.sockets[c].handle(), 0, short(waiting[c] ? ZMQ_POLLIN : 0), 0};
    zmq::poll(items.data(), n, std::chrono::duration_cast<std::chrono::milliseconds>(end - now + std::chrono::microseconds(999)));
    for (size_t c = 0; c < n; ++c) {
      if (!waiting[c] || !(items[c].revents & ZMQ_POLLIN)) continue;
      while (waiting[c]) {
        parts.clear();
        if (!zmq::recv_multipart(m.sockets[c], std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
        const auto got = Clock::now();
        const auto header =
            parts.empty() ? std::nullopt : decodeReplyHeader({static_cast<const uint8_t*>(parts[0].data()), parts[0].size()});
        if (header && header->request != requests[c].id) {
          ++m.stats.late;  // the answer to a pull that had given up on it
          continue;
        }
        CameraPull& p = out[c];
        p.latencyMs = msBetween(start, got);
        waiting[c] = false;
        --open;
        if (!header || (header->status == ReplyStatus::Frame) != (parts.size() == 2) || parts.size() > 2) {
          p.outcome = PullOutcome::Rejected;
          p.problem = "not a reply of this protocol version";
          ++m.stats.rejected;
          break;
        }
        if (header->status != ReplyStatus::Frame) {
          p.outcome = PullOutcome::NoFrame;
          break;
        }
        const std::span<const uint8_t> body(static_cast<const uint8_t*>(parts[1].data()), parts[1].size());
        const auto h = peekCameraMessage(body);
        std::string problem;
        if (!h)
          problem = "not a camera message of this version";
        else if (h->camera != c)
          problem = "camera " + std::to_string(c) + "'s endpoint sent camera " + std::to_string(h->camera) + "'s frame";
        else if (h->calibration != m.calibrations[c])
          problem = "camera " + std::to_string(c) + "'s calibration id differs from the rig file's";
        else if (requests[c].lockstep && h->sequence != requests[c].wanted)
          problem = "camera " + std::to_string(c) + " sent frame " + std::to_string(h->sequence) + " for " +
                    std::to_string(requests[c].wanted);
        if (!problem.empty()) {
          p.outcome = PullOutcome::Rejected;
          p.problem = problem;
          ++m.stats.rejected;
          break;
        }
        p.outcome = PullOutcome::Frame;
        p.header = *h;
        if (!anyFrame && afterFirst.count() > 0) end = std::min(end, got + afterFirst);
        anyFrame = true;
        p.bytes.assign(body.begin(), body.end());
      }
    }
  }
  for (size_t c = 0; c < n; ++c)
    if (waiting[c]) {
      out[c].outcome = PullOutcome::Timeout;
      ++m.stats.timeouts;
    }
  return out;
}

}  // namespace hg

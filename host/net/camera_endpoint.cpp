#include "host/net/camera_endpoint.h"

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <algorithm>
#include <atomic>

#include "engine/error.h"
#include "host/net/camera_wire.h"

namespace hg {

namespace {
using Clock = std::chrono::steady_clock;

struct Held {
  zmq::message_t identity;
  PullRequest request;
  Clock::time_point deadline;
};
}  // namespace

struct CameraEndpoint::Impl {
  zmq::context_t context{1};
  zmq::socket_t router{context, zmq::socket_type::router};
  zmq::socket_t wakeIn{context, zmq::socket_type::pair}, wakeOut{context, zmq::socket_type::pair};
  size_t keep;
  mutable std::mutex mutex;
  std::condition_variable demandChanged;
  std::deque<std::pair<uint64_t, std::shared_ptr<const std::vector<uint8_t>>>> ring;  // oldest first
  uint64_t demanded = 0;
  bool anyDemand = false;
  std::optional<double> firstPullTime;
  std::atomic<bool> stopping{false};
  EndpointStats stats;
};

CameraEndpoint::CameraEndpoint(const std::string& endpoint, size_t keep) : impl_(std::make_unique<Impl>()) {
  impl_->keep = std::max<size_t>(1, keep);
  Impl& m = *impl_;
  m.router.set(zmq::sockopt::linger, 0);
  // A server that went away must not leave replies queued for it without bound.
  m.router.set(zmq::sockopt::sndhwm, 64);
  m.router.set(zmq::sockopt::router_mandatory, 0);
  m.router.set(zmq::sockopt::maxmsgsize, int64_t(kPullBytes * 4));
  try {
    m.router.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw InputError("camera node: cannot listen on " + endpoint + ": " + e.what());
  }
  bound_ = m.router.get(zmq::sockopt::last_endpoint);
  const std::string wake = "inproc://camera-endpoint-wake";
  m.wakeIn.bind(wake);
  m.wakeOut.connect(wake);
  thread_ = std::thread([this] { serve(); });
}

CameraEndpoint::~CameraEndpoint() {
  impl_->stopping = true;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->wakeOut.send(zmq::buffer("s", 1), zmq::send_flags::dontwait);
  }
  impl_->demandChanged.notify_all();
  if (thread_.joinable()) thread_.join();
}

void CameraEndpoint::publish(uint64_t sequence, std::shared_ptr<const std::vector<uint8_t>> message) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->ring.emplace_back(sequence, std::move(message));
  while (impl_->ring.size() > impl_->keep) impl_->ring.pop_front();
  impl_->wakeOut.send(zmq::buffer("p", 1), zmq::send_flags::dontwait);
}

bool CameraEndpoint::waitForDemand(uint64_t next, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->demandChanged.wait_for(lock, timeout, [&] {
    return impl_->stopping || (impl_->anyDemand && impl_->demanded >= next);
  }) && !impl_->stopping;
}

std::optional<double> CameraEndpoint::firstPullTime(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->demandChanged.wait_for(lock, timeout, [&] { return impl_->stopping || impl_->firstPullTime.has_value(); });
  return impl_->firstPullTime;
}

uint64_t CameraEndpoint::demanded() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->demanded;
}

EndpointStats CameraEndpoint::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

void CameraEndpoint::serve() {
  Impl& m = *impl_;
  std::vector<Held> held;
  // Under the mutex: the message this request takes now, or null to keep holding it.
  enum class Answer { Frame, NoFrame, Gone, Hold };
  auto answer = [&](const PullRequest& r, bool expired, std::shared_ptr<const std::vector<uint8_t>>& out) {
    if (r.lockstep) {
      for (const auto& [seq, msg] : m.ring)
        if (seq == r.wanted) {
          out = msg;
          return msg ? Answer::Frame : Answer::NoFrame;
        }
      if (!m.ring.empty() && m.ring.front().first > r.wanted) return Answer::Gone;
      return expired ? Answer::NoFrame : Answer::Hold;
    }
    if (!m.ring.empty() && (m.ring.back().first >= r.wanted || expired)) {
      out = m.ring.back().second;
      return out ? Answer::Frame : Answer::NoFrame;
    }
    if (m.ring.empty() && (expired || r.wanted == 0)) return Answer::NoFrame;
    return expired ? Answer::NoFrame : Answer::Hold;
  };
  auto reply = [&](zmq::message_t& identity, const PullRequest& r, Answer a,
                   const std::shared_ptr<const std::vector<uint8_t>>& msg) {
    const ReplyStatus status = a == Answer::Frame ? ReplyStatus::Frame : a == Answer::Gone ? ReplyStatus::Gone : ReplyStatus::NoFrame;
    const std::vector<uint8_t> header = encodeReplyHeader({status, r.id});
    try {
      m.router.send(identity, zmq::send_flags::sndmore | zmq::send_flags::dontwait);
      if (msg) {
        m.router.send(zmq::buffer(header), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        m.router.send(zmq::buffer(*msg), zmq::send_flags::dontwait);
      } else {
        m.router.send(zmq::buffer(header), zmq::send_flags::dontwait);
      }
    } catch (const zmq::error_t&) {
      return;  // the server went away; its next pull comes on a new connection
    }
    std::lock_guard<std::mutex> lock(m.mutex);
    ++m.stats.replies;
  };
  while (!m.stopping) {
    auto now = Clock::now();
    long timeoutMs = 200;
    for (const Held& h : held)
      timeoutMs = std::min<long>(timeoutMs, std::max<long>(0, std::chrono::duration_cast<std::chrono::milliseconds>(h.deadline - now).count() + 1));
    zmq::pollitem_t items[] = {{m.router.handle(), 0, ZMQ_POLLIN, 0}, {m.wakeIn.handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 2, std::chrono::milliseconds(timeoutMs));
    if (items[1].revents & ZMQ_POLLIN) {
      zmq::message_t drop;
      while (m.wakeIn.recv(drop, zmq::recv_flags::dontwait)) {
      }
    }
    if (items[0].revents & ZMQ_POLLIN) {
      std::vector<zmq::message_t> parts;
      while (true) {
        parts.clear();
        if (!zmq::recv_multipart(m.router, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
        std::optional<PullRequest> r;
        if (parts.size() == 2) r = decodePullRequest({static_cast<const uint8_t*>(parts[1].data()), parts[1].size()});
        std::lock_guard<std::mutex> lock(m.mutex);
        ++m.stats.requests;
        if (!r) {
          ++m.stats.rejected;  // garbage is dropped unanswered: the sender's deadline covers it
          continue;
        }
        if (!m.firstPullTime) {
          m.firstPullTime = r->frameTime;
          m.demandChanged.notify_all();
        }
        if (r->lockstep || r->wanted) {
          m.demanded = m.anyDemand ? std::max(m.demanded, r->wanted) : r->wanted;
          m.anyDemand = true;
          m.demandChanged.notify_all();
        }
        held.push_back({std::move(parts[0]), *r, Clock::now() + std::chrono::milliseconds(r->waitMs)});
        ++m.stats.held;
      }
    }
    now = Clock::now();
    for (size_t i = 0; i < held.size();) {
      std::shared_ptr<const std::vector<uint8_t>> msg;
      Answer a;
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        a = answer(held[i].request, now >= held[i].deadline, msg);
      }
      if (a == Answer::Hold) {
        ++i;
        continue;
      }
      reply(held[i].identity, held[i].request, a, msg);
      held.erase(held.begin() + long(i));
    }
  }
}

}  // namespace hg

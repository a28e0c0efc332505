#include "host/net/joint_state_feed.h"

#include <zmq.hpp>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "engine/error.h"
#include "host/net/camera_wire.h"

namespace hg {

namespace {
constexpr char kMagic[4] = {'H', 'G', 'J', 'S'};
constexpr size_t kHeader = 4 + 2 + 2 + 8;
constexpr uint16_t kMaxJoints = 64;
}  // namespace

std::vector<uint8_t> encodeJointSample(const JointSample& s) {
  if (s.q.size() > kMaxJoints) throw InputError("joint state: more than 64 joints");
  std::vector<uint8_t> out(kHeader + 8 * s.q.size());
  std::memcpy(out.data(), kMagic, 4);
  const uint16_t version = kWireVersion, joints = uint16_t(s.q.size());
  std::memcpy(out.data() + 4, &version, 2);
  std::memcpy(out.data() + 6, &joints, 2);
  std::memcpy(out.data() + 8, &s.time, 8);
  if (!s.q.empty()) std::memcpy(out.data() + kHeader, s.q.data(), 8 * s.q.size());
  return out;
}

std::optional<JointSample> decodeJointSample(const uint8_t* data, size_t size) {
  if (size < kHeader || std::memcmp(data, kMagic, 4) != 0) return std::nullopt;
  uint16_t version, joints;
  std::memcpy(&version, data + 4, 2);
  std::memcpy(&joints, data + 6, 2);
  if (version != kWireVersion || joints > kMaxJoints || size != kHeader + 8 * size_t(joints)) return std::nullopt;
  JointSample s;
  std::memcpy(&s.time, data + 8, 8);
  s.q.resize(joints);
  if (joints) std::memcpy(s.q.data(), data + kHeader, 8 * size_t(joints));
  if (!std::isfinite(s.time)) return std::nullopt;
  for (double v : s.q)
    if (!std::isfinite(v)) return std::nullopt;
  return s;
}

struct JointStatePublisher::Impl {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::pub};
  std::mutex mutex;
};

JointStatePublisher::JointStatePublisher(const std::string& endpoint) : impl_(std::make_unique<Impl>()) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  try {
    impl_->socket.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw InputError("joint state publisher: cannot listen on " + endpoint + ": " + e.what());
  }
  bound_ = impl_->socket.get(zmq::sockopt::last_endpoint);
}

JointStatePublisher::~JointStatePublisher() = default;

void JointStatePublisher::publish(const JointSample& s) {
  const std::vector<uint8_t> bytes = encodeJointSample(s);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

struct JointStateSubscriber::Impl {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::sub};
  size_t keep = 512;
  mutable std::mutex mutex;
  std::condition_variable arrived;
  std::deque<JointSample> samples;  // in time order
  uint64_t received = 0, rejected = 0;
  std::atomic<bool> stopping{false};
  std::thread thread;
};

JointStateSubscriber::JointStateSubscriber(const std::string& endpoint, size_t keep) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.keep = std::max<size_t>(2, keep);
  m.socket.set(zmq::sockopt::linger, 0);
  m.socket.set(zmq::sockopt::subscribe, "");
  m.socket.set(zmq::sockopt::maxmsgsize, int64_t(kHeader + 8 * kMaxJoints));
  m.socket.set(zmq::sockopt::reconnect_ivl, 50);
  m.socket.set(zmq::sockopt::reconnect_ivl_max, 200);
  try {
    m.socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw InputError("joint state feed: bad endpoint '" + endpoint + "': " + e.what());
  }
  m.thread = std::thread([&m] {
    while (!m.stopping) {
      zmq::pollitem_t item{m.socket.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(100));
      if (!(item.revents & ZMQ_POLLIN)) continue;
      zmq::message_t msg;
      while (m.socket.recv(msg, zmq::recv_flags::dontwait)) {
        const auto s = decodeJointSample(static_cast<const uint8_t*>(msg.data()), msg.size());
        std::lock_guard<std::mutex> lock(m.mutex);
        if (!s || (!m.samples.empty() && s->time < m.samples.back().time)) {
          ++m.rejected;  // garbage, or out of time order
          continue;
        }
        m.samples.push_back(*s);
        ++m.received;
        while (m.samples.size() > m.keep) m.samples.pop_front();
        m.arrived.notify_all();
      }
    }
  });
}

JointStateSubscriber::~JointStateSubscriber() {
  impl_->stopping = true;
  impl_->arrived.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::optional<std::vector<double>> JointStateSubscriber::at(double t, std::chrono::milliseconds wait) {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  m.arrived.wait_for(lock, wait, [&] { return m.stopping || (!m.samples.empty() && m.samples.back().time >= t); });
  if (m.samples.empty() || m.samples.back().time < t || m.samples.front().time > t) return std::nullopt;
  size_t i = 0;
  while (m.samples[i].time < t) ++i;
  const JointSample& hi = m.samples[i];
  if (hi.time == t || i == 0) return hi.q;
  const JointSample& lo = m.samples[i - 1];
  if (lo.q.size() != hi.q.size()) return std::nullopt;
  const double w = (t - lo.time) / (hi.time - lo.time);
  std::vector<double> q(lo.q.size());
  for (size_t j = 0; j < q.size(); ++j) q[j] = lo.q[j] + w * (hi.q[j] - lo.q[j]);
  return q;
}

uint64_t JointStateSubscriber::received() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->received;
}

uint64_t JointStateSubscriber::rejected() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->rejected;
}

}  // namespace hg

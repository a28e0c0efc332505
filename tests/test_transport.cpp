// The camera-to-server transport (host/net): the wire format and its rejections, change flags
// rebased on the receiver, and the pull over loopback TCP with the faults a cell has: a node
// that has nothing yet, is slow, dies, comes back, or answers with garbage.
#include <gtest/gtest.h>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <cstdio>
#include <random>
#include <thread>

#include "engine/error.h"
#include "host/net/camera_endpoint.h"
#include "host/net/camera_puller.h"
#include "host/net/camera_wire.h"
#include "host/net/joint_state_feed.h"

namespace hg {
namespace {

using namespace std::chrono_literals;

// A person-like blob that moves with `t`, plus noise pixels.
std::vector<uint8_t> blobMask(uint32_t w, uint32_t h, int t, uint32_t seed) {
  std::vector<uint8_t> m(size_t(w) * h, 0);
  std::mt19937 rng(seed);
  const int cx = int(w) / 3 + 2 * t, cy = int(h) / 2, rx = int(w) / 8, ry = int(h) / 3;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const double dx = (int(x) - cx) / double(rx), dy = (int(y) - cy) / double(ry);
      if (dx * dx + dy * dy <= 1) m[size_t(y) * w + x] = 255;
    }
  for (int i = 0; i < 20; ++i) m[rng() % m.size()] = 255;
  return m;
}

QuadtreePyramid pyramidOf(const std::vector<uint8_t>& mask, uint32_t w, uint32_t h, const QuadtreePyramid* prev) {
  const QuadtreeLayout layout(w, h);
  return QuadtreePyramid(layout, quadtreeReference(layout, mask.data(), prev ? prev->words().data() : nullptr));
}

TEST(Transport, RebasedChangesEqualTheFamilysOwn) {
  // Odd sizes: padding bits in every level's last word.
  for (auto [w, h] : {std::pair{97u, 61u}, std::pair{160u, 90u}, std::pair{33u, 1u}}) {
    const QuadtreePyramid a = pyramidOf(blobMask(w, h, 0, 1), w, h, nullptr);
    const QuadtreePyramid b = pyramidOf(blobMask(w, h, 3, 2), w, h, &a);
    const QuadtreePyramid c = pyramidOf(blobMask(w, h, 7, 3), w, h, &b);
    QuadtreePyramid first = a;
    first.clearChanges();
    first.rebaseChanges(nullptr);
    EXPECT_EQ(first, a) << w << "x" << h;
    QuadtreePyramid next = b;
    next.clearChanges();
    next.rebaseChanges(&a);
    EXPECT_EQ(next, b);
    // A receiver that missed b makes c's changes against a: every pixel that differs from a.
    QuadtreePyramid skipped = c;
    skipped.rebaseChanges(&a);
    EXPECT_EQ(skipped, pyramidOf(blobMask(w, h, 7, 3), w, h, &a));
    EXPECT_EQ(c.mask(), blobMask(w, h, 7, 3));
  }
}

CameraMessage sampleMessage(uint32_t w = 160, uint32_t h = 90, bool abstain = true) {
  CameraMessage m;
  m.camera = 3;
  m.calibration = 0x1234567890abcdefull;
  m.sequence = 42;
  m.captureTime = 1.25;
  m.q = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6};
  m.silhouette = pyramidOf(blobMask(w, h, 1, 4), w, h, nullptr);
  if (abstain) m.abstain = pyramidOf(blobMask(w, h, 4, 5), w, h, nullptr);
  return m;
}

TEST(Transport, MessagesRoundTripInEveryCodec) {
  for (WireCodec codec : {WireCodec::None, WireCodec::Zstd, WireCodec::Lz4}) {
    const CameraMessage m = sampleMessage();
    EncodedSizes sizes;
    const std::vector<uint8_t> bytes = encodeCameraMessage(m, codec, 1, &sizes);
    EXPECT_EQ(sizes.total, bytes.size());
    const CameraMessage d = decodeCameraMessage(bytes);
    EXPECT_EQ(d.camera, m.camera);
    EXPECT_EQ(d.calibration, m.calibration);
    EXPECT_EQ(d.sequence, m.sequence);
    EXPECT_EQ(d.captureTime, m.captureTime);
    EXPECT_EQ(d.q, m.q);
    QuadtreePyramid states = m.silhouette;
    states.clearChanges();
    EXPECT_EQ(d.silhouette, states) << wireCodecName(codec);
    ASSERT_TRUE(d.abstain.has_value());
    EXPECT_EQ(d.abstain->mask(), m.abstain->mask());
    const auto peek = peekCameraMessage(bytes);
    ASSERT_TRUE(peek.has_value());
    EXPECT_EQ(peek->sequence, 42u);
  }
  const CameraMessage without = decodeCameraMessage(encodeCameraMessage(sampleMessage(64, 36, false), WireCodec::Zstd));
  EXPECT_FALSE(without.abstain.has_value());
}

TEST(Transport, BadMessagesAreRejectedNeverTrusted) {
  const std::vector<uint8_t> good = encodeCameraMessage(sampleMessage(), WireCodec::Zstd);
  // Every truncation.
  for (size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(decodeCameraMessage(std::span<const uint8_t>(good.data(), n)), InputError) << n;
  // Another version, another magic, trailing bytes, an unknown codec.
  auto patched = [&](size_t at, uint8_t v) {
    std::vector<uint8_t> b = good;
    b[at] = v;
    return b;
  };
  EXPECT_THROW(decodeCameraMessage(patched(4, 9)), InputError);
  EXPECT_THROW(decodeCameraMessage(patched(0, 'X')), InputError);
  std::vector<uint8_t> longer = good;
  longer.push_back(0);
  EXPECT_THROW(decodeCameraMessage(longer), InputError);
  EXPECT_THROW(decodeCameraMessage(patched(42, 7)), InputError);  // the codec byte
  // Oversized: refused before anything is decoded.
  std::vector<uint8_t> huge(kMaxCameraMessageBytes + 1, 0);
  std::copy(good.begin(), good.end(), huge.begin());
  EXPECT_THROW(decodeCameraMessage(huge), InputError);
  // Random garbage and random bit flips: an error or a message, never a crash.
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    std::vector<uint8_t> b = good;
    for (int k = 0; k < 1 + int(rng() % 4); ++k) b[rng() % b.size()] ^= uint8_t(1u << (rng() % 8));
    try {
      decodeCameraMessage(b);
    } catch (const InputError&) {
    }
  }
  EXPECT_FALSE(decodePullRequest(std::vector<uint8_t>(kPullBytes, 0)).has_value());
  EXPECT_FALSE(decodeReplyHeader(std::vector<uint8_t>(3, 0)).has_value());
}

TEST(Transport, CalibrationIdsTellCamerasApart) {
  Camera a = Camera::lookAt({2, 0, 2}, {0, 0, 0.8}, {0, 0, 1}, 160, 90, 70);
  Camera b = a;
  EXPECT_EQ(calibrationId(a), calibrationId(b));
  b.fx += 1e-9;
  EXPECT_NE(calibrationId(a), calibrationId(b));
  b = a;
  b.t.x() += 1e-6;
  EXPECT_NE(calibrationId(a), calibrationId(b));
}

std::shared_ptr<const std::vector<uint8_t>> frameBytes(uint64_t seq, uint64_t calibration = 7) {
  CameraMessage m = sampleMessage(64, 36, false);
  m.camera = 0;
  m.calibration = calibration;
  m.sequence = seq;
  return std::make_shared<const std::vector<uint8_t>>(encodeCameraMessage(m, WireCodec::Zstd));
}

CameraPuller pullerFor(const std::string& endpoint, uint64_t calibration = 7) {
  return CameraPuller({endpoint}, {calibration}, {{64u, 36u}});
}

std::unique_ptr<CameraPuller> newPuller(const std::string& endpoint) {
  return std::make_unique<CameraPuller>(std::vector<std::string>{endpoint}, std::vector<uint64_t>{7},
                                        std::vector<std::pair<uint32_t, uint32_t>>{{64u, 36u}});
}

PullRequest latest() { return PullRequest{}; }
PullRequest lockstep(uint64_t f, uint32_t waitMs) {
  PullRequest r;
  r.lockstep = true;
  r.wanted = f;
  r.waitMs = waitMs;
  return r;
}

TEST(Transport, PullsTakeTheLatestAndLockstepWaitsForItsFrame) {
  CameraEndpoint node("tcp://127.0.0.1:*");
  CameraPuller server = pullerFor(node.endpoint());
  auto p = server.pull({latest()}, 2s, 2s);
  EXPECT_EQ(p[0].outcome, PullOutcome::NoFrame);
  node.publish(0, frameBytes(0));
  node.publish(1, frameBytes(1));
  p = server.pull({latest()}, 2s);
  ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
  EXPECT_EQ(p[0].header.sequence, 1u);
  // Lockstep: a frame still in the ring, then one the node makes while the pull waits.
  p = server.pull({lockstep(0, 2000)}, 2s);
  ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
  EXPECT_EQ(p[0].header.sequence, 0u);
  std::thread maker([&] {
    EXPECT_TRUE(node.waitForDemand(2, 2000ms));
    node.publish(2, frameBytes(2));
  });
  p = server.pull({lockstep(2, 2000)}, 2s);
  maker.join();
  ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
  EXPECT_EQ(p[0].header.sequence, 2u);
  // A node that abstains at a frame says so.
  node.publish(3, nullptr);
  p = server.pull({lockstep(3, 2000)}, 2s);
  EXPECT_EQ(p[0].outcome, PullOutcome::NoFrame);
}

TEST(Transport, ASlowNodeMissesTheDeadlineAndItsLateAnswerIsDropped) {
  CameraEndpoint node("tcp://127.0.0.1:*");
  CameraPuller server = pullerFor(node.endpoint());
  node.publish(0, frameBytes(0));
  // The node holds the request for frame 1 up to 500 ms; the server gives up after 50.
  auto p = server.pull({lockstep(1, 500)}, 50ms, 2s);
  EXPECT_EQ(p[0].outcome, PullOutcome::Timeout);
  node.publish(1, frameBytes(1));
  // The held request is answered now, too late: the next pull takes its own answer only.
  p = server.pull({lockstep(1, 500)}, 2s);
  ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
  EXPECT_EQ(p[0].header.sequence, 1u);
  EXPECT_EQ(server.stats().late, 1u);
}

TEST(Transport, ADeadNodeIsFoundAtOnceAndAServerRestartIsServed) {
  std::string endpoint;
  std::unique_ptr<CameraPuller> server;
  {
    CameraEndpoint node("tcp://127.0.0.1:*");
    endpoint = node.endpoint();
    server = newPuller(endpoint);
    node.publish(5, frameBytes(5));
    ASSERT_EQ(server->pull({latest()}, 2s, 2s)[0].outcome, PullOutcome::Frame);
    // The server goes and a new one comes: the node serves it.
    server = newPuller(endpoint);
    auto p = server->pull({latest()}, 2s, 2s);
    ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
    EXPECT_EQ(p[0].header.sequence, 5u);
  }
  // The node is gone: once the connection has dropped, pulls fail at once. How long until the
  // server knows (300 ms on an idle machine is the stated bound; a loaded CI machine gets 1 s).
  const auto gone = std::chrono::steady_clock::now();
  std::vector<CameraPull> p;
  do {
    p = server->pull({latest()}, 20ms);
  } while (p[0].outcome != PullOutcome::Unreachable && std::chrono::steady_clock::now() - gone < 2s);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - gone).count();
  EXPECT_EQ(p[0].outcome, PullOutcome::Unreachable);
  EXPECT_LT(ms, 1000.0);
  std::printf("dead node found after %.1f ms\n", ms);
  const auto t = std::chrono::steady_clock::now();
  EXPECT_EQ(server->pull({latest()}, 2s)[0].outcome, PullOutcome::Unreachable);
  const double secondMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  EXPECT_LT(secondMs, 50.0);
  // It comes back on the same endpoint and is served again.
  CameraEndpoint again(endpoint);
  again.publish(6, frameBytes(6));
  p = server->pull({latest()}, 2s, 2s);
  ASSERT_EQ(p[0].outcome, PullOutcome::Frame);
  EXPECT_EQ(p[0].header.sequence, 6u);
}

TEST(Transport, GarbageWrongVersionsAndWrongCalibrationsAreRejectedAndCounted) {
  // A misbehaving node: a raw ROUTER that answers each pull with the next reply of a list.
  zmq::context_t ctx;
  zmq::socket_t fake(ctx, zmq::socket_type::router);
  fake.bind("tcp://127.0.0.1:*");
  const std::string endpoint = fake.get(zmq::sockopt::last_endpoint);
  CameraPuller server = pullerFor(endpoint);
  const std::vector<uint8_t> good = *frameBytes(1);
  std::vector<uint8_t> wrongVersion = good;
  wrongVersion[4] = 2;
  const std::vector<uint8_t> truncated(good.begin(), good.begin() + long(good.size() / 2));
  const std::vector<uint8_t> otherCalibration = *frameBytes(1, 8);
  std::vector<std::vector<std::vector<uint8_t>>> replies = {
      {{'x', 'y', 'z'}},
      {{}, good},  // header missing
      {{}, truncated},
      {{}, wrongVersion},
      {{}, otherCalibration},
      {{}, good},
  };
  std::thread node([&] {
    for (auto& r : replies) {
      std::vector<zmq::message_t> parts;
      if (!zmq::recv_multipart(fake, std::back_inserter(parts))) return;
      const auto q = decodePullRequest({static_cast<const uint8_t*>(parts[1].data()), parts[1].size()});
      fake.send(parts[0], zmq::send_flags::sndmore);
      for (size_t i = 0; i < r.size(); ++i) {
        std::vector<uint8_t> part = r[i];
        if (part.empty() && r.size() > 1 && i == 0) part = encodeReplyHeader({ReplyStatus::Frame, q ? q->id : 0});
        if (&r == &replies[1]) part = i == 0 ? good : part;
        fake.send(zmq::buffer(part), i + 1 < r.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
      }
    }
  });
  std::vector<PullOutcome> got;
  std::vector<CameraMessage> messages;
  for (size_t i = 0; i < replies.size(); ++i) {
    // The header is checked on arrival, the rest when the server decodes it.
    std::vector<CameraPull> p = server.pull({latest()}, 2s, 2s);
    server.decode(p, messages, 2);
    got.push_back(p[0].outcome);
  }
  node.join();
  EXPECT_EQ(got[0], PullOutcome::Rejected);
  EXPECT_EQ(got[1], PullOutcome::Rejected);
  EXPECT_EQ(got[2], PullOutcome::Rejected);
  EXPECT_EQ(got[3], PullOutcome::Rejected);
  EXPECT_EQ(got[4], PullOutcome::Rejected);
  EXPECT_EQ(got[5], PullOutcome::Frame);
  EXPECT_EQ(messages[0].sequence, 1u);
  EXPECT_EQ(server.stats().rejected, 5u);
}

TEST(Transport, TheJointStateFeedInterpolatesToTheCaptureTimeAndNeverGuesses) {
  JointStatePublisher controller("tcp://127.0.0.1:*");
  JointStateSubscriber node(controller.endpoint());
  // PUB/SUB drops what is sent before the subscription is in place: send until one arrives.
  for (int i = 0; i < 200 && node.received() == 0; ++i) {
    controller.publish({0.0, {0.0, 1.0}});
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_GT(node.received(), 0u);
  controller.publish({0.01, {0.1, 1.0}});
  controller.publish({0.02, {0.3, 0.5}});
  const auto q = node.at(0.015, 1000ms);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR((*q)[0], 0.2, 1e-12);
  EXPECT_NEAR((*q)[1], 0.75, 1e-12);
  EXPECT_EQ(node.at(0.02, 100ms).value(), (std::vector<double>{0.3, 0.5}));
  // Later than anything sent: no pose, however long the wait.
  EXPECT_FALSE(node.at(0.5, 50ms).has_value());
  // Garbage and samples out of time order are dropped.
  const std::vector<uint8_t> bad = {'H', 'G', 'J', 'S', 1, 0};
  EXPECT_FALSE(decodeJointSample(bad.data(), bad.size()).has_value());
  controller.publish({0.005, {9.0, 9.0}});
  controller.publish({0.03, {0.5, 0.5}});
  EXPECT_TRUE(node.at(0.03, 1000ms).has_value());
  EXPECT_NEAR(node.at(0.025, 10ms).value()[0], 0.4, 1e-12);
  EXPECT_EQ(node.rejected(), 1u);
}

TEST(Transport, AnEndpointInUseIsBadInput) {
  CameraEndpoint node("tcp://127.0.0.1:*");
  EXPECT_THROW(CameraEndpoint second(node.endpoint()), InputError);
  EXPECT_THROW(CameraEndpoint bad("nonsense://x"), InputError);
}

}  // namespace
}  // namespace hg

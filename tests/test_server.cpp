// Server::step as a library object, linked against the server library alone (no OpenCV, no
// Embree: the cli test server.link_line checks this program's libraries). A synthetic rig: six
// cameras around a cell, the default arm moving, two spheres as people. On every backend the
// snapshots equal the CPU backend's word for word, a frame is one submission, a snapshot held
// by a reader stays as it was, a camera that comes back is handled, and a pool that overflows
// grows and gives the same tree.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>

#include "backends/backends.h"
#include "engine/error.h"
#include "host/server/server.h"
#include "test_support.h"

namespace hg {
namespace {

// Forwards to a device and counts what makes the host wait: submissions and the synchronous
// transfers outside them.
class CountingDevice final : public Device {
 public:
  explicit CountingDevice(Device& inner) : inner_(inner) {}
  const DeviceInfo& info() const override { return inner_.info(); }
  BufferPtr createBuffer(const BufferDesc& d) override { return inner_.createBuffer(d); }
  void upload(Buffer& b, size_t o, const void* d, size_t n) override {
    ++transfers;
    inner_.upload(b, o, d, n);
  }
  void download(Buffer& b, size_t o, void* d, size_t n) override {
    ++transfers;
    inner_.download(b, o, d, n);
  }
  const Kernel& kernel(std::string_view name) override { return inner_.kernel(name); }
  std::unique_ptr<CommandList> createCommandList() override { return inner_.createCommandList(); }
  SubmitTicket submit(CommandList& list) override {
    ++submits;
    return inner_.submit(list);
  }
  void wait(SubmitTicket t) override { inner_.wait(t); }
  void submitAndWait(CommandList& list) override {
    ++submits;
    inner_.submitAndWait(list);
  }
  bool nativeIndirectDispatch() const override { return inner_.nativeIndirectDispatch(); }
  bool hostMemory() const override { return inner_.hostMemory(); }
  std::vector<std::string> debugMessages() const override { return inner_.debugMessages(); }
  uint64_t submits = 0, transfers = 0;

 private:
  Device& inner_;
};

Workcell rig(uint32_t width, uint32_t height, uint32_t depth) {
  Workcell w;
  w.cell = {{-2, -2, 0}, {2, 2, 2.5}};
  for (uint32_t i = 0; i < 6; ++i) {
    const double a = 2 * M_PI * (i + 0.25) / 6;
    Camera c = Camera::lookAt({3.2 * std::cos(a), 3.2 * std::sin(a), 2.2 + 0.3 * (i % 2)}, {0, 0, 0.9}, {0, 0, 1},
                              width, height, 65);
    c.name = "cam" + std::to_string(i);
    w.cameras.push_back(c);
  }
  w.robot = defaultArm();
  w.depth = depth;
  return w;
}

std::vector<double> pose(uint32_t frame) {
  std::vector<double> q(6, 0.0);
  q[0] = 0.15 * frame;
  q[1] = -0.4 + 0.05 * frame;
  q[2] = 0.6;
  return q;
}

// Two spheres (people) moving through the cell, as pixel masks grown by a pixel.
struct Frames {
  explicit Frames(const Workcell& w) : w_(w), pyr_(w.cameras.size()) {}
  FrameInputs next(uint32_t f, uint32_t absent = ~0u) {
    FrameInputs in;
    for (uint32_t c = 0; c < w_.cameras.size(); ++c) {
      const Camera& cam = w_.cameras[c];
      std::vector<uint8_t> m(size_t(cam.width) * cam.height, 0);
      const Eigen::Vector3d centres[] = {{0.8 - 0.1 * f, 0.6, 0.9}, {-0.9, -0.7 + 0.08 * f, 1.2}};
      for (const auto& p : centres) {
        Eigen::Vector2d px;
        if (!cam.project(p, px)) continue;
        const double r = 0.3 * cam.fx / cam.toCamera(p).z() + 1.5;
        for (uint32_t y = 0; y < cam.height; ++y)
          for (uint32_t x = 0; x < cam.width; ++x)
            if ((Eigen::Vector2d(x, y) - px).norm() < r) m[size_t(y) * cam.width + x] = 255;
      }
      const QuadtreeLayout layout(cam.width, cam.height);
      const bool prev = !pyr_[c].words().empty();
      pyr_[c] = QuadtreePyramid(layout, quadtreeReference(layout, m.data(), prev ? pyr_[c].words().data() : nullptr));
      in.cameras.push_back({c == absent ? nullptr : &pyr_[c], 0.1 * f, pose(f)});
    }
    return in;
  }
  const Workcell& w_;
  std::vector<QuadtreePyramid> pyr_;
};

// The snapshots of frames 0..n-1 (camera 2 absent on frame 3).
std::vector<std::shared_ptr<const Reconstruction>> run(Device& dev, const Workcell& w, uint32_t n) {
  Server server(dev, w);
  Frames frames(w);
  std::vector<std::shared_ptr<const Reconstruction>> out;
  for (uint32_t f = 0; f < n; ++f) out.push_back(server.step(frames.next(f, f == 3 ? 2u : ~0u)));
  return out;
}

class ServerTest : public test::BackendTest {};

TEST_P(ServerTest, SnapshotsEqualTheCpuBackendsWordForWord) {
  const Workcell w = rig(160, 120, 6);
  auto cpu = createDevice(BackendKind::Cpu);
  const auto want = run(*cpu, w, 6);
  const auto got = run(device(), w, 6);
  for (size_t f = 0; f < want.size(); ++f) {
    const auto a = got[f]->octree().words(), b = want[f]->octree().words();
    ASSERT_EQ(a.size(), b.size()) << "frame " << f;
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "frame " << f << " word " << i;
  }
  EXPECT_GT(want.back()->stats().occupiedLeaves, 100u) << "the spheres and the arm are reconstructed";
  EXPECT_GT(want.back()->stats().kept, 0u) << "later frames are incremental";
}

TEST_P(ServerTest, AFrameIsOneSubmission) {
  const Workcell w = rig(160, 120, 6);
  CountingDevice dev(device());
  Server server(dev, w);
  Frames frames(w);
  server.step(frames.next(0));
  server.step(frames.next(1));  // the first frames read back more of a tree that grows
  for (uint32_t f = 2; f < 6; ++f) {
    const uint64_t s0 = dev.submits, t0 = dev.transfers;
    const auto rec = server.step(frames.next(f));
    EXPECT_EQ(dev.submits - s0, 1u) << "frame " << f;
    EXPECT_EQ(dev.transfers - t0, 0u) << "frame " << f;
    EXPECT_EQ(rec->timings().submits, 1u);
    EXPECT_EQ(rec->timings().indirectReadbacks, device().nativeIndirectDispatch() ? 0u : 13u);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ServerTest, HG_ALL_BACKENDS);

TEST(Server, ASnapshotStaysAsItWasWhileLaterFramesRun) {
  auto dev = createDevice(BackendKind::Cpu);
  const Workcell w = rig(96, 72, 6);
  Server server(*dev, w);
  Frames frames(w);
  const auto first = server.step(frames.next(0));
  const std::vector<uint32_t> copy(first->octree().words().begin(), first->octree().words().end());
  for (uint32_t f = 1; f < 6; ++f) server.step(frames.next(f));
  ASSERT_EQ(first->octree().words().size(), copy.size());
  EXPECT_TRUE(std::equal(copy.begin(), copy.end(), first->octree().words().begin()));
  EXPECT_EQ(first->frame(), 0u);
}

TEST(Server, APoolThatOverflowsGrowsAndGivesTheSameTree) {
  auto dev = createDevice(BackendKind::Cpu);
  const Workcell w = rig(160, 120, 7);
  const auto want = run(*dev, w, 5);
  // The same frames through a pool that starts at 64 nodes: a frame that overflows it runs
  // again in a pool twice as large, and later ones grow it before they start.
  Workcell tiny = w;
  tiny.octreeNodes = 64;
  const auto got = run(*dev, tiny, 5);
  uint32_t resubmitted = 0;
  for (size_t f = 0; f < want.size(); ++f) {
    const auto a = got[f]->octree().words(), b = want[f]->octree().words();
    // The pools' layouts differ (blocks numbered as they were taken); the trees do not.
    EXPECT_EQ(octreePreorder(a), octreePreorder(b)) << "frame " << f;
    EXPECT_EQ(got[f]->stats().leaves, want[f]->stats().leaves);
    resubmitted += got[f]->timings().submits > 1;
  }
  EXPECT_GT(resubmitted, 0u) << "the tiny pool never overflowed: a vacuous test";
}

TEST(Server, WithoutARobotThereAreNoRobotPasses) {
  auto dev = createDevice(BackendKind::Cpu);
  Workcell w = rig(64, 48, 5);
  w.robot = RobotModel{};
  Server server(*dev, w);
  Frames frames(w);
  FrameInputs in = frames.next(0);
  for (auto& c : in.cameras) c.q.clear();  // no robot: no pose needed
  const auto rec = server.step(in);
  EXPECT_EQ(rec->timings().robotDeviceMs, 0.0);
  for (const auto& name : server.graph().executionOrder()) EXPECT_EQ(name.find(".robot"), std::string::npos) << name;
}

// The frame-time budget's arithmetic on made-up frames (no clock involved): no budget before a
// cost is known or while frames fit the target; a first budget from the cost per node, then one
// that follows the frames' times (at most halved or doubled a frame); lifted again once a frame
// fits without its help.
TEST(FrameBudget, SizesTheNodeBudgetFromWhatFramesCost) {
  FrameBudget b(20.0);
  EXPECT_EQ(b.nodes(), 0u);
  b.observe(10.0, 1'000'000, false);  // 10 ns a node, inside the target
  EXPECT_EQ(b.nodes(), 0u);
  b.observe(60.0, 6'000'000, false);  // a flood: 60 ms
  // 20 ms at 10 ns a node is 2 M checks, over the assumed overshoot.
  EXPECT_NEAR(double(b.nodes()), 2e6 / FrameBudget::kFirstOvershoot, 1e3);
  const uint32_t first = b.nodes();
  b.observe(40.0, 8 * uint64_t(first), true);  // twice the target: halved
  EXPECT_EQ(b.nodes(), first / 2);
  b.observe(25.0, 3 * uint64_t(first / 2), true);  // a little over: 0.9 x 20 / 25 of it
  EXPECT_NEAR(double(b.nodes()), double(first / 2) * 0.72, 2.0);
  const uint32_t shrunk = b.nodes();
  b.observe(17.0, shrunk, true);  // inside, but not by much: kept
  EXPECT_EQ(b.nodes(), shrunk);
  b.observe(4.0, shrunk, true);  // far inside: grown, at most doubled
  EXPECT_EQ(b.nodes(), 2 * shrunk);
  // A tiny target never budgets below the floor.
  FrameBudget tiny(1e-6);
  tiny.observe(10.0, 1'000'000, false);
  EXPECT_EQ(tiny.nodes(), FrameBudget::kMinNodes);
  // Fitting the target without a budget's help lifts it.
  b.observe(5.0, 500'000, false);
  EXPECT_EQ(b.nodes(), 0u);
}

}  // namespace
}  // namespace hg

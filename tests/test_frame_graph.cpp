// The frame graph's compile step (culling, ordering, lifetimes, aliasing, barriers), its
// rejections, immediate mode, and execution on a real device.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/error.h"
#include "engine/frame_graph.h"
#include "kernels/util/util_params.h"
#include "tests/test_support.h"

namespace hg {
namespace {

Device& cpu() { return *test::sharedDevice(BackendKind::Cpu); }

// A pass that touches its declared resources as a kernel binding would, without a kernel.
void touchAll(PassContext&) {}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(FrameGraphCompile, CullsPassesWhoseOutputsNobodyReads) {
  FrameGraph g(cpu());
  auto a = g.createTransient("a", 64);
  auto unused = g.createTransient("unused", 64);
  auto out = g.createPersistent("out", 64);
  g.addPass("produce a", [&](PassBuilder& b) { a = b.write(a); }, touchAll);
  g.addPass("dead end", [&](PassBuilder& b) { unused = b.write(unused); }, touchAll);
  g.addPass("consume a", [&](PassBuilder& b) { b.read(a); out = b.write(out); }, touchAll);
  g.addPass("host effect", [&](PassBuilder& b) { b.sideEffect(); }, touchAll);
  g.compile();
  EXPECT_EQ(g.culledPasses(), std::vector<std::string>{"dead end"});
  EXPECT_EQ(g.executionOrder(),
            (std::vector<std::string>{"produce a", "consume a", "host effect"}));
  EXPECT_EQ(g.lifetime(unused), std::make_pair(-1, -1));
}

TEST(FrameGraphCompile, OrdersByDependencyNotByInsertion) {
  FrameGraph g(cpu());
  auto x = g.createTransient("x", 16);
  auto y = g.createTransient("y", 16);
  auto out = g.createPersistent("out", 16);
  const ResourceHandle x1{x.id, 1}, y1{y.id, 1};  // versions produced by passes added later
  g.addPass("last", [&](PassBuilder& b) { b.read(y1); out = b.write(out); }, touchAll);
  g.addPass("middle", [&](PassBuilder& b) { b.read(x1); b.write(y); }, touchAll);
  g.addPass("first", [&](PassBuilder& b) { b.write(x); }, touchAll);
  g.compile();
  EXPECT_EQ(g.executionOrder(), (std::vector<std::string>{"first", "middle", "last"}));
}

TEST(FrameGraphCompile, ReplacingAVersionWaitsForItsReaders) {
  FrameGraph g(cpu());
  auto x = g.createPersistent("x", 16);
  auto out = g.createPersistent("out", 16);
  // "overwrite" is added first but must run after "read old", which reads the version it replaces.
  g.addPass("overwrite", [&](PassBuilder& b) { b.write(x); }, touchAll);
  g.addPass("read old", [&](PassBuilder& b) { b.read(x); out = b.write(out); }, touchAll);
  g.compile();
  EXPECT_EQ(g.executionOrder(), (std::vector<std::string>{"read old", "overwrite"}));
}

TEST(FrameGraphCompile, LifetimesAndAliasingOfTransients) {
  FrameGraph g(cpu());
  auto a = g.createTransient("a", 1024);
  auto b = g.createTransient("b", 1024);
  auto c = g.createTransient("c", 512);
  auto out = g.createPersistent("out", 16);
  g.addPass("p0", [&](PassBuilder& p) { a = p.write(a); }, touchAll);
  g.addPass("p1", [&](PassBuilder& p) { p.read(a); b = p.write(b); }, touchAll);
  g.addPass("p2", [&](PassBuilder& p) { p.read(b); c = p.write(c); }, touchAll);
  g.addPass("p3", [&](PassBuilder& p) { p.read(c); out = p.write(out); }, touchAll);
  g.compile();
  EXPECT_EQ(g.lifetime(a), std::make_pair(0, 1));
  EXPECT_EQ(g.lifetime(b), std::make_pair(1, 2));
  EXPECT_EQ(g.lifetime(c), std::make_pair(2, 3));
  EXPECT_NE(g.physicalIndex(a), g.physicalIndex(b));  // both alive in p1
  EXPECT_NE(g.physicalIndex(b), g.physicalIndex(c));  // both alive in p2
  EXPECT_EQ(g.physicalIndex(a), g.physicalIndex(c));  // a is dead before c is born
  EXPECT_EQ(g.physicalBufferCount(), 2u);
}

TEST(FrameGraphCompile, DerivesOnlyTheNeededBarriers) {
  FrameGraph g(cpu());
  auto x = g.createTransient("x", 64);
  auto y = g.createTransient("y", 64);
  auto args = g.createTransient("args", 16);
  auto out = g.createPersistent("out", 64);
  g.addPass("write x", [&](PassBuilder& b) { x = b.write(x); }, touchAll);
  g.addPass("write y", [&](PassBuilder& b) { y = b.write(y); }, touchAll);
  g.addPass("read x", [&](PassBuilder& b) { b.read(x); b.read(y); args = b.write(args); }, touchAll);
  g.addPass("read x again", [&](PassBuilder& b) { b.read(x); }, touchAll);
  g.addPass("indirect", [&](PassBuilder& b) {
    b.read(args, AccessIndirectRead);
    b.read(x);
    x = b.readWrite(x);
    out = b.write(out);
  }, touchAll);
  g.compile();
  std::vector<std::string> got;
  for (const auto& bar : g.barriers())
    got.push_back(bar.pass + ": " + bar.resource + " " + accessString(bar.src) + " -> " +
                  accessString(bar.dst));
  // "read x again" needs none: x was already made visible to shader reads. "write y" needs
  // none: nothing touched y before. The RMW of x waits for the earlier reads (WAR).
  EXPECT_EQ(sorted(got), sorted({
                             "read x: x shader-write -> shader-read",
                             "read x: y shader-write -> shader-read",
                             "indirect: args shader-write -> indirect-read",
                             "indirect: x shader-read -> shader-read|shader-write",
                         }));
}

TEST(FrameGraphCompile, AliasedBuffersGetBarriersAcrossOccupants) {
  FrameGraph g(cpu());
  auto a = g.createTransient("a", 256);
  auto b = g.createTransient("b", 256);
  auto out = g.createPersistent("out", 16);
  g.addPass("p0", [&](PassBuilder& p) { a = p.write(a); }, touchAll);
  g.addPass("p1", [&](PassBuilder& p) { p.read(a); out = p.write(out); }, touchAll);
  g.addPass("p2", [&](PassBuilder& p) { b = p.write(b); }, touchAll);
  g.addPass("p3", [&](PassBuilder& p) { p.read(b); p.sideEffect(); }, touchAll);
  g.compile();
  ASSERT_EQ(g.physicalIndex(a), g.physicalIndex(b));
  bool warOnAlias = false;
  for (const auto& bar : g.barriers())
    if (bar.pass == "p2" && bar.resource == "b" && bar.src == AccessShaderRead) warOnAlias = true;
  EXPECT_TRUE(warOnAlias) << "b reuses a's memory and must wait for p1's read of a";
}

TEST(FrameGraphCompile, RejectsCyclesNamingThePasses) {
  FrameGraph g(cpu());
  auto x = g.createTransient("x", 16);
  auto y = g.createTransient("y", 16);
  const ResourceHandle y1{y.id, 1};
  g.addPass("A", [&](PassBuilder& b) { b.read(y1); b.write(x); b.sideEffect(); }, touchAll);
  g.addPass("B", [&](PassBuilder& b) { b.read(ResourceHandle{x.id, 1}); b.write(y); }, touchAll);
  try {
    g.compile();
    FAIL() << "cycle accepted";
  } catch (const GraphError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cycle"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'A'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'B'"), std::string::npos) << msg;
  }
}

TEST(FrameGraphCompile, RejectsReadsOfNeverWrittenResources) {
  {
    FrameGraph g(cpu());
    auto x = g.createTransient("never written", 16);
    g.addPass("reader", [&](PassBuilder& b) { b.read(x); b.sideEffect(); }, touchAll);
    try {
      g.compile();
      FAIL();
    } catch (const GraphError& e) {
      EXPECT_NE(std::string(e.what()).find("'reader' reads 'never written'"), std::string::npos)
          << e.what();
    }
  }
  {
    FrameGraph g(cpu());
    auto x = g.createTransient("x", 16);
    g.addPass("reader", [&](PassBuilder& b) { b.read(ResourceHandle{x.id, 3}); b.sideEffect(); },
              touchAll);
    EXPECT_THROW(g.compile(), GraphError);
  }
  {
    FrameGraph g(cpu());
    auto h = g.createHistory("h", 16);
    g.addPass("reader", [&](PassBuilder& b) { b.read(h); b.sideEffect(); }, touchAll);
    EXPECT_THROW(g.compile(), GraphError) << "current history must be written before read";
  }
}

TEST(FrameGraphCompile, RejectsConflictingAndReadOnlyWrites) {
  FrameGraph g(cpu());
  auto x = g.createTransient("x", 16);
  auto h = g.createHistory("h", 16);
  g.addPass("w1", [&](PassBuilder& b) { b.write(x); }, touchAll);
  EXPECT_THROW(g.addPass("w2", [&](PassBuilder& b) { b.write(x); }, touchAll), GraphError);
  EXPECT_THROW(g.addPass("wp", [&](PassBuilder& b) { b.write(g.previous(h)); }, touchAll),
               GraphError);
  EXPECT_THROW(g.addPass("w1", [](PassBuilder&) {}, touchAll), GraphError) << "duplicate name";
}

TEST(FrameGraphExecute, RejectsUndeclaredAccessNamingPassAndResource) {
  FrameGraph g(cpu());
  auto x = g.createPersistent("x", 4096);
  auto secret = g.createPersistent("secret", 4096);
  g.addPass("sneaky",
            [&](PassBuilder& b) {
              x = b.write(x);
              b.kernel("util.iota");
            },
            [&, x](PassContext& ctx) {
              UtilIotaParams p{1024, 1, 0, 0};
              ctx.dispatch("util.iota", {16, 1, 1}, {secret}, p);
            });
  g.compile();
  try {
    g.execute();
    FAIL();
  } catch (const GraphError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'sneaky'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'secret'"), std::string::npos) << msg;
  }
}

TEST(FrameGraphExecute, RejectsUndeclaredKernelsAndWrongDirections) {
  FrameGraph g(cpu());
  auto x = g.createPersistent("x", 64);
  g.addPass("read only", [&](PassBuilder& b) { b.read(x); b.sideEffect(); },
            [x](PassContext& ctx) { ctx.fill(x, 0); });
  g.compile();
  EXPECT_THROW(g.execute(), GraphError);
}

// iota -> copy of last frame -> add -> download, with a history resource accumulating across
// frames, on every backend: the derived barriers must order the passes on Vulkan (validation
// on) and on OpenCL's out-of-order queue, where a missing one shows up as a wrong sum.
class FrameGraphOnDevice : public test::BackendTest {
 protected:
  struct Chain {
    std::unique_ptr<FrameGraph> graph;
    std::vector<uint32_t> result;
  };
  static constexpr uint32_t n = 100000;

  Chain build() {
    Chain c{std::make_unique<FrameGraph>(device()), std::vector<uint32_t>(n)};
    FrameGraph& g = *c.graph;
    auto ramp = g.createTransient("ramp", n * 4);
    auto acc = g.createHistory("acc", n * 4);
    g.addPass("ramp",
              [&](PassBuilder& b) { ramp = b.write(ramp); b.kernel("util.iota"); },
              [ramp](PassContext& ctx) {
                ctx.dispatch("util.iota", {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, {ramp},
                             UtilIotaParams{n, 1, 0, 0});
              });
    const auto prev = g.previous(acc);
    ResourceHandle accNew = acc;
    g.addPass("carry",
              [&](PassBuilder& b) {
                b.read(prev, AccessTransferRead);
                accNew = b.write(acc, AccessTransferWrite);
              },
              [prev, acc](PassContext& ctx) { ctx.copy(prev, acc, n * 4); });
    ResourceHandle accSum = accNew;
    g.addPass("accumulate",
              [&](PassBuilder& b) {
                b.read(ramp);
                accSum = b.readWrite(accNew);
                b.kernel("util.add");
              },
              [ramp, accNew](PassContext& ctx) {
                ctx.dispatch("util.add", {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, {ramp, accNew},
                             UtilCountParams{n, 0, 0, 0});
              });
    uint32_t* out = c.result.data();
    g.addPass("download",
              [&](PassBuilder& b) {
                b.read(accSum, AccessTransferRead);
                b.sideEffect();
              },
              [accSum, out](PassContext& ctx) { ctx.download(accSum, out, n * 4); });
    g.compile();
    return c;
  }
};

TEST_P(FrameGraphOnDevice, HistoryAccumulatesAcrossFramesWithTimings) {
  Chain c = build();
  for (uint32_t frame = 1; frame <= 4; ++frame) {
    c.graph->execute();
    for (uint32_t i = 0; i < n; i += 37) ASSERT_EQ(c.result[i], frame * i) << "frame " << frame;
  }
  ASSERT_EQ(c.graph->passTimings().size(), 4u);
  EXPECT_EQ(c.graph->passTimings()[0].name, "ramp");
  for (const auto& t : c.graph->passTimings()) EXPECT_GE(t.gpuNs, 0.0);
  EXPECT_EQ(c.graph->frameIndex(), 4u);
}

TEST_P(FrameGraphOnDevice, AsynchronousFramesGiveTheSameResults) {
  Chain c = build();
  for (uint32_t frame = 1; frame <= 3; ++frame) {
    c.graph->submit();  // waits for the previous frame first, then returns at once
    c.graph->waitIdle();
    for (uint32_t i = 0; i < n; i += 101) ASSERT_EQ(c.result[i], frame * i) << "frame " << frame;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, FrameGraphOnDevice, HG_ALL_BACKENDS);

TEST(FrameGraphImmediate, RunsPassesAsAddedAndChecksDeclaredWrites) {
  const uint32_t n = 256;
  FrameGraph g(cpu(), GraphMode::Immediate);
  auto x = g.createPersistent("x", n * 4, BufferUsage::HostVisible);
  g.addPass("fill",
            [&](PassBuilder& b) { x = b.write(x); b.kernel("util.iota"); },
            [x](PassContext& ctx) {
              ctx.dispatch("util.iota", {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, {x},
                           UtilIotaParams{n, 2, 5, 0});
            });
  // Already executed: the buffer holds the result before any compile/execute.
  std::vector<uint32_t> v(n);
  g.device().download(g.persistentBuffer(x), 0, v.data(), n * 4);
  EXPECT_EQ(v[10], 25u);
  auto y = g.createTransient("y", 16);
  EXPECT_THROW(g.addPass("lazy", [&](PassBuilder& b) { b.write(y); }, touchAll), GraphError)
      << "a declared write that never happened";
  auto z = g.createTransient("z", 16);
  EXPECT_THROW(g.addPass("early reader", [&](PassBuilder& b) { b.read(z); }, touchAll), GraphError);
}

TEST(FrameGraphDump, GraphvizNamesPassesResourcesAndBarriers) {
  FrameGraph g(cpu());
  auto a = g.createTransient("alpha", 64);
  auto out = g.createPersistent("omega", 64);
  g.addPass("make", [&](PassBuilder& b) { a = b.write(a); }, touchAll);
  g.addPass("use", [&](PassBuilder& b) { b.read(a); out = b.write(out); }, touchAll);
  g.addPass("orphan", [&](PassBuilder& b) { b.write(g.createTransient("junk", 4)); }, touchAll);
  g.compile();
  const std::string dot = g.graphviz();
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  for (const char* s : {"make", "use", "alpha v1", "omega v1", "(culled)", "barrier shader-write -> shader-read"})
    EXPECT_NE(dot.find(s), std::string::npos) << s << "\n" << dot;
}

}  // namespace
}  // namespace hg

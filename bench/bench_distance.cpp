// Distance queries (host/distance) on the default cell at 1920x1080: the depth-9 octree of frame
// 79 (the worker reaching over the table) from ground-truth silhouettes grown by a pixel, the
// arm's self-filter at that frame's pose, and the 48 B-Rep faces. Per pose on one thread: the
// robot hierarchy's rebuild, the exact distance, the distance with the speed heuristic's cut-off
// (0.5 m), the collision test, and brute force over all leaf pairs as the baseline a user would
// write first; the B-Reps alone with either split rule. Poses: random within the joint limits,
// kept only where the distance is positive (the target's condition), cycled.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "bench/bench_devices.h"
#include "host/common/mask_ops.h"
#include "host/distance/distance_batch.h"
#include "host/distance/distance_kernel_scene.h"
#include "host/distance/distance_query.h"
#include "host/distance/fcl_peer.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octree_update.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

struct DistanceRig {
  Scene scene = defaultScene();
  std::vector<PolygonMesh> obstacles;
  std::unique_ptr<Device> device;
  std::unique_ptr<OctreeUpdate> octree;
  std::shared_ptr<const OctreeObstacles> obstacleTree;
  std::shared_ptr<const BrepHierarchy> breps, brepsSah;
  std::vector<std::vector<double>> poses;  // d > 0

  DistanceRig() {
    const uint32_t frame = 79;
    for (const auto& o : scene.statics) obstacles.push_back(o.mesh);
    auto statics = std::make_shared<const StaticOcclusion>(StaticOcclusion::build(scene.cameras, obstacles, scene.cell, 8));
    WorkcellRenderer r(scene);
    r.setFrame(frame);
    std::vector<QuadtreePyramid> sil, robot;
    std::vector<std::vector<uint8_t>> robotMasks;
    for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
      const CameraImage img = r.render(c);
      const QuadtreeLayout layout(img.rgb.width, img.rgb.height);
      const auto person = growMask(img.person, img.rgb.width, img.rgb.height);
      robotMasks.push_back(growMask(img.robot, img.rgb.width, img.rgb.height));
      sil.emplace_back(layout, quadtreeReference(layout, person.data(), nullptr));
      robot.emplace_back(layout, quadtreeReference(layout, robotMasks.back().data(), nullptr));
    }
    device = createDevice(BackendKind::Cpu, {});
    octree = std::make_unique<OctreeUpdate>(*device, scene.cameras, scene.cell, 9, statics.get());
    std::vector<OctreeCameraInput> in;
    for (size_t c = 0; c < scene.cameras.size(); ++c) in.push_back({&sil[c], &robot[c]});
    octree->update(in);
    SelfFilter filter;
    filter.robot = &scene.robot;
    filter.q = scene.jointsAt(frame);
    filter.cameras = scene.cameras;
    filter.masks = robotMasks;
    obstacleTree = std::make_shared<const OctreeObstacles>(octree->view(), filter);
    breps = std::make_shared<const BrepHierarchy>(obstacles, SplitRule::MinOverlap);
    brepsSah = std::make_shared<const BrepHierarchy>(obstacles, SplitRule::Sah);
    DistanceQuery q(scene.robot, obstacleTree, breps);
    std::mt19937_64 rng(1);
    for (int tries = 0; poses.size() < 200 && tries < 20000; ++tries) {
      std::vector<double> p;
      for (const DhJoint& j : scene.robot.joints) p.push_back(std::uniform_real_distribution<double>(j.qMin, j.qMax)(rng));
      if (q.distance(p).distance > 0) poses.push_back(std::move(p));
    }
  }
};

const DistanceRig& rig() {
  static const DistanceRig r;
  return r;
}

void counters(benchmark::State& state, const DistanceRig& r, const TraversalCounts& c, uint64_t queries) {
  state.counters["poses"] = double(r.poses.size());
  state.counters["octree_leaves"] = double(r.obstacleTree->leafCount());
  state.counters["node_pairs"] = double(c.nodePairs) / double(std::max<uint64_t>(queries, 1));
  state.counters["leaf_pairs"] = double(c.leafPairs) / double(std::max<uint64_t>(queries, 1));
}

void BM_RobotRebuild(benchmark::State& state) {
  const DistanceRig& r = rig();
  RobotHierarchy h(r.scene.robot);
  size_t i = 0;
  for (auto _ : state) {
    h.setPose(r.poses[i++ % r.poses.size()]);
    benchmark::DoNotOptimize(h.tree().nodes.data());
  }
  state.counters["triangles"] = double(h.triangleCount());
}
BENCHMARK(BM_RobotRebuild)->Name("distance/robot_rebuild")->Unit(benchmark::kMicrosecond);

// The memory-copy baseline of the rebuild: the posed triangles' bytes, copied.
void BM_RebuildCopyBaseline(benchmark::State& state) {
  const DistanceRig& r = rig();
  RobotHierarchy h(r.scene.robot);
  h.setPose(r.poses[0]);
  bench::copyBaseline(state, reinterpret_cast<const uint8_t*>(&h.triangle(0)), h.triangleCount() * sizeof(Triangle3));
}
BENCHMARK(BM_RebuildCopyBaseline)->Name("distance/robot_rebuild_copy_baseline")->Unit(benchmark::kMicrosecond);

// mode 0: exact, 1: cut-off 0.5 m, 2: collision (d <= 0), 3: brute force, 4: cut-off 0.5 m within
// 1 mm, 5: exact against the octree alone.
void BM_Distance(benchmark::State& state) {
  const DistanceRig& r = rig();
  const int mode = int(state.range(0));
  DistanceQuery q(r.scene.robot, r.obstacleTree, mode == 5 ? nullptr : r.breps);
  TraversalCounts total;
  uint64_t queries = 0;
  size_t i = 0;
  std::vector<double> us;  // per query, for the median and p99 the target is stated in
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    q.setPose(r.poses[i++ % r.poses.size()]);
    if (mode == 2) {
      benchmark::DoNotOptimize(q.collides(0.0));
    } else {
      const DistanceResult d = mode == 0   ? q.distance()
                               : mode == 1 ? q.distance(0.5)
                               : mode == 4 ? q.distance(0.5, 0.001)
                               : mode == 5 ? q.distance()
                                           : q.bruteForce();
      total.nodePairs += d.counts.nodePairs;
      total.leafPairs += d.counts.leafPairs;
      ++queries;
      benchmark::DoNotOptimize(d.distance);
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  counters(state, r, total, queries);
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}
BENCHMARK(BM_Distance)->Name("distance/exact")->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Distance)->Name("distance/cutoff_0.5m")->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Distance)->Name("distance/cutoff_0.5m_within_1mm")->Arg(4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Distance)->Name("distance/exact_octree_only")->Arg(5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Distance)->Name("distance/collision")->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Distance)->Name("distance/brute_force")->Arg(3)->Iterations(3)->Unit(benchmark::kMillisecond);

// Batches of all 200 poses over the host's threads (the cut-off 0.5 m query): poses per second.
void BM_DistanceBatch(benchmark::State& state) {
  const DistanceRig& r = rig();
  DistanceBatch batch(r.scene.robot, r.obstacleTree, r.breps, unsigned(state.range(0)));
  std::vector<DistanceResult> out;
  for (auto _ : state) {
    batch.run(r.poses, out, 0.5);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["poses_per_s"] = benchmark::Counter(double(r.poses.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceBatch)->Name("distance/batch_cutoff_0.5m/threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// FCL 0.7, the peer (host/distance/fcl_peer.h): the links as OBBRSS meshes against an
// fcl::OcTree of the same obstacle leaves and the B-Rep mesh. Seconds per pose: two iterations.
void BM_FclDistance(benchmark::State& state) {
  const DistanceRig& r = rig();
  const FclPeer fcl(r.scene.robot, r.obstacleTree.get(), r.breps.get(), (r.scene.cell.hi.x() - r.scene.cell.lo.x()) / 512);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(fcl.distance(r.poses[i++ % r.poses.size()]).distance);
  state.counters["voxels"] = double(fcl.voxels());
}
BENCHMARK(BM_FclDistance)->Name("distance/fcl")->Iterations(2)->Unit(benchmark::kMillisecond);

// The static B-Reps alone, split by the paper's minimum-overlap rule (0) or SAH (1).
void BM_StaticDistance(benchmark::State& state) {
  const DistanceRig& r = rig();
  DistanceQuery q(r.scene.robot, nullptr, state.range(0) == 0 ? r.breps : r.brepsSah);
  TraversalCounts total;
  uint64_t queries = 0;
  size_t i = 0;
  for (auto _ : state) {
    const DistanceResult d = q.distance(r.poses[i++ % r.poses.size()]);
    total.nodePairs += d.counts.nodePairs;
    total.leafPairs += d.counts.leafPairs;
    ++queries;
    benchmark::DoNotOptimize(d.distance);
  }
  counters(state, r, total, queries);
}
BENCHMARK(BM_StaticDistance)->Name("distance/breps_min_overlap")->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StaticDistance)->Name("distance/breps_sah")->Arg(1)->Unit(benchmark::kMicrosecond);

// The distance kernel family (kernels/distance/) on a device: the rig's 200 poses repeated to a
// batch of 8192 per dispatch sequence, the cut-off 0.5 m (arg 0) or exact (arg 1), robot leaves
// of range(1) triangles. Poses per second on the host's clock (upload, dispatches, download), and
// how far the results fall below the host's exact query on the same poses.
void BM_DistanceKernel(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  const DistanceRig& r = rig();
  const float cutoff = state.range(0) == 0 ? 0.5f : 1e6f;
  DistanceQuery query(r.scene.robot, r.obstacleTree, r.breps);
  const DistanceKernelScene ks =
      makeDistanceKernelScene(query.robot(), r.obstacleTree.get(), r.breps.get(), uint32_t(state.range(1)));
  std::vector<std::vector<double>> batch;
  for (size_t i = 0; i < 8192; ++i) batch.push_back(r.poses[i % r.poses.size()]);
  const std::vector<float> packed = packPoses(batch);
  DistanceBatchKernel kernel(*dev, ks.scene);
  std::vector<DistanceKernelResult> out;
  kernel.run(packed, cutoff, out);  // pipelines and buffers warm
  for (auto _ : state) {
    kernel.run(packed, cutoff, out);
    benchmark::DoNotOptimize(out.data());
  }
  double worst = 0;
  uint64_t cut = 0, loops = 0, pairs = 0;
  for (size_t i = 0; i < r.poses.size(); ++i) {
    const double exact = query.distance(r.poses[i], cutoff).distance;
    worst = std::max(worst, exact - out[i].distance);
    if (out[i].distance > exact + 1e-9) state.SkipWithError("a kernel distance above the exact one");
    cut += out[i].cutShort();
    loops += out[i].loopsCut();
    pairs += out[i].nodePairs();
  }
  state.counters["poses_per_s"] = benchmark::Counter(double(batch.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["below_exact_max_m"] = worst;
  state.counters["slack_m"] = ks.scene.slack();
  state.counters["cut_short"] = double(cut);  // of the rig's 200 poses: safe, loose
  state.counters["loops_cut"] = double(loops);  // of the 200: the driver ended loops, 0 reported
  state.counters["node_pairs"] = double(pairs) / double(r.poses.size());
}

}  // namespace

void registerDistanceBenchmarks(BackendKind k) {
  const std::string n(backendName(k));
  for (int exact : {0, 1})
    for (int leaf : {1, 4})
      benchmark::RegisterBenchmark(("distance_kernel/" + n + (exact ? "/exact" : "/cutoff_0.5m") + "/leaf" +
                                    std::to_string(leaf) + "/8192_poses")
                                       .c_str(),
                                   BM_DistanceKernel, k)
          ->Args({exact, leaf})
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
}

}  // namespace hg

// The server's octree update against the peer a user would write first: brute-force voxel
// carving (every voxel of a regular grid projected into every camera, multithreaded, plainly),
// at 128^3 and 256^3, and the incremental update against a full re-evaluation per frame. Inputs:
// the default rig at 1920x1080, ground-truth silhouettes grown by a pixel and robot masks, two
// consecutive frames while the worker reaches over the table.
#include <benchmark/benchmark.h>

#include <thread>
#include <vector>

#include "backends/backends.h"
#include "bench/bench_devices.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octree_update.h"
#include "host/server/server.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

struct Rig {
  Scene scene = defaultScene();
  std::shared_ptr<const StaticOcclusion> statics;
  // Two frames: masks and pyramids (the second against the first, the first against the second).
  std::vector<std::vector<uint8_t>> sil[2], robot[2];
  // [2]: frame 0 again, against itself (no pixel changed).
  std::vector<QuadtreePyramid> silPyr[3], robotPyr[3];
  Rig() {
    std::vector<PolygonMesh> obstacles;
    for (const auto& o : scene.statics) obstacles.push_back(o.mesh);
    statics = std::make_shared<const StaticOcclusion>(StaticOcclusion::build(scene.cameras, obstacles, scene.cell, 8));
    WorkcellRenderer r(scene);
    for (int f = 0; f < 2; ++f) {
      r.setFrame(79 + f);
      for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
        const CameraImage img = r.render(c);
        sil[f].push_back(growMask(img.person, img.rgb.width, img.rgb.height));
        robot[f].push_back(growMask(img.robot, img.rgb.width, img.rgb.height));
      }
    }
    for (int f = 0; f < 2; ++f)
      for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
        const QuadtreeLayout layout(scene.cameras[c].width, scene.cameras[c].height);
        const auto prevSil = quadtreeReference(layout, sil[1 - f][c].data(), nullptr);
        const auto prevRobot = quadtreeReference(layout, robot[1 - f][c].data(), nullptr);
        silPyr[f].emplace_back(layout, quadtreeReference(layout, sil[f][c].data(), prevSil.data()));
        robotPyr[f].emplace_back(layout, quadtreeReference(layout, robot[f][c].data(), prevRobot.data()));
        if (f == 0) {
          silPyr[2].emplace_back(layout, quadtreeReference(layout, sil[0][c].data(), silPyr[0].back().words().data()));
          robotPyr[2].emplace_back(layout, quadtreeReference(layout, robot[0][c].data(), robotPyr[0].back().words().data()));
        }
      }
  }
  std::vector<OctreeCameraInput> inputs(int f) const {
    std::vector<OctreeCameraInput> in;
    for (size_t c = 0; c < scene.cameras.size(); ++c) in.push_back({&silPyr[f][c], &robotPyr[f][c]});
    return in;
  }
};

const Rig& rig() {
  static const Rig r;
  return r;
}

// Every voxel centre into every camera: free when some camera that sees it shows background
// there, not under the arm and not behind a static obstacle (the same rules as the octree, per
// voxel centre instead of per projected box). occupied[(z n + y) n + x].
void carve(const Rig& r, uint32_t n, std::vector<uint8_t>& occupied) {
  const Eigen::Vector3d size = (r.scene.cell.hi - r.scene.cell.lo) / double(n);
  occupied.resize(size_t(n) * n * n);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  auto slab = [&](uint32_t z0, uint32_t z1) {
    for (uint32_t z = z0; z < z1; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const Eigen::Vector3d p = r.scene.cell.lo + Eigen::Vector3d((x + 0.5) * size.x(), (y + 0.5) * size.y(), (z + 0.5) * size.z());
          const StaticOcclusionNode& st = r.statics->leafAt(p);
          bool isFree = false;
          for (uint32_t c = 0; c < r.scene.cameras.size() && !isFree; ++c) {
            const Camera& cam = r.scene.cameras[c];
            Eigen::Vector2d px;
            if (!cam.project(p, px) || !cam.inImage(px) || (st.partial >> c & 1)) continue;
            const size_t i = size_t(std::lround(px.y())) * cam.width + size_t(std::lround(px.x()));
            isFree = !r.sil[0][c][i] && !r.robot[0][c][i];
          }
          occupied[(size_t(z) * n + y) * n + x] = !isFree;
        }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(slab, n * t / threads, n * (t + 1) / threads);
  slab(0, n / threads);
  for (auto& t : pool) t.join();
}

void BM_VoxelCarving(benchmark::State& state) {
  const Rig& r = rig();
  std::vector<uint8_t> occupied;
  for (auto _ : state) {
    carve(r, uint32_t(state.range(0)), occupied);
    benchmark::DoNotOptimize(occupied.data());
  }
  uint64_t freeCount = 0;
  for (uint8_t v : occupied) freeCount += !v;
  state.counters["free_fraction"] = double(freeCount) / double(occupied.size());
}
BENCHMARK(BM_VoxelCarving)->Name("voxel_carving/1920x1080/n")->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

const BackendKind kKinds[] = {BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL};

// The octree at depth d (2^d cells per axis) on a backend, alternating between the two frames:
// each iteration is a frame whose pyramids changed against the previous one.
void BM_Octree(benchmark::State& state, bool incremental, bool unchanged = false) {
  const Rig& r = rig();
  Device* dev = bench::deviceOrSkip(kKinds[state.range(1)], state);
  if (!dev) return;
  OctreeUpdate o(*dev, r.scene.cameras, r.scene.cell, uint32_t(state.range(0)), r.statics.get());
  o.update(r.inputs(unchanged ? 0 : 1));
  int f = unchanged ? 2 : 0;
  double visited = 0, kept = 0, deviceMs = 0;
  for (auto _ : state) {
    const OctreeStats& s = incremental ? o.update(r.inputs(f)) : o.rebuild(r.inputs(f));
    visited += double(s.visited);
    kept += double(s.kept);
    deviceMs += s.deviceMs;
    if (!unchanged) f ^= 1;
  }
  state.counters["nodes_checked"] = visited / double(state.iterations());
  state.counters["subtrees_kept"] = kept / double(state.iterations());
  state.counters["leaves"] = double(o.stats().leaves);
  state.counters["nodes"] = double(o.stats().nodes);
  state.counters["levels_ms"] = deviceMs / double(state.iterations());
  state.counters["occupied_m3"] = o.stats().occupiedVolume;
  state.counters["unknown_m3"] = o.stats().unknownVolume;
}
void BM_OctreeIncremental(benchmark::State& s) { BM_Octree(s, true); }
void BM_OctreeFull(benchmark::State& s) { BM_Octree(s, false); }
// The same frame again: nothing changed, so the frame visits only the root (the floor of the
// incremental update's cost: the inputs' upload and the levels' dispatches).
void BM_OctreeUnchanged(benchmark::State& s) { BM_Octree(s, true, true); }
// Args: depth, backend (0 cpu, 1 vulkan, 2 opencl).
BENCHMARK(BM_OctreeIncremental)->Name("octree_update/1920x1080/depth_backend")->ArgsProduct({{7, 8, 9}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OctreeFull)->Name("octree_rebuild/1920x1080/depth_backend")->ArgsProduct({{7, 8, 9}, {0}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OctreeUnchanged)->Name("octree_unchanged/1920x1080/depth_backend")->ArgsProduct({{9}, {0}})->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole server frame (Server::step): the robot's masks rasterized at the frame's pose in
// every camera, their pyramids, the merge into the octree's inputs and the octree's levels, one
// frame graph and one submission; the silhouettes are the ground truth's pyramids, as a camera
// node would send them. Alternating between the two frames, like octree_update.
void BM_ServerFrame(benchmark::State& state) {
  const Rig& r = rig();
  Device* dev = bench::deviceOrSkip(kKinds[state.range(1)], state);
  if (!dev) return;
  Workcell w;
  w.cameras = r.scene.cameras;
  w.cell = r.scene.cell;
  w.robot = r.scene.robot;
  w.statics = r.statics;
  w.depth = uint32_t(state.range(0));
  Server server(*dev, w);
  auto inputs = [&](int f) {
    FrameInputs in;
    for (size_t c = 0; c < r.scene.cameras.size(); ++c)
      in.cameras.push_back({&r.silPyr[f][c], 0.0, r.scene.jointsAt(79 + uint32_t(f))});
    return in;
  };
  const FrameInputs frames[2] = {inputs(0), inputs(1)};
  // Both poses once first: the robot masks' buffers grow to hold them (a rebuilt graph flags
  // every pixel changed once), so the timed frames are the steady state.
  server.step(frames[1]);
  server.step(frames[0]);
  server.step(frames[1]);
  int f = 0;
  ServerTimings sum;
  OctreeStats last;
  for (auto _ : state) {
    const auto rec = server.step(frames[f]);
    const ServerTimings& t = rec->timings();
    sum.setupMs += t.setupMs, sum.robotDeviceMs += t.robotDeviceMs, sum.octreeDeviceMs += t.octreeDeviceMs;
    sum.snapshotMs += t.snapshotMs, sum.submits += t.submits, sum.extraTransfers += t.extraTransfers;
    last = rec->stats();
    f ^= 1;
  }
  const double n = double(state.iterations());
  // The last frame's robot passes by kind (device clock).
  double raster = 0, pyramids = 0, merge = 0;
  for (const PassTiming& p : server.graph().passTimings()) {
    const double ms = p.gpuNs * 1e-6;
    if (p.name.find(".robot.merge") != std::string::npos) merge += ms;
    else if (p.name.find(".robot.quadtree") != std::string::npos) pyramids += ms;
    else if (p.name.find(".robot.") != std::string::npos) raster += ms;
  }
  state.counters["robot_raster_ms"] = raster;
  state.counters["robot_pyramids_ms"] = pyramids;
  state.counters["robot_merge_ms"] = merge;
  state.counters["setup_ms"] = sum.setupMs / n;
  state.counters["robot_masks_ms"] = sum.robotDeviceMs / n;
  state.counters["levels_ms"] = sum.octreeDeviceMs / n;
  state.counters["snapshot_ms"] = sum.snapshotMs / n;
  state.counters["submits"] = sum.submits / n;
  state.counters["extra_transfers"] = sum.extraTransfers / n;
  state.counters["nodes_checked"] = double(last.visited);
  state.counters["leaves"] = double(last.leaves);
}
BENCHMARK(BM_ServerFrame)->Name("server_frame/1920x1080/depth_backend")->ArgsProduct({{7, 9}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Where the octree at depth 8 and carving at 256^3 resolve the same voxels (a depth-8 leaf is
// one carving voxel; a coarser leaf covers several), do they agree? The octree judges a voxel by
// every pixel its box touches, carving by the pixel of its centre, so the octree may keep what
// carving frees, never the other way round.
void BM_OctreeVsCarving(benchmark::State& state) {
  const Rig& r = rig();
  Device* dev = bench::deviceOrSkip(BackendKind::Cpu, state);
  if (!dev) return;
  constexpr uint32_t kDepth = 8, n = 1u << kDepth;
  std::vector<uint8_t> carved;
  uint64_t octFreeCarvedOcc = 0, carvedFreeOctNot = 0, same = 0;
  for (auto _ : state) {
    OctreeUpdate o(*dev, r.scene.cameras, r.scene.cell, kDepth, r.statics.get());
    o.update(r.inputs(0));
    carve(r, n, carved);
    octFreeCarvedOcc = carvedFreeOctNot = same = 0;
    const Eigen::Vector3d size = (r.scene.cell.hi - r.scene.cell.lo) / double(n);
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const Eigen::Vector3d p = r.scene.cell.lo + Eigen::Vector3d((x + 0.5) * size.x(), (y + 0.5) * size.y(), (z + 0.5) * size.z());
          const bool octFree = o.view().stateAt(p) == OctState::Free, carvedFree = !carved[(size_t(z) * n + y) * n + x];
          octFreeCarvedOcc += octFree && !carvedFree;
          carvedFreeOctNot += carvedFree && !octFree;
          same += octFree == carvedFree;
        }
  }
  state.counters["agree_fraction"] = double(same) / double(size_t(n) * n * n);
  state.counters["octree_free_carving_not"] = double(octFreeCarvedOcc);
  state.counters["carving_free_octree_not"] = double(carvedFreeOctNot);
}
BENCHMARK(BM_OctreeVsCarving)->Name("octree_vs_carving/1920x1080/256")->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hg

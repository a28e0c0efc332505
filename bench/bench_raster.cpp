// Robot occlusion masks of the default eight-camera rig at 1920x1080: the raster family on
// every backend (host setup, device time, whole frame), Embree ray casting of the same masks,
// and a memory copy of the mask bytes as the floor.
#include <benchmark/benchmark.h>

#include <cstring>
#include <memory>
#include <vector>

#include "bench/bench_devices.h"
#include "host/occlusion/embree_occlusion.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/synth/scene.h"
#include "kernels/raster/raster.h"

namespace hg {
namespace {

constexpr uint32_t kFrame = 56;

struct Rig {
  Scene scene = defaultScene();
  std::vector<double> q = scene.jointsAt(kFrame);
  TriangleMesh arm = scene.robot.worldMesh(q);
  TriangleMesh statics = [this] {
    TriangleMesh m;
    for (const auto& o : scene.statics) m.append(o.mesh.triangulate(), Eigen::Isometry3d::Identity());
    return m;
  }();
};

const Rig& rig() {
  static const Rig r;
  return r;
}

void BM_MemcpyRigMasks(benchmark::State& state) { bench::copyBaseline(state, nullptr, size_t(1920) * 1080 * 8); }
BENCHMARK(BM_MemcpyRigMasks)->Name("memcpy_rig_masks/1920x1080")->Unit(benchmark::kMicrosecond);

void BM_RasterSetup(benchmark::State& state) {
  const Rig& r = rig();
  for (auto _ : state)
    for (const auto& cam : r.scene.cameras)
      benchmark::DoNotOptimize(setupRaster(cam, r.arm.vertices, r.arm.triangles).records.data());
  state.counters["triangles"] = double(r.arm.size());
}
BENCHMARK(BM_RasterSetup)->Name("raster_setup/host/1920x1080")->Unit(benchmark::kMicrosecond);

void BM_EmbreeOcclusion(benchmark::State& state) {
  const Rig& r = rig();
  EmbreeOcclusion e(r.scene.robot);
  e.setPose(r.q);
  std::vector<uint8_t> mask;
  for (auto _ : state)
    for (const auto& cam : r.scene.cameras) {
      e.render(cam, mask);
      benchmark::DoNotOptimize(mask.data());
    }
}
BENCHMARK(BM_EmbreeOcclusion)->Name("occlusion_rig/embree/1920x1080")->Unit(benchmark::kMillisecond)->UseRealTime();

struct DeviceRig {
  std::vector<RasterSetup> setups;
  std::vector<std::unique_ptr<Rasterizer>> rasterizers;
  std::vector<std::vector<uint8_t>> masks;
  explicit DeviceRig(Device& dev, bool statics = false) {
    const Rig& r = rig();
    const TriangleMesh& m = statics ? r.statics : r.arm;
    for (const auto& cam : r.scene.cameras) {
      setups.push_back(setupRaster(cam, m.vertices, m.triangles));
      rasterizers.push_back(std::make_unique<Rasterizer>(dev, cam.width, cam.height));
      masks.emplace_back(size_t(cam.width) * cam.height);
    }
  }
  // Rasterizes all cameras; returns the device time of the raster passes in seconds.
  double run() {
    double ns = 0;
    for (size_t c = 0; c < setups.size(); ++c) {
      rasterizers[c]->run(setups[c], masks[c].data(), nullptr);
      for (const auto& t : rasterizers[c]->graph().passTimings())
        if (t.name == "raster.raster") ns += t.gpuNs;
    }
    return ns * 1e-9;
  }
};

// Device time of the raster kernel for all eight cameras.
void BM_RasterDevice(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  DeviceRig r(*dev);
  r.run();  // pipelines, buffers and caches warm
  for (auto _ : state) state.SetIterationTime(r.run());
}

// The alternative to the static occlusion octree (paper 000 §2.2.2): rendering the B-Reps'
// silhouettes into every camera each frame.
void BM_RasterStaticDevice(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  DeviceRig r(*dev, true);
  r.run();
  for (auto _ : state) state.SetIterationTime(r.run());
}

// A whole frame on the host's clock: setup of every camera, upload, raster, mask download.
void BM_RasterFrame(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  DeviceRig r(*dev);
  r.run();
  const Rig& g = rig();
  for (auto _ : state) {
    for (size_t c = 0; c < r.setups.size(); ++c)
      r.setups[c] = setupRaster(g.scene.cameras[c], g.arm.vertices, g.arm.triangles);
    r.run();
  }
}

// The server's whole occlusion stage per frame (host setup, raster, quadtrees with change flags,
// pyramid download) on the host's clock, the robot moving from frame to frame.
void BM_OcclusionPipeline(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  const Rig& r = rig();
  OcclusionPipeline pipe(*dev, r.scene.cameras, r.scene.robot, {});
  std::vector<std::vector<double>> poses;
  for (uint32_t f = 40; f < 56; ++f) poses.push_back(r.scene.jointsAt(f));
  pipe.run(poses[0]);
  size_t i = 0;
  double deviceNs = 0;
  for (auto _ : state) {
    pipe.run(poses[++i % poses.size()]);
    for (const auto& t : pipe.graph().passTimings()) deviceNs += t.gpuNs;
  }
  state.counters["device_ms"] = deviceNs * 1e-6 / double(state.iterations());
}

}  // namespace

void registerRasterBenchmarks(BackendKind k) {
  const std::string n(backendName(k));
  benchmark::RegisterBenchmark(("raster_rig_device/" + n + "/1920x1080").c_str(), BM_RasterDevice, k)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(("raster_rig_frame/" + n + "/1920x1080").c_str(), BM_RasterFrame, k)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(("occlusion_pipeline/" + n + "/1920x1080").c_str(), BM_OcclusionPipeline, k)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(("raster_static_rig_device/" + n + "/1920x1080").c_str(), BM_RasterStaticDevice, k)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
}

}  // namespace hg

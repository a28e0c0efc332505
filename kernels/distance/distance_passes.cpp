// The distance family's host side: packing a scene into the kernel's words, the reference run
// over a batch, and the frame graph that runs batches on a device.
#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include "distance/distance.h"
#include "engine/error.h"
#include "engine/kernel_registry.h"

namespace hg {

namespace {

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }

void checkTree(const char* what, size_t n, uint32_t first, uint32_t info, size_t nodes, size_t prims,
               uint32_t maxChildren) {
  const std::string at = std::string(what) + " node " + std::to_string(n);
  if (info & HG_DIST_LEAF) {
    const uint32_t count = info & HG_DIST_COUNT_MASK;
    if (uint64_t(first) + count > prims) throw InputError(at + ": its primitives run past the end");
    return;
  }
  if (info == 0 || info > maxChildren) throw InputError(at + ": " + std::to_string(info) + " children");
  if (first <= n || uint64_t(first) + info > nodes) throw InputError(at + ": children not after it");
}

}  // namespace

DistanceScene packDistanceScene(const DistanceRobotData& robot, const DistanceObstacleData& obstacles) {
  DistanceScene s;
  const uint32_t dof = uint32_t(robot.joints.size());
  if (dof > HG_DIST_MAX_DOF) throw InputError("distance: " + std::to_string(dof) + " joints, at most 8");
  for (size_t v = 0; v < robot.vertices.size(); ++v)
    if (robot.vertices[v].link > dof) throw InputError("distance: vertex " + std::to_string(v) + " on a missing link");
  for (size_t t = 0; t < robot.triangles.size(); ++t)
    for (uint32_t i : robot.triangles[t])
      if (i >= robot.vertices.size()) throw InputError("distance: triangle " + std::to_string(t) + " past the vertices");
  for (size_t n = 0; n < robot.nodes.size(); ++n) {
    checkTree("robot", n, robot.nodes[n][0], robot.nodes[n][1], robot.nodes.size(), robot.triangles.size(),
              HG_DIST_COUNT_MASK);
    if ((robot.nodes[n][1] & HG_DIST_LEAF) && (robot.nodes[n][1] & HG_DIST_COUNT_MASK) > HG_DIST_MAX_LEAF_TRIANGLES)
      throw InputError("distance: robot leaf " + std::to_string(n) + " holds more than 4 triangles");
  }
  const size_t octreeEnd = obstacles.breps ? obstacles.brepRoot : obstacles.nodes.size();
  if (obstacles.breps && obstacles.brepRoot >= obstacles.nodes.size())
    throw InputError("distance: the B-Reps' root is past the nodes");
  if (obstacles.octree && octreeEnd == 0) throw InputError("distance: an octree root without nodes");
  for (size_t n = 0; n < obstacles.nodes.size(); ++n) {
    const DistanceObstacleNode& o = obstacles.nodes[n];
    const bool brepNode = n >= octreeEnd;
    const bool brepLeaf = (o.info & HG_DIST_LEAF) && (o.info & HG_DIST_BREP);
    if ((o.info & HG_DIST_LEAF) && brepLeaf != brepNode)
      throw InputError("distance: obstacle node " + std::to_string(n) + " is a leaf of the other root's kind");
    checkTree("obstacle", n, o.first, o.info & ~HG_DIST_BREP, brepNode ? obstacles.nodes.size() : octreeEnd,
              brepLeaf ? obstacles.brepTriangles.size() : 0, HG_DIST_MAX_CHILDREN);
  }

  // The slack's M: obstacles, the base's position and everything the chain can reach from it.
  double reach = 0, vertexReach = 0;
  for (const auto& j : robot.joints) reach += std::abs(j.a) + std::abs(j.d);
  for (const auto& v : robot.vertices)
    vertexReach = std::max(vertexReach, std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z));
  const double baseAt = std::sqrt(double(robot.base[3]) * robot.base[3] + double(robot.base[7]) * robot.base[7] +
                                  double(robot.base[11]) * robot.base[11]);
  const double extent = std::max({1.0, obstacles.extent, baseAt + reach + vertexReach});

  DistanceParams& p = s.params;
  std::vector<uint32_t>& w = s.robot;
  p.dof = dof;
  p.jointsOff = uint32_t(w.size());
  for (const auto& j : robot.joints)
    for (float f : {j.a, j.d, j.cosAlpha, j.sinAlpha, j.thetaOffset}) w.push_back(bits(f));
  p.baseOff = uint32_t(w.size());
  for (float f : robot.base) w.push_back(bits(f));
  p.vertsOff = uint32_t(w.size());
  for (const auto& v : robot.vertices) w.insert(w.end(), {bits(v.x), bits(v.y), bits(v.z), v.link});
  p.trisOff = uint32_t(w.size());
  for (const auto& t : robot.triangles) w.insert(w.end(), t.begin(), t.end());
  p.nodesOff = uint32_t(w.size());
  for (const auto& n : robot.nodes) w.insert(w.end(), n.begin(), n.end());
  if (w.empty()) w.push_back(0);  // no zero-sized buffers
  p.robotNodes = uint32_t(robot.nodes.size());

  std::vector<uint32_t>& o = s.obstacles;
  for (const auto& n : obstacles.nodes) {
    for (float f : n.lo) o.push_back(bits(f));
    for (float f : n.hi) o.push_back(bits(f));
    o.push_back(n.first);
    o.push_back(n.info);
  }
  p.brepTrisOff = uint32_t(o.size());
  for (const auto& t : obstacles.brepTriangles)
    for (float f : t) o.push_back(bits(f));
  if (o.empty()) o.push_back(0);
  p.octreeRoots = obstacles.octree && octreeEnd > 0 ? 1 : 0;
  p.brepRoots = obstacles.breps ? 1 : 0;
  p.brepRoot = uint32_t(octreeEnd);
  p.octreeOffset = obstacles.octreeOffset;
  p.slack = float(8e-6 * extent);
  p.robotVertices = uint32_t(robot.vertices.size());
  p.robotTriangles = uint32_t(robot.triangles.size());
  p.scratchWords = HG_DIST_SCRATCH_WORDS(dof, p.robotNodes, p.robotVertices, p.robotTriangles);
  p.budget = 0;
  p.probeLoops = 2;
  s.dof = dof;
  s.robotTriangles = uint32_t(robot.triangles.size());
  s.obstacleNodes = uint32_t(obstacles.nodes.size());
  s.brepTriangles = uint32_t(obstacles.brepTriangles.size());
  return s;
}

namespace {

uint32_t poseCountOf(const DistanceScene& scene, std::span<const float> poses) {
  const size_t dof = std::max<size_t>(1, scene.dof);
  if (poses.size() % dof) throw InputError("distance: " + std::to_string(poses.size()) + " joint values are not whole poses of " + std::to_string(dof));
  return uint32_t(poses.size() / dof);
}

DistanceKernelResult unpack(const uint32_t* w) {
  return {std::bit_cast<float>(w[0]), w[1], w[2], w[3]};
}

}  // namespace

std::vector<DistanceKernelResult> distanceReference(const DistanceScene& scene, std::span<const float> poses,
                                                    float cutoff) {
  const uint32_t n = poseCountOf(scene, poses);
  const KernelDesc& k = KernelRegistry::global().get("distance.poses");
  constexpr uint32_t kChunk = 1024;
  std::vector<uint32_t> scratch(size_t(kChunk) * scene.params.scratchWords + 1),
      res(size_t(n) * HG_DIST_RESULT_WORDS + 1);
  // The reference only reads these three (views are mutable for the kernels that write).
  auto view = [](const auto& v) {
    return CpuBufferView{const_cast<void*>(static_cast<const void*>(v.data())), v.size() * 4};
  };
  for (uint32_t base = 0; base < n; base += kChunk) {
    DistanceParams p = scene.params;
    p.poseBase = base;
    p.poseCount = std::min(kChunk, n - base);
    p.cutoff = cutoff;
    const CpuBufferView views[5] = {view(scene.robot), view(scene.obstacles), view(poses), view(scratch), view(res)};
    runReference(k, {groupsFor(p.poseCount, HG_DIST_LOCAL_X), 1, 1}, views, &p);
  }
  std::vector<DistanceKernelResult> out(n);
  for (uint32_t i = 0; i < n; ++i) out[i] = unpack(&res[size_t(i) * HG_DIST_RESULT_WORDS]);
  return out;
}

uint32_t llvmpipeLoopBudget(const DistanceScene& scene) {
  // The loops every pose runs before the traversal: the chain, the vertices, the planes, the
  // refit's nodes and their triangles or children, the roots; then the cut-short sweep of the
  // stack and the probe.
  const DistanceParams& p = scene.params;
  uint64_t fixed = uint64_t(scene.dof) + p.robotVertices + p.robotTriangles + 2 + HG_DIST_STACK + 8;
  for (uint32_t n = 0; n < p.robotNodes; ++n) fixed += 1 + (scene.robot[p.nodesOff + 2 * n + 1] & HG_DIST_COUNT_MASK);
  // llvmpipe runs a workgroup as HG_DIST_LOCAL_X / HG_DIST_LANES SIMD groups one after another
  // under one count: each group's fixed loops and traversal come off the same 65535.
  constexpr uint64_t kLimit = 65535, kMargin = 512, kGroups = HG_DIST_LOCAL_X / HG_DIST_LANES;
  if (kGroups * fixed + kMargin >= kLimit) return 1;
  return uint32_t((kLimit - kMargin - kGroups * fixed) / (2 * kGroups));
}

namespace {

// Every buffer stays within Vulkan's guaranteed storage buffer range (2^27 bytes; lavapipe
// offers no more): the scratch bounds a dispatch's poses, the poses and results a graph run's.
constexpr size_t kMaxBufferBytes = size_t(96) << 20;

uint32_t chunkFor(const DistanceScene& scene, uint32_t wanted) {
  const size_t perPose = size_t(scene.params.scratchWords) * 4 + 4;
  const size_t fits = std::max<size_t>(HG_DIST_LOCAL_X, kMaxBufferBytes / perPose / HG_DIST_LOCAL_X * HG_DIST_LOCAL_X);
  return uint32_t(std::min<size_t>(std::max<uint32_t>(HG_DIST_LOCAL_X, wanted), fits));
}

size_t maxRunPoses(const DistanceScene& scene) {
  return kMaxBufferBytes / (4 * std::max<size_t>(std::max<size_t>(1, scene.dof), HG_DIST_RESULT_WORDS));
}

}  // namespace

DistanceBatchKernel::DistanceBatchKernel(Device& device, const DistanceScene& scene, uint32_t chunk)
    : device_(device), scene_(scene), chunk_(chunkFor(scene, chunk)) {
  if (device.kind() == BackendKind::Vulkan && device.info().deviceName.find("llvmpipe") != std::string::npos)
    budget_ = llvmpipeLoopBudget(scene);
  robot_ = device.createBuffer({scene.robot.size() * 4, BufferUsage::DeviceLocal, "distance robot"});
  obstacles_ = device.createBuffer({scene.obstacles.size() * 4, BufferUsage::DeviceLocal, "distance obstacles"});
  device.upload(*robot_, 0, scene.robot.data(), scene.robot.size() * 4);
  device.upload(*obstacles_, 0, scene.obstacles.data(), scene.obstacles.size() * 4);
}

DistanceBatchKernel::~DistanceBatchKernel() = default;

void DistanceBatchKernel::rebuild(size_t capacity) {
  graph_.reset();
  auto graph = std::make_unique<FrameGraph>(device_);
  FrameGraph& g = *graph;
  const size_t dof = std::max<size_t>(1, scene_.dof);
  const uint32_t chunk = uint32_t(std::min<size_t>(chunk_, capacity));
  ResourceHandle robot = g.import("distance robot", robot_), obst = g.import("distance obstacles", obstacles_);
  ResourceHandle poses = g.createTransient("distance poses", capacity * dof * 4);
  ResourceHandle scratch = g.createTransient("distance scratch", size_t(chunk) * scene_.params.scratchWords * 4 + 4);
  ResourceHandle results = g.createTransient("distance results", capacity * HG_DIST_RESULT_WORDS * 4);
  g.addPass(
      "distance.upload", [&](PassBuilder& b) { poses = b.write(poses, AccessTransferWrite); },
      [this, poses](PassContext& ctx) {
        if (!poses_.empty()) ctx.upload(poses, poses_.data(), poses_.size() * 4);
      });
  g.addPass(
      "distance.poses",
      [&](PassBuilder& b) {
        b.read(robot);
        b.read(obst);
        b.read(poses);
        scratch = b.write(scratch, AccessShaderRead | AccessShaderWrite);  // each invocation writes its scratch before reading it
        results = b.write(results);
        b.kernel("distance.poses");
      },
      [this, robot, obst, poses, scratch, results, chunk](PassContext& ctx) {
        const uint32_t n = uint32_t(poses_.size() / std::max<size_t>(1, scene_.dof));
        for (uint32_t base = 0; base < n; base += chunk) {
          // Each chunk reuses the scratch the one before it wrote and read.
          if (base > 0)
            ctx.barrier(scratch, AccessShaderRead | AccessShaderWrite, AccessShaderRead | AccessShaderWrite);
          DistanceParams p = scene_.params;
          p.poseBase = base;
          p.poseCount = std::min(chunk, n - base);
          p.cutoff = cutoff_;
          p.budget = budget_;
          ctx.dispatch("distance.poses", {groupsFor(p.poseCount, HG_DIST_LOCAL_X), 1, 1},
                       {robot, obst, poses, scratch, results}, p);
        }
      });
  g.addPass(
      "distance.download",
      [&](PassBuilder& b) {
        b.read(results, AccessTransferRead);
        b.sideEffect();
      },
      [this, results](PassContext& ctx) {
        const size_t n = poses_.size() / std::max<size_t>(1, scene_.dof);
        if (n) ctx.download(results, words_.data(), n * HG_DIST_RESULT_WORDS * 4);
      });
  g.compile();
  graph_ = std::move(graph);
  capacity_ = capacity;
}

void DistanceBatchKernel::run(std::span<const float> poses, float cutoff, std::vector<DistanceKernelResult>& out) {
  const uint32_t n = poseCountOf(scene_, poses);
  if (!(cutoff > 0)) throw InputError("distance: the cut-off must be positive");
  out.resize(n);
  cutoff_ = cutoff;
  const size_t dof = std::max<size_t>(1, scene_.dof), most = maxRunPoses(scene_);
  for (size_t begin = 0; begin < n; begin += most) {
    const size_t count = std::min(most, n - begin);
    if (!graph_ || count > capacity_) rebuild(std::min(most, std::max(count, capacity_ * 2)));
    poses_ = poses.subspan(begin * dof, count * dof);
    words_.resize(count * HG_DIST_RESULT_WORDS);
    graph_->execute();
    for (size_t i = 0; i < count; ++i) out[begin + i] = unpack(&words_[i * HG_DIST_RESULT_WORDS]);
  }
}

}  // namespace hg

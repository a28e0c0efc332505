#include "host/server/server.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "engine/error.h"
#include "host/common/parallel_tiles.h"
#include "host/reconstruct/octree_update.h"
#include "kernels/raster/raster.h"

namespace hg {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool startsWith(const std::string& s, std::string_view prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

}  // namespace

// One camera's robot mask: the pose it was last set up for, the set-up triangles the raster
// passes upload, and the buffer sizes they were built with.
struct Server::RobotCamera {
  std::vector<double> q;
  RasterSetup setup;
  RasterCapacity capacity;
};

Server::Server(Device& device, Workcell workcell)
    : device_(device),
      workcell_(std::move(workcell)),
      inputs_(workcell_.cameras, octreeGrid(workcell_.cell, workcell_.depth, workcell_.unknownDepth, workcell_.freeVotes,
                                            workcell_.freeMajority, workcell_.nodeBudget)),
      pool_(device, inputs_, octreeStaticNodes(workcell_.statics.get(), workcell_.cameras.size(), workcell_.cell),
            workcell_.octreeNodes),
      hasRobot_(std::any_of(workcell_.robot.links.begin(), workcell_.robot.links.end(),
                            [](const TriangleMesh& m) { return !m.triangles.empty(); })) {
  if (workcell_.frameBudgetMs < 0) throw InputError("server: a negative frame budget");
  if (workcell_.frameBudgetMs > 0) frameBudget_ = std::make_unique<FrameBudget>(workcell_.frameBudgetMs);
  // In host memory the table and the silhouettes are written in place (no staging copy).
  const BufferUsage usage = device_.hostMemory() ? BufferUsage::HostVisible : BufferUsage::DeviceLocal;
  cameras_ = device_.createBuffer({inputs_.cameraTable().size() * 4, usage, "server.cameras"});
  pyramids_ = device_.createBuffer({std::max<size_t>(inputs_.pyramidWords(), 1) * 4, usage, "server.pyramids"});
  robot_.resize(workcell_.cameras.size());
}

Server::~Server() = default;

void Server::rebuild() {
  // Built aside and swapped in only once compiled: a failure leaves no half graph behind. The
  // octree's pool and the inputs' buffers are the server's, imported, so they outlive it.
  graph_.reset();
  auto graph = std::make_unique<FrameGraph>(device_);
  FrameGraph& g = *graph;
  ResourceHandle cam = g.import("server.cameras", cameras_), pyr = g.import("server.pyramids", pyramids_);
  g.addPass(
      "server.upload",
      [&](PassBuilder& b) {
        cam = b.write(cam, AccessTransferWrite);
        pyr = b.write(pyr, AccessTransferWrite);
      },
      [this, cam, pyr](PassContext& ctx) { uploadOctreeInputs(ctx, inputs_, cam, pyr, staging_); });
  if (hasRobot_) {
    for (uint32_t c = 0; c < workcell_.cameras.size(); ++c) {
      const Camera& camera = workcell_.cameras[c];
      const std::string name = camera.name.empty() ? "cam_" + std::to_string(c) : camera.name;
      const RasterCapacity& cap = robot_[c].capacity;
      const RasterResources r = addRasterPasses(g, name + ".robot", camera.width, camera.height, cap.recordWords,
                                                cap.tileWords, false, [this, c]() -> const RasterSetup& { return robot_[c].setup; });
      const QuadtreeLayout& layout = inputs_.layout(c);
      const ResourceHandle history = g.createHistory(name + ".robot pyramid", layout.bytes());
      const ResourceHandle built = addQuadtreePasses(g, name + ".robot.quadtree", layout, r.mask, history);
      pyr = addOctreeRobotPass(g, name + ".robot.merge", inputs_, c, cam, built, pyr);
    }
  }
  addOctreePasses(g, pool_, cam, pyr, inputs_);
  g.compile();
  graph_ = std::move(graph);
}

void Server::setupRobot(const FrameInputs& in, bool& fits) {
  fits = true;
  if (!hasRobot_) return;
  const size_t n = workcell_.cameras.size();
  // The cameras whose pose moved; those at one pose share its world mesh.
  std::vector<size_t> todo;
  std::vector<std::vector<double>> poses;
  std::vector<TriangleMesh> meshes;
  std::vector<size_t> meshOf(n, 0);
  for (size_t c = 0; c < n; ++c) {
    const std::vector<double>& q = in.cameras[c].q.empty() ? robot_[c].q : in.cameras[c].q;
    if (q.empty())
      throw InputError("server: camera " + std::to_string(c) + " has no robot pose yet (its first frame needs one)");
    if (q.size() != workcell_.robot.dof())
      throw InputError("server: camera " + std::to_string(c) + "'s robot pose has " + std::to_string(q.size()) +
                       " joints, the robot has " + std::to_string(workcell_.robot.dof()));
    if (q == robot_[c].q) continue;  // set up at this pose already (q is set after the setup)
    auto it = std::find(poses.begin(), poses.end(), q);
    meshOf[c] = size_t(it - poses.begin());
    if (it == poses.end()) {
      poses.push_back(q);
      meshes.push_back(workcell_.robot.worldMesh(q));
    }
    todo.push_back(c);
  }
  parallelFor(todo.size(), std::min<int>(defaultThreads(0), int(std::max<size_t>(todo.size(), 1))), [&](size_t i) {
    const size_t c = todo[i];
    const TriangleMesh& arm = meshes[meshOf[c]];
    robot_[c].setup = setupRaster(workcell_.cameras[c], arm.vertices, arm.triangles, workcell_.robotMasks);
  });
  for (size_t c : todo) {
    robot_[c].q = poses[meshOf[c]];
    fits &= robot_[c].capacity.fits(robot_[c].setup);
  }
}

std::shared_ptr<std::vector<uint32_t>> Server::storage() {
  // A snapshot's words come back for reuse once no reader holds it (only this list does), so a
  // steady stream of frames allocates nothing.
  for (const auto& s : storages_)
    if (s.use_count() == 1) return s;
  auto s = std::make_shared<std::vector<uint32_t>>();
  if (storages_.size() < 4) storages_.push_back(s);
  return s;
}

std::shared_ptr<const Reconstruction> Server::step(const FrameInputs& in) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = workcell_.cameras.size();
  if (in.cameras.size() != n)
    throw InputError("server: " + std::to_string(in.cameras.size()) + " camera inputs for " + std::to_string(n) +
                     " cameras");
  ServerTimings tm;
  bool fits;
  setupRobot(in, fits);
  tm.setupMs = msSince(t0);
  double captureTime = 0;
  for (uint32_t c = 0; c < n; ++c) {
    const CameraFrame& f = in.cameras[c];
    if (hasRobot_)
      inputs_.setWithDeviceRobot(c, f.silhouette, f.abstain);
    else
      inputs_.set(c, f.silhouette, nullptr, f.abstain);
    if (f.silhouette) captureTime = std::max(captureTime, f.captureTime);
  }
  if (!fits || !graph_) rebuild();
  tm.nodeBudget = workcell_.nodeBudget;
  if (frameBudget_ && frameBudget_->nodes())
    tm.nodeBudget = tm.nodeBudget ? std::min(tm.nodeBudget, frameBudget_->nodes()) : frameBudget_->nodes();
  inputs_.setNodeBudget(tm.nodeBudget);
  bool force = presence_.changed(inputs_) || in.fullUpdate;
  for (;;) {
    pool_.beginFrame(force);
    tm.extraTransfers += pool_.extraTransfers();
    graph_->execute();
    ++tm.submits;
    if (!device_.nativeIndirectDispatch()) tm.indirectReadbacks += 2 * inputs_.grid().maxDepth + 1;
    const bool done = pool_.endFrame();
    tm.extraTransfers += pool_.extraTransfers();
    if (done) break;
    force = true;  // the pool overflowed and grew: the frame again, every node checked
  }
  for (const PassTiming& p : graph_->passTimings()) {
    const double ms = p.gpuNs * 1e-6;
    tm.deviceMs += ms;
    if (startsWith(p.name, "octree.")) {
      tm.octreeDeviceMs += ms;
      if (p.name.ends_with(".check")) tm.octreeCheckMs += ms;
      else if (p.name.ends_with(".scan")) tm.octreeScanMs += ms;
      else if (p.name.ends_with(".emit")) tm.octreeEmitMs += ms;
    }
    else if (p.name.find(".robot") != std::string::npos) tm.robotDeviceMs += ms;
  }
  const auto ts = std::chrono::steady_clock::now();
  const std::span<const uint32_t> tree = pool_.tree();
  auto words = storage();
  words->resize(tree.size());
  std::memcpy(words->data(), tree.data(), tree.size_bytes());
  tm.snapshotMs = msSince(ts);
  const OctreeView view(*words, workcell_.cell, inputs_.grid().maxDepth, inputs_.grid().unknownDepth);
  OctreeStats stats = view.stats();
  stats.deviceMs = tm.octreeDeviceMs;
  if (frameBudget_) frameBudget_->observe(tm.octreeDeviceMs, stats.visited, stats.coarseDepth != 0);
  tm.stepMs = msSince(t0);
  stats.ms = tm.stepMs;
  return std::make_shared<const Reconstruction>(frame_++, captureTime, std::move(words), workcell_.cell,
                                                inputs_.grid().maxDepth, inputs_.grid().unknownDepth, stats, tm);
}

}  // namespace hg

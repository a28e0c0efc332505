#include "host/distance/distance_batch.h"

#include <atomic>
#include <thread>

#include "engine/error.h"

namespace hg {

DistanceBatch::DistanceBatch(const RobotModel& robot, std::shared_ptr<const OctreeObstacles> octree,
                             std::shared_ptr<const BrepHierarchy> breps, unsigned threads)
    : dof_(robot.dof()) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned t = 0; t < threads; ++t) queries_.push_back(std::make_unique<DistanceQuery>(robot, octree, breps));
}

void DistanceBatch::run(std::span<const std::vector<double>> poses, std::vector<DistanceResult>& out, double cutoff,
                        double tolerance) {
  for (size_t i = 0; i < poses.size(); ++i)
    if (poses[i].size() != dof_)
      throw InputError("distance batch: pose " + std::to_string(i) + " has " + std::to_string(poses[i].size()) +
                       " joint values, the robot " + std::to_string(dof_));
  out.resize(poses.size());
  // Blocks of 16 poses: few enough atomic fetches, small enough that a slow pose near an obstacle
  // does not leave the other thread idle at the end.
  constexpr size_t kBlock = 16;
  std::atomic<size_t> next{0};
  auto work = [&](DistanceQuery& q) {
    for (size_t b; (b = next.fetch_add(kBlock)) < poses.size();)
      for (size_t i = b; i < std::min(poses.size(), b + kBlock); ++i) out[i] = q.distance(poses[i], cutoff, tolerance);
  };
  const size_t helpers = std::min(queries_.size(), (poses.size() + kBlock - 1) / kBlock);
  std::vector<std::thread> pool;
  for (size_t t = 1; t < helpers; ++t) pool.emplace_back(work, std::ref(*queries_[t]));
  work(*queries_[0]);
  for (auto& t : pool) t.join();
}

}  // namespace hg

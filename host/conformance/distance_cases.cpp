// Conformance cases of the distance family: batches of poses of the default arm against random
// octrees, static B-Reps, both, a self-filtered octree (its distances less the margin), an empty
// scene and a one-voxel octree the arm sits in; exact and cut off; leaves of one and of four
// triangles; batches of one pose, an odd count and several chunks.
//
// What is checked, per pose, on the device's result and on the reference's alike:
//  - conservative: never above the host's exact distance (double, host/distance/), which the
//    unit tests hold to brute force;
//  - tight: at least that less twice the slack (distance.h), and a cut-off only where the exact
//    distance is within the slack of the cut-off or beyond;
//  - the pair named is as close as reported, recomputed in double;
// and the device against the reference: bit for bit on the CPU backend, which runs the
// reference's own code; within twice the slack elsewhere (GLSL's division and square root may
// be off by a few ulps, and GLSL may fuse multiply-adds), where the pair words may differ on a
// tie.
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>

#include "host/conformance/conformance_cases.h"
#include "host/conformance/distance_scenes.h"
#include "host/distance/distance_kernel_scene.h"

namespace hg {

namespace {

enum class DistanceSceneKind { OctreeAndBreps, Octree, FilteredOctree, Breps, Empty, OneVoxel };

const char* sceneName(DistanceSceneKind k) {
  switch (k) {
    case DistanceSceneKind::OctreeAndBreps: return "octree+breps";
    case DistanceSceneKind::Octree: return "octree";
    case DistanceSceneKind::FilteredOctree: return "filtered-octree";
    case DistanceSceneKind::Breps: return "breps";
    case DistanceSceneKind::Empty: return "empty";
    case DistanceSceneKind::OneVoxel: return "one-voxel";
  }
  return "?";
}

struct DistanceCase {
  DistanceSceneKind scene;
  uint32_t leafTriangles, poses, chunk;
  float cutoff;
  uint32_t seed;
};

std::string poseText(size_t i, const DistanceKernelResult& r) {
  std::ostringstream s;
  s.precision(9);
  s << "pose " << i << ": distance " << r.distance << " (triangle " << r.robotTriangle << ", obstacle " << r.obstacle
    << ")";
  return s.str();
}

// Empty where r is a valid answer for pose i, else what is wrong.
std::string checkAgainstExact(const DistanceKernelScene& ks, DistanceQuery& query, const std::vector<double>& q,
                              const DistanceResult& exact, float cutoff, size_t i, const DistanceKernelResult& r) {
  const double slack = ks.scene.slack();
  std::ostringstream s;
  s.precision(9);
  const double want = exact.distance;  // the cut-off itself where beyond it
  if (!(r.distance <= want + 1e-9)) s << " is above the exact " << want;
  if (r.loopsCut() && r.distance != 0) s << " had its loops cut but is not 0";
  // A traversal cut short owes only safety; the rest must be tight.
  const bool tight = !r.cutShort() && !r.loopsCut();
  if (tight && !(r.distance >= std::min<double>(want, cutoff) - 2 * slack))
    s << " is more than 2 slack below the exact " << want;
  if (tight && r.none() && r.distance != cutoff && r.distance > 0) s << " names no pair but is not the cut-off";
  if (tight && r.none() && !exact.beyondCutoff && want < cutoff - 2 * slack && r.distance == cutoff)
    s << " is cut off though the exact " << want << " is nearer";
  if (!r.none()) {
    const ClosestPair c = ks.closestPair(query, q, r);
    if (!(c.distance <= r.distance + 2 * slack)) s << " names a pair at " << c.distance;
  }
  const std::string e = s.str();
  return e.empty() ? e : poseText(i, r) + e;
}

std::string runDistanceCase(Device& dev, const DistanceCase& c) {
  std::mt19937 rng(c.seed);
  const RobotModel arm = defaultArm();
  std::shared_ptr<OctreeObstacles> octree;
  std::shared_ptr<BrepHierarchy> breps;
  const std::vector<double> home(arm.dof(), 0.3);
  switch (c.scene) {
    case DistanceSceneKind::OctreeAndBreps:
      breps = std::make_shared<BrepHierarchy>(someBreps());
      [[fallthrough]];
    case DistanceSceneKind::Octree:
      octree = std::make_shared<OctreeObstacles>(randomTree(rng, 5).view());
      break;
    case DistanceSceneKind::FilteredOctree: {
      SelfFilter f;
      f.robot = &arm;
      f.q = home;
      f.margin = 0.03;
      octree = std::make_shared<OctreeObstacles>(randomTree(rng, 6).view(), f);
      break;
    }
    case DistanceSceneKind::Breps:
      breps = std::make_shared<BrepHierarchy>(someBreps());
      break;
    case DistanceSceneKind::Empty:
      octree = std::make_shared<OctreeObstacles>(
          HandTree(3, [](uint32_t d, uint32_t, uint32_t, uint32_t) { return d < 1 ? -1 : int(HG_OCT_FREE); }).view());
      break;
    case DistanceSceneKind::OneVoxel:
      octree = std::make_shared<OctreeObstacles>(
          HandTree(0, [](uint32_t, uint32_t, uint32_t, uint32_t) { return int(HG_OCT_OCCUPIED); }).view());
      break;
  }
  DistanceQuery query(arm, octree, breps);
  const DistanceKernelScene ks = makeDistanceKernelScene(query.robot(), octree.get(), breps.get(), c.leafTriangles);
  std::vector<std::vector<double>> qs;
  for (uint32_t i = 0; i < c.poses; ++i) qs.push_back(i == 0 ? home : randomPose(rng, arm));
  const std::vector<float> packed = packPoses(qs);
  std::vector<DistanceResult> exact;
  for (const auto& q : qs) exact.push_back(query.distance(q, c.cutoff));
  const std::vector<DistanceKernelResult> want = distanceReference(ks.scene, packed, c.cutoff);
  for (size_t i = 0; i < qs.size(); ++i) {
    const std::string e = checkAgainstExact(ks, query, qs[i], exact[i], c.cutoff, i, want[i]);
    if (!e.empty()) return "reference: " + e;
  }
  const bool sameCode = dev.kind() == BackendKind::Cpu;
  DistanceBatchKernel kernel(dev, ks.scene, c.chunk);
  std::vector<DistanceKernelResult> got;
  // Twice: the second batch reuses the compiled graph and its buffers.
  for (int frame = 0; frame < 2; ++frame) {
    kernel.run(packed, c.cutoff, got);
    const std::string f = "batch " + std::to_string(frame) + ": ";
    if (sameCode) {
      std::vector<uint32_t> g(got.size() * 4), w(want.size() * 4);
      std::memcpy(g.data(), got.data(), g.size() * 4);
      std::memcpy(w.data(), want.data(), w.size() * 4);
      static_assert(sizeof(DistanceKernelResult) == 16);
      const std::string diff = firstMismatch(g, w, [](size_t i) {
        static const char* names[4] = {"distance", "robot triangle", "obstacle", "status and node pairs"};
        return "pose " + std::to_string(i / 4) + " " + names[i % 4];
      });
      if (!diff.empty()) return f + diff;
      continue;
    }
    for (size_t i = 0; i < qs.size(); ++i) {
      const std::string e = checkAgainstExact(ks, query, qs[i], exact[i], c.cutoff, i, got[i]);
      if (!e.empty()) return f + e;
      if (!got[i].cutShort() && !got[i].loopsCut() &&
          std::abs(double(got[i].distance) - want[i].distance) > 2 * ks.scene.slack())
        return f + poseText(i, got[i]) + " differs from the reference's " + std::to_string(want[i].distance);
    }
  }
  return {};
}

void addDistanceCases(const AddCase& add) {
  const DistanceSceneKind scenes[] = {DistanceSceneKind::OctreeAndBreps, DistanceSceneKind::Octree,
                                      DistanceSceneKind::FilteredOctree, DistanceSceneKind::Breps,
                                      DistanceSceneKind::Empty,          DistanceSceneKind::OneVoxel};
  uint32_t seed = 1;
  for (DistanceSceneKind s : scenes)
    for (float cutoff : {0.3f, 1e6f}) {
      const uint32_t poses = s == DistanceSceneKind::Empty || s == DistanceSceneKind::OneVoxel ? 33 : 150;
      for (uint32_t leaf : {1u, 4u}) {
        const DistanceCase c{s, leaf, poses, 64, cutoff, seed++};
        add("distance",
            std::string(sceneName(s)) + " leaf " + std::to_string(leaf) + " " + std::to_string(poses) + " poses " +
                (cutoff > 1e5f ? "exact" : "cutoff 0.3"),
            [c](Device& d) { return runDistanceCase(d, c); });
      }
    }
  add("distance", "octree+breps one pose", [](Device& d) {
    return runDistanceCase(d, {DistanceSceneKind::OctreeAndBreps, 4, 1, 8192, 0.5f, 99});
  });
}

}  // namespace

HG_CONFORMANCE_FAMILY(distance, addDistanceCases);

}  // namespace hg

#include "host/capture/brep_capture.h"

#include <algorithm>
#include <chrono>
#include <future>

#include "engine/error.h"
#include "host/common/distribution.h"

namespace hg {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace

nlohmann::json CaptureResult::toJson() const {
  uint32_t obstacles = 0;
  for (const auto& f : brep.faces) obstacles += f.role == FaceRole::Obstacle;
  const Distribution ex = Distribution::of(extractMs);
  return {{"frames", frames},
          {"faces", brep.faces.size()},
          {"obstacle_faces", obstacles},
          {"error_bound_m", brep.errorBound},
          {"extract_ms", {{"p50", ex.p50}, {"p95", ex.p95}, {"max", ex.max}, {"mean", ex.mean},
                          {"fps_one_core", ex.mean > 0 ? 1000.0 / ex.mean : 0}}},
          {"load_ms", loadMs},
          {"fuse_ms", fuseMs},
          {"refine_ms", refineMs},
          {"align_ms", alignMs},
          {"total_ms", totalMs},
          {"fusion", {{"segments", fusion.segments}, {"matched", fusion.matched}, {"created", fusion.created},
                      {"joined", fusion.joined}, {"mean_correction_m", fusion.meanCorrection},
                      {"max_correction_m", fusion.maxCorrection}}},
          {"alignment", {{"floor", alignment.floorFound}, {"walls", alignment.walls}, {"yaw_quarter", alignment.yawQuarter},
                         {"robot_area_m2", {alignment.robotArea[0], alignment.robotArea[1], alignment.robotArea[2], alignment.robotArea[3]}},
                         {"floor_faces", alignment.floorFaces}, {"wall_faces", alignment.wallFaces},
                         {"robot_faces", alignment.robotFaces}, {"outside_faces", alignment.outsideFaces},
                         {"fine_shift_m", alignment.fineShift}, {"fine_yaw_deg", alignment.fineYawDeg},
                         {"fine_pairs", alignment.finePairs}}},
          {"pose_error_mm", {{"registered_mean", poseErrorMeanMm}, {"registered_max", poseErrorMaxMm},
                             {"tracked_mean", trackedErrorMeanMm}, {"tracked_max", trackedErrorMaxMm},
                             {"registered_per_frame", poseErrorMm}}}};
}

CaptureResult captureBrep(const DepthSweep& sweep, const Box3& cell, const RobotModel* robot, const std::vector<double>& q,
                          const CaptureOptions& o) {
  const auto t0 = Clock::now();
  if (sweep.size() == 0) throw InputError(sweep.dir + ": the sweep has no frames");
  std::vector<size_t> use;
  for (size_t i = 0; i < sweep.size(); i += std::max(1u, o.every)) {
    if (o.maxFrames && use.size() >= o.maxFrames) break;
    use.push_back(i);
  }
  CaptureResult res;
  BrepFusion fusion(o.fusion);
  // One extractor per intrinsics: a sweep has one sensor, but TUM sequences and hand-made
  // folders may mix sizes; they are checked per frame by the extractor.
  const PlaneExtractor extractor(sweep.cameras[use[0]], o.extraction);
  struct Extracted {
    FramePlanes planes;
    double loadMs = 0, extractMs = 0;
  };
  auto work = [&](size_t i) {
    Extracted e;
    auto t = Clock::now();
    const std::vector<float> depth = sweep.depth(i);
    e.loadMs = msSince(t);
    if (sweep.cameras[i].width != extractor.camera().width || sweep.cameras[i].height != extractor.camera().height)
      throw InputError(sweep.depthFiles[i] + ": frame size differs from the sweep's first frame");
    t = Clock::now();
    e.planes = extractor.extract(depth);
    e.extractMs = msSince(t);
    return e;
  };
  std::future<Extracted> next = std::async(std::launch::async, work, use[0]);
  for (size_t k = 0; k < use.size(); ++k) {
    Extracted e = next.get();
    if (k + 1 < use.size()) next = std::async(std::launch::async, work, use[k + 1]);
    res.loadMs += e.loadMs;
    res.extractMs.push_back(e.extractMs);
    const auto tf = Clock::now();
    fusion.addFrame(sweep.cameras[use[k]], e.planes);
    res.fuseMs += msSince(tf);
    if (o.progress) o.progress(uint32_t(k + 1), uint32_t(use.size()), fusion);
  }
  res.frames = uint32_t(use.size());
  auto t = Clock::now();
  fusion.refine(o.refineRounds);
  res.refineMs = msSince(t);
  res.fusion = fusion.stats();
  res.brep = fusion.model();
  res.brep.errorBound = o.errorBound;
  t = Clock::now();
  res.alignment = alignToCell(res.brep, cell, robot, q, o.alignment);
  res.alignMs = msSince(t);
  if (!sweep.truth.empty()) {
    double sr = 0, mr = 0, st = 0, mt = 0;
    const Eigen::Isometry3d T = res.alignment.trackerToWorld;
    for (size_t k = 0; k < use.size(); ++k) {
      const Eigen::Vector3d truth = sweep.truth[use[k]].center();
      const double er = ((T * fusion.pose(k)).translation() - truth).norm();
      const double et = ((T * cameraToWorld(sweep.cameras[use[k]])).translation() - truth).norm();
      res.poseErrorMm.push_back(1e3 * er);
      sr += er; mr = std::max(mr, er);
      st += et; mt = std::max(mt, et);
    }
    res.poseErrorMeanMm = 1e3 * sr / use.size();
    res.poseErrorMaxMm = 1e3 * mr;
    res.trackedErrorMeanMm = 1e3 * st / use.size();
    res.trackedErrorMaxMm = 1e3 * mt;
  }
  res.totalMs = msSince(t0);
  return res;
}

}  // namespace hg

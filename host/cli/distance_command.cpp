#include "host/cli/distance_command.h"
#include "host/cli/distance_kernel_check.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "engine/error.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/cli/sequence_replay.h"
#include "host/distance/distance_query.h"
#include "host/distance/fcl_peer.h"
#include "host/distance/path_certification.h"
#include "host/io/png.h"
#include "host/loop/ground_truth_separation.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/synth/capsule.h"

namespace hg {

using json = nlohmann::json;

CLI::App* addDistanceCommand(CLI::App& app, DistanceArgs& a) {
  auto* c = app.add_subcommand("distance",
                               "The robot's distance to the reconstruction (octree) and the static B-Reps: hierarchical "
                               "queries against brute force and the true geometry, speed and certified segments");
  c->add_option("--dataset", a.dataset, "Dataset folder (default: the embedded workcell at 960x540, cached)");
  c->add_option("--frame", a.frame, "Reconstruct up to this frame and query its snapshot (default: 79, or the last)")
      ->check(CLI::Range(0, 1 << 30));
  c->add_option("--poses", a.poses, "Random poses within the joint limits (besides the trajectory's)")
      ->check(CLI::Range(0u, 10000000u));
  c->add_option("--brute", a.brute, "Poses also checked by brute force over all leaf pairs (slow at depth 9)")
      ->check(CLI::Range(0u, 10000000u));
  c->add_option("--fcl", a.fcl, "Poses also queried with FCL 0.7 (OBBRSS links against an fcl::OcTree and the B-Rep mesh)")
      ->check(CLI::Range(0u, 10000000u));
  c->add_option("--lambda", a.lambda, "The speed heuristic's distance and the queries' cut-off (metres)")
      ->check(CLI::Range(1e-6, 100.0));
  c->add_option("--margin", a.margin,
                "The self-filter's margin around the arm (metres; default: one finest leaf's diagonal)")
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("--no-shadow", a.noShadow, "Keep the arm's shadow (space no camera sees past the arm) as obstacles");
  c->add_option("--shadow-reach", a.shadowReach, "How far from the arm its shadow is left out (metres)")
      ->check(CLI::Range(0.0, 2.0));
  c->add_option("--depth", a.depth, "Octree depth")->check(CLI::Range(1u, 11u));
  c->add_option("--silhouettes", a.silhouettes,
                "segment (the camera nodes, every frame up to --frame) or gt (the ground truth: one full update)")
      ->check(CLI::IsMember({"segment", "gt"}));
  c->add_option("--seed", a.seed, "Seed of the random poses");
  c->add_option("--backend", a.backend, "Backend of the reconstruction and of the batched distance kernel: cpu, vulkan or opencl");
  c->add_option("--preview", a.preview, "Write a PNG: camera 0's view at the frame, the closest pair of the frame's pose");
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

namespace {

double usSince(Clock::time_point t) { return std::chrono::duration<double, std::micro>(Clock::now() - t).count(); }

// Nearest rank, as Distribution does, for the p99 it lacks.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = size_t(std::ceil(p * double(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

json timesJson(const std::vector<double>& us) {
  return {{"count", us.size()}, {"median_us", percentile(us, 0.5)}, {"p99_us", percentile(us, 0.99)},
          {"max_us", us.empty() ? 0.0 : *std::max_element(us.begin(), us.end())}};
}

const char* sourceName(DistanceSource s) {
  return s == DistanceSource::Dynamic ? "octree" : s == DistanceSource::Static ? "b-rep" : "none";
}

void drawPreview(const std::string& path, const RgbImage& frame, const Camera& cam, const DistanceResult& r,
                 double lambda) {
  cv::Mat img(int(frame.height), int(frame.width), CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::Mat out = img.clone();
  Eigen::Vector2d pa, pb;
  const bool a = cam.project(r.pair.a, pa), b = cam.project(r.pair.b, pb);
  const int scale = std::max(1, int(frame.width / 480));
  if (r.source != DistanceSource::None && a && b) {
    const cv::Point ca(int(std::lround(pa.x())), int(std::lround(pa.y()))), cb(int(std::lround(pb.x())), int(std::lround(pb.y())));
    cv::line(out, ca, cb, cv::Scalar(255, 255, 0), 2 * scale);
    cv::circle(out, ca, 4 * scale, cv::Scalar(255, 140, 0), -1);
    cv::circle(out, cb, 4 * scale, cv::Scalar(255, 0, 255), -1);
  }
  char text[160];
  std::snprintf(text, sizeof text, "d = %.3f m (%s), speed %.2f", r.distance, sourceName(r.source),
                speedFactor(r.distance, lambda));
  cv::putText(out, text, cv::Point(8 * scale, 24 * scale), cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale, cv::Scalar(0, 0, 0),
              3 * scale);
  cv::putText(out, text, cv::Point(8 * scale, 24 * scale), cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale,
              cv::Scalar(255, 255, 255), scale);
  RgbImage png(frame.width, frame.height);
  std::copy(out.data, out.data + png.rgb.size(), png.rgb.begin());
  writePng(path, png);
}

}  // namespace

int runDistance(const DistanceArgs& a, const BackendOptions& backendOptions, int threads) {
  auto dev = requireDevice(parseBackend(a.backend), backendOptions);
  const std::string dir = a.dataset.empty() ? defaultDataset(threads) : a.dataset;
  const DatasetScene d = openDatasetScene(dir);
  const Dataset& ds = d.dataset;
  const RobotModel& robot = d.scene.robot;
  if (robot.dof() == 0) throw InputError(dir + ": the scene has no robot to query distances for");
  const uint32_t frame = a.frame >= 0 ? uint32_t(a.frame) : std::min(79u, ds.frameCount - 1);
  if (frame >= ds.frameCount)
    throw InputError("--frame " + std::to_string(frame) + " is past the dataset's last (" + std::to_string(ds.frameCount - 1) + ")");
  if (a.silhouettes == "gt" && !ds.hasGroundTruth) throw InputError(dir + ": --silhouettes gt needs ground truth (gt/)");

  // The snapshot: the reconstruction of frames 0..frame, as `reconstruct` makes it.
  ReconstructArgs ra;
  ra.depth = a.depth;
  ra.silhouettes = a.silhouettes;
  if (a.silhouettes == "gt") {  // perfect silhouettes need no agreement: the paper's rule, as reconstruct's reference
    ra.freeVotes = 1;
    ra.freeMajority = false;
  }
  auto t = Clock::now();
  Server server(*dev, reconstructWorkcell(d, ra, threads));
  std::shared_ptr<const Reconstruction> snap;
  {
    ProgressBar bar("reconstruct " + a.silhouettes, frame + 1);
    snap = replayTo(*dev, d, server, ra, frame, [&](uint32_t done) { bar.update(done); });
    bar.finish();
  }
  const double replayMs = msSince(t);
  const std::vector<double>& qSnap = ds.joints[frame].q;

  // The robot's masks at the snapshot's pose, as the server rendered them for the octree: what
  // the self-filter takes for the arm's shadow.
  SelfFilter filter;
  filter.robot = &robot;
  filter.q = qSnap;
  filter.margin = a.margin;
  if (!a.noShadow) {
    OcclusionPipeline masks(*dev, d.cameras, robot, server.workcell().robotMasks, nullptr, /*keepMasks=*/true,
                            MaskSource::Raster, /*pyramids=*/false);
    masks.run(qSnap);
    filter.cameras = d.cameras;
    for (size_t c = 0; c < d.cameras.size(); ++c) filter.masks.push_back(masks.mask(c));
    filter.reach = a.shadowReach;
  }
  t = Clock::now();
  auto octree = std::make_shared<const OctreeObstacles>(snap->octree(), filter);
  const double octreeMs = msSince(t);
  t = Clock::now();
  auto breps = std::make_shared<const BrepHierarchy>(d.obstacles(), SplitRule::MinOverlap);
  const double brepMs = msSince(t);
  auto brepsSah = std::make_shared<const BrepHierarchy>(d.obstacles(), SplitRule::Sah);
  std::unique_ptr<FclPeer> fcl;
  double fclBuildMs = 0;
  if (a.fcl) {
    t = Clock::now();
    const Vec3 cellSize = d.scene.cell.hi - d.scene.cell.lo;
    fcl = std::make_unique<FclPeer>(robot, octree.get(), breps.get(), cellSize.x() / double(1u << a.depth));
    fclBuildMs = msSince(t);
  }
  const ObstacleCounts& oc = octree->counts();
  std::printf("distance: %s, frame %u (t = %.2f s), %s silhouettes, depth %u, backend %s\n", dir.c_str(), frame,
              ds.joints[frame].time, a.silhouettes.c_str(), a.depth, a.backend.c_str());
  std::printf("  snapshot: %llu occupied + %llu unknown leaves as obstacles, %u-node hierarchy in %.0f ms "
              "(reconstruction %.1f s)\n",
              (unsigned long long)oc.occupiedLeaves, (unsigned long long)oc.unknownLeaves, unsigned(oc.nodes), octreeMs,
              replayMs / 1000);
  std::printf("  self-filter: %llu leaves or pieces (%.1f litres) around the arm at the frame's pose left out, %llu of them "
              "(%.1f litres) its shadow, reaching %.1f mm from it; d_dyn comes down by %.1f mm\n",
              (unsigned long long)oc.filteredLeaves, 1000 * oc.filteredVolume, (unsigned long long)oc.shadowLeaves,
              1000 * oc.shadowVolume, 1000 * oc.shadowDepth, 1000 * octree->margin());
  std::printf("  B-Reps: %zu faces, hierarchy in %.3f ms; children's overlap %.4f m^3 (min-overlap) vs %.4f m^3 (SAH)\n",
              breps->faceCount(), brepMs, breps->overlapVolume(), brepsSah->overlapVolume());

  // Poses: uniform within the joint limits, then every frame's pose of the trajectory.
  std::vector<std::vector<double>> poses;
  std::mt19937_64 rng(a.seed);
  for (uint32_t i = 0; i < a.poses; ++i) {
    std::vector<double> q;
    for (const DhJoint& j : robot.joints) q.push_back(std::uniform_real_distribution<double>(j.qMin, j.qMax)(rng));
    poses.push_back(std::move(q));
  }
  const size_t firstTrajectory = poses.size();
  for (const auto& row : ds.joints) poses.push_back(row.q);

  DistanceQuery dq(robot, octree, breps);
  DistanceQuery sah(robot, octree, brepsSah);
  DistanceQuery statics(robot, nullptr, breps);
  DistanceQuery dynamic(robot, octree, nullptr);
  const std::vector<Capsule> people = d.scene.capsulesAt(frame);
  std::vector<double> rebuildUs, exactUs, exactPositiveUs, cutUs, cutPositiveUs, collideUs, sahUs, bruteUs;
  std::vector<double> leafPairs, cutLeafPairs, hostCut;
  double maxDisagreement = 0, worstOverTruth = -std::numeric_limits<double>::infinity();
  std::vector<double> fclUs;
  double fclBelow = 0, fclAbove = 0;
  uint32_t fclDone = 0;
  uint32_t bruteDone = 0, notConservative = 0, overTruth = 0, dynamicNearest = 0, positive = 0;
  json perPose = json::array();
  ProgressBar bar("distance", poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    const auto& q = poses[i];
    t = Clock::now();
    dq.setPose(q);
    rebuildUs.push_back(usSince(t));
    t = Clock::now();
    const DistanceResult exact = dq.distance();
    const double eUs = usSince(t);
    t = Clock::now();
    const DistanceResult cut = dq.distance(a.lambda);
    const double cUs = usSince(t);
    t = Clock::now();
    const bool contact = dq.collides(0.0);
    collideUs.push_back(usSince(t));
    t = Clock::now();
    const DistanceResult viaSah = sah.distance(q);
    sahUs.push_back(usSince(t));
    exactUs.push_back(eUs);
    cutUs.push_back(cUs);
    hostCut.push_back(cut.distance);
    leafPairs.push_back(double(exact.counts.leafPairs));
    cutLeafPairs.push_back(double(cut.counts.leafPairs));
    if (exact.distance > 0) {
      ++positive;
      exactPositiveUs.push_back(eUs);
      cutPositiveUs.push_back(cUs);
    }
    if (exact.source == DistanceSource::Dynamic) ++dynamicNearest;
    if (viaSah.distance != exact.distance || contact != (exact.distance == 0))
      throw std::logic_error("distance: the SAH hierarchy or the collision query disagrees with the exact query");
    json pj = {{"pose", i < firstTrajectory ? "random" : "trajectory"},
               {"q", q},
               {"distance", exact.distance},
               {"source", sourceName(exact.source)},
               {"speed", speedFactor(cut.distance, a.lambda)},
               {"exact_us", eUs},
               {"cutoff_us", cUs},
               {"leaf_pairs", exact.counts.leafPairs},
               {"node_pairs", exact.counts.nodePairs},
               {"cutoff_node_pairs", cut.counts.nodePairs}};
    if (exact.source != DistanceSource::None)
      pj["nearest"] = {{"robot_point", {exact.pair.a.x(), exact.pair.a.y(), exact.pair.a.z()}},
                       {"obstacle_point", {exact.pair.b.x(), exact.pair.b.y(), exact.pair.b.z()}},
                       {"link", dq.robot().linkOf(exact.robotTriangle)}};
    if (fcl && fclDone < a.fcl) {
      t = Clock::now();
      const FclPeer::Result f = fcl->distance(q);
      fclUs.push_back(usSince(t));
      ++fclDone;
      // Against the exact distance before the self-filter's margin comes off: FCL's voxels hold
      // every obstacle leaf (a superset, up to a voxel diagonal nearer), so it may come out that
      // much below, never above.
      const double diff = std::max(0.0, f.distance) - exact.pair.distance;
      fclBelow = std::max(fclBelow, -diff);
      fclAbove = std::max(fclAbove, diff);
      pj["fcl"] = f.distance;
    }
    if (bruteDone < a.brute) {
      t = Clock::now();
      const DistanceResult brute = dq.bruteForce();
      bruteUs.push_back(usSince(t));
      ++bruteDone;
      maxDisagreement = std::max(maxDisagreement, std::abs(brute.distance - exact.distance));
      if (exact.distance > brute.distance) ++notConservative;
      pj["brute_force"] = brute.distance;
    }
    // The people are obstacles the octree stands for: its distance (d_dyn alone) must not exceed
    // theirs.
    if (!people.empty()) {
      const double dyn = dynamic.distance(q).distance;
      const double truth = trueCapsuleDistance(dynamic.robot(), people);
      worstOverTruth = std::max(worstOverTruth, dyn - truth);
      if (dyn > truth) ++overTruth;
      pj["octree_distance"] = dyn;
      pj["true_person_distance"] = truth;
    }
    perPose.push_back(std::move(pj));
    bar.update(i + 1);
  }
  bar.finish();

  // The trajectory's segments between consecutive frames, certified with the cut-off queries.
  const std::vector<double> radii = jointRadii(robot);
  CertifyOptions co;
  co.lambda = a.lambda;
  uint32_t certified = 0, contacts = 0, unresolved = 0, certQueries = 0;
  double minSpeed = 1;
  t = Clock::now();
  for (size_t f = 0; f + 1 < ds.joints.size(); ++f) {
    const SegmentCertificate c = certifySegment(
        ds.joints[f].q, ds.joints[f + 1].q, radii, [&](const std::vector<double>& q) { return dq.distance(q, a.lambda).distance; },
        co);
    certQueries += c.queries;
    if (c.verdict == SegmentCertificate::Verdict::Free) {
      ++certified;
      minSpeed = std::min(minSpeed, c.speed);
    } else if (c.verdict == SegmentCertificate::Verdict::Contact) {
      ++contacts;
    } else {
      ++unresolved;
    }
  }
  const double certMs = msSince(t);

  const DistanceKernelCheck kernelCheck = checkDistanceKernel(*dev, dq, poses, hostCut, a.lambda);
  const DistanceResult atFrame = dq.distance(qSnap);
  std::printf("  %zu poses (%u random, %zu of the trajectory), %u with d > 0; nearest obstacle in the octree for %u\n",
              poses.size(), a.poses, poses.size() - firstTrajectory, positive, dynamicNearest);
  std::printf("  %-28s %10s %10s %12s\n", "per pose, one thread", "median us", "p99 us", "leaf pairs");
  std::printf("  %-28s %10.2f %10.2f %12s\n", "robot hierarchy rebuild", percentile(rebuildUs, 0.5), percentile(rebuildUs, 0.99), "-");
  char label[64];
  std::snprintf(label, sizeof label, "cut-off %.2f m (d > 0)", a.lambda);
  std::printf("  %-28s %10.1f %10.1f %12.0f\n", label, percentile(cutPositiveUs, 0.5), percentile(cutPositiveUs, 0.99),
              percentile(cutLeafPairs, 0.5));
  std::printf("  %-28s %10.1f %10.1f %12.0f\n", "exact (d > 0)", percentile(exactPositiveUs, 0.5),
              percentile(exactPositiveUs, 0.99), percentile(leafPairs, 0.5));
  std::printf("  %-28s %10.1f %10.1f %12s\n", "exact (all)", percentile(exactUs, 0.5), percentile(exactUs, 0.99), "-");
  std::printf("  %-28s %10.1f %10.1f %12s\n", "collision (d <= 0)", percentile(collideUs, 0.5), percentile(collideUs, 0.99), "-");
  std::printf("  %-28s %10.1f %10.1f %12s\n", "exact, B-Reps split by SAH", percentile(sahUs, 0.5), percentile(sahUs, 0.99), "-");
  if (bruteDone)
    std::printf("  %-28s %10.0f %10.0f %12s\n", "brute force", percentile(bruteUs, 0.5), percentile(bruteUs, 0.99), "-");
  if (fclDone)
    std::printf("  %-28s %10.0f %10.0f %12s\n", "FCL 0.7 (OBBRSS vs OcTree)", percentile(fclUs, 0.5), percentile(fclUs, 0.99), "-");
  if (fclDone)
    std::printf("  FCL (%u poses, %zu voxels built in %.0f ms): up to %.4f m below hullgraph (its voxels are a superset), up "
                "to %.4f m above\n",
                fclDone, fcl->voxels(), fclBuildMs, fclBelow, fclAbove);
  std::printf("  against brute force (%u poses): largest difference %.3g m, hierarchical above brute force: %u\n", bruteDone,
              maxDisagreement, notConservative);
  printDistanceKernelCheck(kernelCheck, a.lambda);
  if (!people.empty())
    std::printf("  octree distance against the people's true geometry: above it on %u of %zu poses (largest excess %.4f m)\n", overTruth,
                poses.size(), std::max(0.0, worstOverTruth));
  char slowest[48] = "";
  if (certified) std::snprintf(slowest, sizeof slowest, " (slowest speed %.2f)", minSpeed);
  std::printf("  trajectory: %u of %zu segments certified free%s, %u in contact, %u unresolved; %u queries in %.0f ms\n",
              certified, ds.joints.size() - 1, slowest, contacts, unresolved, certQueries, certMs);
  std::printf("  frame %u's own pose: d = %.4f m (%s), speed %.2f\n", frame, atFrame.distance, sourceName(atFrame.source),
              speedFactor(atFrame.distance, a.lambda));
  if (atFrame.source == DistanceSource::Dynamic) {
    const Box3& leaf = octree->leaf(atFrame.obstacle);
    const Vec3 size = leaf.hi - leaf.lo;
    std::printf("    nearest leaf %.1f x %.1f x %.1f mm (%s) at (%.3f, %.3f, %.3f), robot point (%.3f, %.3f, %.3f)\n",
                1000 * size.x(), 1000 * size.y(), 1000 * size.z(),
                snap->octree().stateAt(0.5 * (leaf.lo + leaf.hi)) == OctState::Unknown ? "unknown" : "occupied",
                atFrame.pair.b.x(), atFrame.pair.b.y(), atFrame.pair.b.z(), atFrame.pair.a.x(), atFrame.pair.a.y(),
                atFrame.pair.a.z());
  }
  if (!a.preview.empty()) {
    drawPreview(a.preview, readDatasetFrame(ds, 0, frame), d.cameras[0], atFrame, a.lambda);
    std::printf("  wrote %s\n", a.preview.c_str());
  }
  json report = {
      {"dataset", dir},
      {"frame", frame},
      {"silhouettes", a.silhouettes},
      {"depth", a.depth},
      {"backend", a.backend},
      {"lambda", a.lambda},
      {"reconstruction_ms", replayMs},
      {"octree",
       {{"occupied_leaves", oc.occupiedLeaves},
        {"unknown_leaves", oc.unknownLeaves},
        {"hierarchy_nodes", oc.nodes},
        {"build_ms", octreeMs},
        {"self_filter",
         {{"margin", octree->margin()},
          {"leaves", oc.filteredLeaves},
          {"volume", oc.filteredVolume},
          {"split", oc.splitLeaves},
          {"shadow_leaves", oc.shadowLeaves},
          {"shadow_volume", oc.shadowVolume},
          {"shadow_depth", oc.shadowDepth},
          {"shadow_reach", a.noShadow ? 0.0 : a.shadowReach}}}}},
      {"breps",
       {{"faces", breps->faceCount()},
        {"build_ms", brepMs},
        {"overlap_volume_min_overlap", breps->overlapVolume()},
        {"overlap_volume_sah", brepsSah->overlapVolume()}}},
      {"times",
       {{"rebuild", timesJson(rebuildUs)},
        {"cutoff_positive", timesJson(cutPositiveUs)},
        {"exact_positive", timesJson(exactPositiveUs)},
        {"exact", timesJson(exactUs)},
        {"collision", timesJson(collideUs)},
        {"exact_sah", timesJson(sahUs)},
        {"brute_force", timesJson(bruteUs)},
        {"fcl", timesJson(fclUs)}}},
      {"fcl", {{"poses", fclDone}, {"voxels", fcl ? fcl->voxels() : 0}, {"build_ms", fclBuildMs}, {"most_below", fclBelow}, {"most_above", fclAbove}}},
      {"kernel", distanceKernelCheckJson(kernelCheck)},
      {"brute_force", {{"poses", bruteDone}, {"max_difference", maxDisagreement}, {"above_brute_force", notConservative}}},
      {"people", {{"poses_above_truth", overTruth}, {"largest_excess", std::max(0.0, worstOverTruth)}}},
      {"trajectory",
       {{"segments", ds.joints.size() - 1},
        {"certified", certified},
        {"contact", contacts},
        {"unresolved", unresolved},
        {"slowest_speed", certified ? json(minSpeed) : json(nullptr)},
        {"queries", certQueries},
        {"ms", certMs}}},
      {"frame_pose", {{"distance", atFrame.distance}, {"source", sourceName(atFrame.source)}}},
      {"poses", perPose}};
  writeReport(a.report, report);
  return notConservative || overTruth || kernelCheck.above ? 1 : 0;
}

}  // namespace hg

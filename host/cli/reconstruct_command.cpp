#include "host/cli/reconstruct_command.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "engine/disk_cache.h"
#include "engine/error.h"
#include "host/capture/brep_export.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/cli/remote_cameras.h"
#include "host/cli/sequence_replay.h"
#include "host/common/distribution.h"
#include "host/common/mask_ops.h"
#include "host/io/contact_sheet.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octomap_export.h"
#include "host/reconstruct/frame_work.h"
#include "host/reconstruct/miss_analysis.h"
#include "host/reconstruct/octree_accuracy.h"
#include "host/reconstruct/octree_export.h"
#include "host/segment/camera_node.h"
#include "host/segment/segment_eval.h"
#include "host/server/server.h"
#include "host/synth/dataset_scene.h"
#include "host/synth/synth_writer.h"

namespace hg {

namespace fs = std::filesystem;
using json = nlohmann::json;

void addNodeSegmentationOptions(CLI::App* c, ReconstructArgs& a) {
  c->add_option("--abstain-probability", a.abstainProbability,
                "A background pixel whose final foreground probability (after the spatial network) is at least this abstains (1: off)")
      ->check(CLI::Range(0.004, 1.0));
  c->add_option("--dark-level", a.darkLevel, "A background pixel with every channel below this abstains (0: off)")
      ->check(CLI::Range(0u, 255u));
  c->add_option("--clip-level", a.clipLevel,
                "A background pixel learned against a background with two channels at or above this abstains (256: off)")
      ->check(CLI::Range(1u, 256u));
  c->add_option("--abstain-distance", a.abstainDistance,
                "A background pixel farther than this (RGB levels) from every well-learned pattern abstains (0: off)")
      ->check(CLI::Range(0.0, 442.0));
  addBackgroundOptions(c, a.background);
  c->add_flag("--no-abstain", a.noAbstain, "Camera nodes vouch for every background pixel (no abstention)");
  c->add_option("--abstain-block", a.abstainBlock,
                "Grow each camera node's abstention to blocks of this many pixels before it is sent (default 2; 1: as "
                "segmented; fewer bytes on the wire, more unknown space)")
      ->check(CLI::IsMember({1u, 2u, 4u, 8u, 16u, 32u, 64u}));
}

uint32_t abstainBlockLevel(const ReconstructArgs& a) {
  uint32_t l = 0;
  while ((1u << l) < a.abstainBlock) ++l;
  return l;
}

std::vector<std::string> nodeSegmentationArgv(const ReconstructArgs& a) {
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  std::vector<std::string> v = {"--abstain-probability", num(a.abstainProbability), "--dark-level", std::to_string(a.darkLevel),
                                "--clip-level", std::to_string(a.clipLevel), "--abstain-distance", num(a.abstainDistance),
                                "--patterns", std::to_string(a.background.patterns), "--gain-tile",
                                std::to_string(a.background.tile), "--blend-weight", num(a.background.blendWeight)};
  if (a.noAbstain) v.push_back("--no-abstain");
  v.insert(v.end(), {"--abstain-block", std::to_string(a.abstainBlock)});
  if (a.background.compensation) v.push_back("--gain-compensation");
  if (a.background.events) v.push_back("--light-events");
  if (a.background.weightGateOwn) v.push_back("--weight-gate-own");
  return v;
}

namespace {
void addDistributedOptions(CLI::App* c, ReconstructArgs& a) {
  c->add_option("--codec", a.codec, "The camera nodes' compression of their pyramids on the wire: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  c->add_option("--pull-deadline-ms", a.pullDeadlineMs,
                "A camera that has not answered a pull by then abstains from the frame (default: 60000 in lockstep, 50 "
                "live)")
      ->check(CLI::Range(1.0, 600000.0));
  c->add_flag("--live", a.live,
              "Camera nodes at their own pace, at the dataset's frame rate on the wall clock: each pull takes the "
              "newest frame; a camera whose capture time is off it by more than --tolerance-ms abstains");
  c->add_option("--tolerance-ms", a.toleranceMs,
                "Live: capture times further apart than this are never combined as if simultaneous")
      ->check(CLI::Range(0.0, 1000.0));
}

void addReconstructOptions(CLI::App* c, ReconstructArgs& a);
}  // namespace

CLI::App* addReconstructCommand(CLI::App& app, ReconstructArgs& a) {
  auto* c = app.add_subcommand("reconstruct",
                               "Camera-node segmentation, robot occlusion and the octree of dynamic obstacles, frame by "
                               "frame, against the ground truth");
  addReconstructOptions(c, a);
  c->add_flag("--distributed", a.distributed,
              "Run each camera node as its own process on loopback and pull their results over ZeroMQ, in lockstep "
              "on dataset time (the same octree as in-process)");
  c->add_option("--node-delay", a.nodeDelays, "With --distributed --live: C:MS, camera C's node serves every result MS late");
  c->add_option("--inject-fault", a.faults,
                "With --distributed: kill:C@F (SIGKILL camera C's node before frame F), restart:C@F, stall:C@F "
                "(SIGSTOP), resume:C@F");
  return c;
}

CLI::App* addServerCommand(CLI::App& app, ReconstructArgs& a) {
  auto* c = app.add_subcommand("server",
                               "The reconstruction server alone: pull every frame from the camera nodes a rig file names "
                               "(hullgraph camera-node --lockstep), reconstruct and score as reconstruct does");
  c->add_option("--rig", a.rig,
                "Rig file (JSON): {\"cameras\": [{\"endpoint\": \"tcp://HOST:PORT\"}, ...]} in the dataset's camera order")
      ->required();
  addReconstructOptions(c, a);
  return c;
}

namespace {
void addReconstructOptions(CLI::App* c, ReconstructArgs& a) {
  c->add_option("--dataset", a.dataset, "Dataset folder (default: the default workcell at 960x540, generated once and cached)");
  c->add_option("--out", a.out, "Write octree.bt, octree.ply and preview.png here (default: hullgraph-reconstruct)");
  c->add_option("--backend", a.backend, "cpu, vulkan or opencl (camera nodes, occlusion and the octree)");
  // 11 at most: a whole cell's octree at depth 12 needs more nodes than the pool can number.
  c->add_option("--depth", a.depth, "Octree depth (9: 512 cells per axis; at most 11)")->check(CLI::Range(1, 11));
  c->add_option("--unknown-depth", a.unknownDepth,
                "Deepest level split only to resolve what no camera sees (default: depth - 2)")
      ->check(CLI::Range(0, 11));
  c->add_option("--static-breps", a.staticBreps,
                "Static obstacles in place of the scene's: a captured B-Rep (hullgraph capture's .json, its conservative "
                "copy) or an OBJ of polygon faces");
  c->add_option("--static-depth", a.staticDepth, "Depth of the static occlusion octree (default: min(depth, 8))")
      ->check(CLI::Range(1, 11));
  c->add_option("--silhouettes", a.silhouettes,
                "segment (the camera nodes), gt (the ground truth grown by a pixel), or a peer's masks through the same "
                "server: mog2, mog2-vtN, knn, cnt, gsoc (OpenCV, no abstention)");
  c->add_option("--frames", a.frames, "Only the first N frames")->check(CLI::Range(1u, 10000000u));
  c->add_option("--preview-frame", a.previewFrame, "Frame of preview.png and octree.ply (default: the last)")->check(CLI::Range(0, 10000000));
  c->add_flag("--full-update", a.fullUpdate, "Check every node every frame (the baseline of the incremental update)");
  c->add_flag("--explain-misses", a.explainMisses,
              "For every ground-truth voxel that comes out free: the camera that freed it and why its pixels were "
              "background (slower: reads back each camera's model on such frames)");
  c->add_option("--free-votes", a.freeVotes,
                "k: a node is free when k cameras see it all background, or all that see it when fewer do (1: the "
                "paper's rule; default 2)")
      ->check(CLI::Range(1u, 32u));
  c->add_flag("--free-majority,!--no-free-majority", a.freeMajority,
              "A node is free only when its free votes also outnumber the cameras that see foreground on it "
              "(default; --no-free-majority: k free votes suffice)");
  c->add_flag("--fail-on-false-negative", a.failOnFalseNegative,
              "Exit 1 if any ground-truth occupied voxel comes out free after start-up (always so with --silhouettes gt)");
  c->add_option("--node-budget", a.nodeBudget,
                "Nodes the octree may check per frame before it stops refining, leaving the rest coarse: occupied "
                "or unknown, never free (0: no limit; kernels/octree/octree.h)");
  c->add_option("--frame-budget-ms", a.frameBudgetMs,
                "A target for the octree's time per frame, met by a node budget sized from the last frames' cost "
                "(0: none; host/server/frame_budget.h)")
      ->check(CLI::Range(0.0, 1e6));
  addNodeSegmentationOptions(c, a);
  addDistributedOptions(c, a);
  c->add_option("--report", a.report, "Write a JSON report to FILE");
}
}  // namespace

int runReconstruct(const ReconstructArgs& a, const BackendOptions& backendOptions, int threads) {
  const auto wall = Clock::now();
  // A peer (OpenCV's subtractors) in place of the camera nodes: the same server, votes and
  // scoring, so the trade-off tables put them side by side. makePeer refuses an unknown name.
  const bool peerSil = a.silhouettes != "gt" && a.silhouettes != "segment";
  if (peerSil) makePeer(a.silhouettes);
  // The camera nodes as processes, pulled over the network (remote_cameras.h).
  const bool remote = a.distributed || !a.rig.empty();
  if (remote && peerSil) throw InputError("camera node processes run segment or gt silhouettes, not " + a.silhouettes);
  if (!remote && (a.live || !a.nodeDelays.empty() || !a.faults.empty()))
    throw InputError("--live, --node-delay and --inject-fault need camera node processes (--distributed, or server --rig)");
  if (!a.distributed && (!a.nodeDelays.empty() || !a.faults.empty()))
    throw InputError("--node-delay and --inject-fault act on the nodes --distributed starts");
  auto dev = requireDevice(parseBackend(a.backend), backendOptions);
  const OutputFolder outputFolder(a.out);
  const std::string dir = a.dataset.empty() ? defaultDataset(threads) : a.dataset;
  DatasetScene d = openDatasetScene(dir);
  if (!a.staticBreps.empty()) d.staticOverride = readStaticBreps(a.staticBreps);
  if (!a.rig.empty()) {
    // The rig file's calibrations, where it gives them, are the server's cameras: a node whose
    // own differs is refused by its calibration id.
    const RigFile rig = readRigFile(a.rig, d.cameras);
    for (size_t c = 0; c < d.cameras.size(); ++c)
      if (rig.calibrations[c]) d.cameras[c] = *rig.calibrations[c];
  }
  const Dataset& ds = d.dataset;
  const Scene& scene = d.scene;
  const std::vector<Camera>& cams = d.cameras;
  const bool gtSil = a.silhouettes == "gt";
  if (gtSil && !ds.hasGroundTruth) throw InputError(dir + ": --silhouettes gt needs a dataset with ground truth (gt/)");
  if (a.explainMisses && (gtSil || peerSil || remote || !ds.hasGroundTruth))
    throw InputError("--explain-misses needs the camera nodes' silhouettes and a dataset with ground truth");
  const uint32_t frames = a.frames ? std::min(a.frames, ds.frameCount) : ds.frameCount;
  const uint32_t previewFrame = a.previewFrame >= 0 ? uint32_t(a.previewFrame) : frames - 1;
  if (previewFrame >= frames) throw InputError("--preview-frame " + std::to_string(previewFrame) + " is past the last frame");
  const size_t nc = cams.size();
  {
    // Measured on the default sequence (bench/README.md, "hostile inputs"): peak memory grows
    // with the octree's surface, about 2.5 KiB per 4^depth, plus the scoring grid (a bit per
    // finest cell) and some 16 bytes per camera pixel for frames, masks and pyramids.
    const uint64_t octree = uint64_t(2560) << (2 * a.depth);
    const uint64_t grid = ds.hasGroundTruth ? (uint64_t(1) << (3 * a.depth)) / 8 : 0;
    uint64_t pixels = 0;
    for (const auto& c : cams) pixels += uint64_t(c.width) * c.height;
    requireMemory(octree + grid + 16 * pixels, "reconstruct at --depth " + std::to_string(a.depth),
                  "2.5 KiB x 4^depth for the octree, depth^3 bits for scoring, 16 bytes per camera pixel");
  }

  // Once per rig: the static occlusion octree of the B-Reps, then the server.
  auto t = Clock::now();
  const uint32_t staticDepth = a.staticDepth ? a.staticDepth : std::min(a.depth, 8u);
  const Workcell wc = reconstructWorkcell(d, a, threads);
  const double staticMs = msSince(t);
  Server server(*dev, wc);

  // The camera nodes: each takes its frame and the arm's mask at the frame's pose (rendered on
  // the camera side, as the server's own masks are) and makes the silhouette's pyramid.
  const SegmentOptions segOpt = reconstructSegmentOptions(scene, a);
  const bool abstain = !gtSil && !peerSil && !a.noAbstain;
  std::vector<std::unique_ptr<CameraNode>> nodes;
  std::unique_ptr<OcclusionPipeline> cameraMasks;
  std::vector<std::unique_ptr<PeerSubtractor>> peers;
  std::vector<std::vector<uint8_t>> peerMasks(nc);
  std::vector<QuadtreePyramid> peerPyramids(nc);
  if (peerSil)
    for (size_t c = 0; c < nc; ++c) peers.push_back(makePeer(a.silhouettes));
  std::unique_ptr<RemoteCameras> remoteCams;
  std::vector<std::vector<uint8_t>> remoteMasks(nc);
  if (remote) remoteCams = std::make_unique<RemoteCameras>(a, dir, cams, ds.joints);
  if (!gtSil && !peerSil && !remote) {
    cameraMasks = std::make_unique<OcclusionPipeline>(*dev, cams, scene.robot, wc.robotMasks, nullptr, /*keepMasks=*/true,
                                                      MaskSource::Raster, /*pyramids=*/false);
    CameraNodeOutputs out;
    out.silhouette = true;
    out.bnnProbability = a.explainMisses;
    out.frame = a.explainMisses;  // the misses are explained against the frame the model saw
    out.abstention = abstain;
    for (const auto& c : cams) nodes.push_back(std::make_unique<CameraNode>(*dev, c.width, c.height, segOpt, true, out));
  }
  std::vector<QuadtreePyramid> gtPyramids(nc), coarseAbstain(nc);
  // The same frames from ground-truth silhouettes, beside the camera nodes' run: what they leave
  // unknown is what no segmentation could resolve (out of view, behind the arm or a static
  // obstacle), so only the unknown volume beyond it counts as excess.
  std::unique_ptr<Server> gtServer;
  if (!gtSil && ds.hasGroundTruth) {
    Workcell reference = wc;
    reference.freeVotes = 1;  // the paper's rule: ground-truth silhouettes need no agreement
    reference.freeMajority = false;
    reference.nodeBudget = 0;
    reference.frameBudgetMs = 0;  // the whole tree: what a coarse frame leaves unknown counts as excess
    gtServer = std::make_unique<Server>(*dev, reference);
  }

  json perFrame = json::array();
  double segMs = 0, maskMs = 0, serverMs = 0, levelsMs = 0, robotMs = 0, maxFn = 0, maxFnAll = 0, iouSum = 0, excessSum = 0;
  uint64_t visited = 0, kept = 0, submits = 0, extra = 0, indirect = 0;
  uint32_t scored = 0, framesWithFn = 0;
  std::vector<uint32_t> fnFrames;
  MissTally misses;
  std::vector<RgbImage> previewImages(nc);
  std::vector<std::vector<uint8_t>> previewSil(nc), previewOct(nc), previewAbstain(nc);
  double abstainShareSum = 0, unknownExcessSum = 0, occupiedExcessSum = 0;
  // Per frame after start-up, for the tail (issue 16): the server's time, the octree levels' time
  // and the nodes checked; summed over those frames, where the work went (frame_work.h): nodes
  // by level, cause and camera, and the changed pixels behind them.
  std::vector<double> serverMsFrames, levelsMsFrames, visitedFrames;
  FrameWork runWork;
  std::vector<PixelChanges> runPixels(nc);
  std::vector<std::vector<uint8_t>> prevSil(nc), prevRobot(nc);
  std::vector<std::string> camNames(nc);
  for (size_t c = 0; c < nc; ++c) camNames[c] = cams[c].name;
  std::vector<std::pair<double, uint32_t>> slowest;  // (server ms, frame)
  std::vector<uint32_t> coarseFrames;  // frames the node budget left coarse
  // The silhouettes' person pixels against the ground truth after start-up (all cameras), and
  // the lowest recall of any camera on a frame with a person clearly in its view.
  SegmentScore segScore;
  double minRecall = 1.0;
  int minRecallFrame = -1, minRecallCamera = -1;
  size_t plyBoxes = 0;
  OctomapExport bt;
  std::printf("%6s %9s %9s %9s %9s %8s %9s %9s %9s %7s\n", "frame", "seg ms", "server ms", "levels ms", "visited", "kept",
              "occ m^3", "unkn m^3", "FN m^3", "IoU");
  ProgressBar bar("reconstruct " + a.backend, frames);
  // Live (camera nodes at their own pace): a step is a pull, and its frame is the newest one the
  // cameras agree on in time (remote_cameras.h); otherwise step and frame are the same.
  const bool live = remoteCams && a.live;
  uint32_t steps = 0;
  for (uint32_t step = 0; step < frames; ++step) {
    uint32_t f = step;
    if (live) {
      const int64_t got = remoteCams->pullLive();
      if (got < 0) {
        --step;  // no camera had a frame in time: nothing to reconstruct
        continue;
      }
      f = uint32_t(got);
    } else if (remoteCams) {
      remoteCams->pull(f);
    }
    ++steps;
    const std::vector<double>& q = ds.joints[f].q;
    double masks = 0, seg = 0;
    if (cameraMasks) {
      t = Clock::now();
      cameraMasks->run(q);
      masks = msSince(t);
    }
    FrameInputs in;
    in.fullUpdate = a.fullUpdate;
    in.cameras.resize(nc);
    FrameInputs gtIn;
    gtIn.cameras.resize(nc);
    double abstainedPixels = 0, allPixels = 0;
    std::vector<PixelChanges> framePixels(nc);
    for (size_t c = 0; c < nc; ++c) {
      // A server pulling from camera nodes reads no frames (only the preview's).
      const RgbImage img = !remoteCams || f == previewFrame ? readDatasetFrame(ds, uint32_t(c), f) : RgbImage{};
      const std::vector<uint8_t>* silMask;
      std::vector<uint8_t> person, grown;
      if (ds.hasGroundTruth) person = readGtMask(ds, uint32_t(c), f, "person");
      if (gtSil || gtServer) {
        grown = growMask(person, cams[c].width, cams[c].height);
        t = Clock::now();
        rebuildPyramid(gtPyramids[c], grown.data(), cams[c], steps == 1);
        if (gtSil) seg += msSince(t);
        gtIn.cameras[c].silhouette = &gtPyramids[c];
      }
      if (remoteCams) {
        // What the node sent: an absent camera abstains, and counts as seeing nothing here.
        in.cameras[c].silhouette = remoteCams->silhouette(c);
        in.cameras[c].abstain = remoteCams->abstain(c);
        if (in.cameras[c].silhouette)
          in.cameras[c].silhouette->mask(remoteMasks[c]);
        else
          remoteMasks[c].assign(size_t(cams[c].width) * cams[c].height, 0);
        silMask = &remoteMasks[c];
        if (in.cameras[c].abstain) {
          const std::vector<uint8_t> m = in.cameras[c].abstain->mask();
          abstainedPixels += double(std::count_if(m.begin(), m.end(), [](uint8_t v) { return v != 0; }));
          if (f == previewFrame) previewAbstain[c] = m;
        }
      } else if (gtSil) {
        in.cameras[c].silhouette = &gtPyramids[c];
        silMask = &grown;
      } else if (peerSil) {
        t = Clock::now();
        peers[c]->apply(img.rgb.data(), cams[c].width, cams[c].height, peerMasks[c]);
        rebuildPyramid(peerPyramids[c], peerMasks[c].data(), cams[c], steps == 1);
        seg += msSince(t);
        in.cameras[c].silhouette = &peerPyramids[c];
        silMask = &peerMasks[c];
      } else {
        t = Clock::now();
        nodes[c]->step(img.rgb.data(), cameraMasks->mask(c).data());
        seg += msSince(t);
        in.cameras[c].silhouette = &nodes[c]->pyramid();
        if (abstain) {
          if (a.abstainBlock > 1) {
            coarseAbstain[c] =
                nodes[c]->abstentionPyramid().coarsened(abstainBlockLevel(a), steps > 1 ? &coarseAbstain[c] : nullptr);
            in.cameras[c].abstain = &coarseAbstain[c];
          } else {
            in.cameras[c].abstain = &nodes[c]->abstentionPyramid();
          }
          const std::vector<uint8_t> m = a.abstainBlock > 1 ? coarseAbstain[c].mask() : nodes[c]->abstention();
          abstainedPixels += double(std::count_if(m.begin(), m.end(), [](uint8_t v) { return v != 0; }));
        }
        silMask = &nodes[c]->silhouette();
      }
      allPixels += double(cams[c].width) * cams[c].height;
      if (!person.empty() && f >= segOpt.trainingFrames) {
        SegmentScore sc;
        sc.add(silMask->data(), person.data(), nullptr, person.size());
        segScore.add(sc);
        // Clearly in view: 0.2 % of the image, as `segment` counts it.
        if (sc.tp + sc.fn > person.size() / 500 && sc.recall() < minRecall) {
          minRecall = sc.recall();
          minRecallFrame = int(f);
          minRecallCamera = int(c);
        }
      }
      {
        static const std::vector<uint8_t> noRobot;
        const std::vector<uint8_t>& robotMask = cameraMasks ? cameraMasks->mask(c) : noRobot;
        framePixels[c] = pixelChanges(prevSil[c], *silMask, prevRobot[c], robotMask, cams[c].width, cams[c].height);
        prevSil[c] = *silMask;
        prevRobot[c] = robotMask;
      }
      in.cameras[c].captureTime = gtIn.cameras[c].captureTime = ds.joints[f].time;
      in.cameras[c].q = gtIn.cameras[c].q = q;
      if (remoteCams && in.cameras[c].silhouette) {
        // The pose and time the node's result belongs to.
        in.cameras[c].captureTime = remoteCams->message(c).captureTime;
        in.cameras[c].q = remoteCams->message(c).q;
      }
      if (f == previewFrame) {
        previewImages[c] = img;
        previewSil[c] = *silMask;
        if (abstain && !remoteCams) previewAbstain[c] = a.abstainBlock > 1 ? coarseAbstain[c].mask() : nodes[c]->abstention();
      }
    }
    const std::shared_ptr<const Reconstruction> rec = server.step(in);
    const OctreeStats& st = rec->stats();
    const ServerTimings& tm = rec->timings();
    json row = {{"frame", f},
                {"segmentation_ms", seg},
                {"camera_masks_ms", masks},
                {"server_ms", tm.stepMs},
                {"robot_masks_device_ms", tm.robotDeviceMs},
                {"octree_levels_ms", tm.octreeDeviceMs},
                {"octree_check_scan_emit_ms", {tm.octreeCheckMs, tm.octreeScanMs, tm.octreeEmitMs}},
                {"snapshot_ms", tm.snapshotMs},
                {"submits", tm.submits},
                {"extra_transfers", tm.extraTransfers},
                {"visited", st.visited},
                {"kept", st.kept},
                {"changed", st.changed},
                {"leaves", st.leaves},
                {"nodes", st.nodes},
                {"occupied_m3", st.occupiedVolume},
                {"unknown_m3", st.unknownVolume},
                {"coarse_depth", st.coarseDepth},
                {"node_budget", tm.nodeBudget},
                {"abstained_share", allPixels ? abstainedPixels / allPixels : 0.0}};
    if (remoteCams) row["transport"] = remoteCams->frameJson();
    {
      const OctreeTreeHeader header = octreeHeader(rec->octree().words());
      const FrameWork work = FrameWork::fromHeader(header, a.depth);
      json levels = json::array();
      for (const LevelWork& l : work.levels) levels.push_back({l.checked, l.kept, l.changed});
      row["levels_checked_kept_changed"] = std::move(levels);
      row["work"] = work.toJson(camNames, false);
      json px = json::object();
      for (size_t c = 0; c < nc; ++c) px[camNames[c]] = framePixels[c].toJson();
      row["changed_pixels"] = std::move(px);
      if (f >= segOpt.trainingFrames) {
        runWork += work;
        for (size_t c = 0; c < nc; ++c) runPixels[c] += framePixels[c];
        if (st.coarseDepth) coarseFrames.push_back(f);
        serverMsFrames.push_back(tm.stepMs);
        levelsMsFrames.push_back(tm.octreeDeviceMs);
        visitedFrames.push_back(double(st.visited));
        slowest.push_back({tm.stepMs, f});
      }
    }
    double unknownExcess = 0;
    if (gtServer) {
      const double gtUnknown = gtServer->step(gtIn)->stats().unknownVolume;
      unknownExcess = std::max(0.0, st.unknownVolume - gtUnknown);
      row["unknown_gt_m3"] = gtUnknown;
      row["unknown_excess_m3"] = unknownExcess;
    }
    double fn = -1, iou = -1;
    if (ds.hasGroundTruth) {
      const OccupancyGrid truth = groundTruthOccupancy(scene.capsulesAt(f), scene.cell, 1u << a.depth);
      const OctreeAccuracy acc = octreeAccuracy(rec->octree(), truth);
      fn = acc.falseNegativeVolume();
      iou = acc.iou();
      row["truth_m3"] = acc.truth * acc.voxelVolume;
      row["false_negative_m3"] = fn;
      row["iou"] = iou;
      row["occupied_excess_m3"] = acc.excessVolume();
      row["excess_m3"] = acc.excessVolume() + unknownExcess;
      maxFnAll = std::max(maxFnAll, fn);
      if (f >= segOpt.trainingFrames && acc.truth > 0) {
        maxFn = std::max(maxFn, fn);
        if (acc.truthFree) {
          ++framesWithFn;
          fnFrames.push_back(f);
        }
        if (a.explainMisses && acc.truthFree) {
          std::vector<std::vector<uint8_t>> person(nc), models(nc);
          std::vector<MissCameraView> views(nc);
          for (size_t c = 0; c < nc; ++c) {
            person[c] = readGtMask(ds, uint32_t(c), f, "person");
            models[c] = nodes[c]->model();
            views[c] = {&cams[c], nodes[c]->frame().data(), person[c].data(), nodes[c]->silhouette().data(),
                        nodes[c]->bnnProbability().data(), cameraMasks->mask(c).data(), models[c].data(),
                        segOpt.patterns};
          }
          misses.add(analyseMisses(rec->octree(), truth, views));
        }
        iouSum += iou;
        excessSum += acc.excessVolume() + unknownExcess;
        occupiedExcessSum += acc.excessVolume();
        unknownExcessSum += unknownExcess;
        abstainShareSum += allPixels ? abstainedPixels / allPixels : 0.0;
        ++scored;
      }
    }
    perFrame.push_back(row);
    segMs += seg;
    maskMs += masks;
    serverMs += tm.stepMs;
    levelsMs += tm.octreeDeviceMs;
    robotMs += tm.robotDeviceMs;
    visited += st.visited;
    kept += st.kept;
    submits += tm.submits;
    extra += tm.extraTransfers;
    indirect += tm.indirectReadbacks;
    if (f % 8 == 0 || f + 1 == frames)
      std::printf("%6u %9.1f %9.1f %9.1f %9llu %8llu %9.3f %9.3f %9.5f %7.3f\n", f, seg + masks, tm.stepMs, tm.octreeDeviceMs,
                  (unsigned long long)st.visited, (unsigned long long)st.kept, st.occupiedVolume, st.unknownVolume, fn, iou);
    if (f == previewFrame) {
      for (size_t c = 0; c < nc; ++c) previewOct[c] = projectOccupied(rec->octree(), cams[c]);
      plyBoxes = writeOccupiedPly(rec->octree(), (fs::path(a.out) / "octree.ply").string());
      bt = writeOctomapBt(rec->octree(), (fs::path(a.out) / "octree.bt").string());
    }
    bar.update(f + 1);
    if (live && f + 1 >= frames) break;
  }
  bar.finish();

  // preview.png: every camera at the preview frame, silhouette red, abstentions yellow, the
  // occupied octree's projection tinted blue.
  std::vector<SheetTile> tiles;
  for (size_t c = 0; c < nc; ++c) {
    SheetTile tile{&previewImages[c], {{&previewOct[c], {40, 90, 255}, 0.35f, false}, {&previewSil[c], {255, 40, 40}, 0.5f, false}}};
    if (!previewAbstain[c].empty()) tile.overlays.push_back({&previewAbstain[c], {255, 220, 0}, 0.45f, false});
    tiles.push_back(std::move(tile));
  }
  writePng((fs::path(a.out) / "preview.png").string(), contactSheet(tiles, 480));

  const double n = steps;
  std::printf("reconstruct: %s, %zu cameras %ux%u, %u frames, octree depth %u, silhouettes %s, backend %s\n", dir.c_str(), nc,
              cams[0].width, cams[0].height, frames, a.depth, a.silhouettes.c_str(), a.backend.c_str());
  std::printf("  per frame: camera nodes %.1f ms (%.1f ms per camera, their robot masks included), server %.1f ms "
              "(robot masks %.1f ms and octree levels %.1f ms on the device), %.0f nodes checked, %.0f subtrees kept, "
              "%.2f submissions\n",
              (segMs + maskMs) / n, (segMs + maskMs) / n / nc, serverMs / n, robotMs / n, levelsMs / n, visited / n, kept / n,
              submits / n);
  std::printf("  once: static occlusion octree depth %u in %.0f ms\n", staticDepth, staticMs);
  const Distribution serverDist = Distribution::of(serverMsFrames), levelsDist = Distribution::of(levelsMsFrames),
                     visitedDist = Distribution::of(visitedFrames);
  std::sort(slowest.begin(), slowest.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  slowest.resize(std::min<size_t>(slowest.size(), 5));
  std::string slowestText;
  json slowestJson = json::array();
  for (const auto& [ms, fr] : slowest) {
    slowestText += (slowestText.empty() ? "" : ", ") + std::to_string(fr) + " (" + std::to_string(int(std::lround(ms))) + " ms)";
    slowestJson.push_back({{"frame", fr}, {"server_ms", ms}});
  }
  if (serverDist.count)
    std::printf("  after start-up (%zu frames): server p50 %.1f / p95 %.1f / max %.1f ms, octree levels p50 %.1f / p95 %.1f "
                "/ max %.1f ms, nodes checked p50 %.0f / p95 %.0f / max %.0f; slowest frames %s\n",
                serverDist.count, serverDist.p50, serverDist.p95, serverDist.max, levelsDist.p50, levelsDist.p95,
                levelsDist.max, visitedDist.p50, visitedDist.p95, visitedDist.max, slowestText.c_str());
  if (serverDist.count && (a.nodeBudget || a.frameBudgetMs > 0 || !coarseFrames.empty()))
    std::printf("  frames left coarse by the node budget (%u%s): %zu of %zu\n", a.nodeBudget,
                a.frameBudgetMs > 0 ? (", sized for " + std::to_string(int(std::lround(a.frameBudgetMs))) + " ms").c_str() : "",
                coarseFrames.size(), serverDist.count);
  json levelJson = json::array();
  runWork.levels.resize(a.depth + 1);
  for (uint32_t d = 0; d <= a.depth; ++d) {
    const LevelWork& l = runWork.levels[d];
    levelJson.push_back({{"depth", d},
                         {"checked", l.checked},
                         {"kept", l.kept},
                         {"changed", l.changed},
                         {"checked_per_frame", serverDist.count ? double(l.checked) / double(serverDist.count) : 0.0}});
  }
  // Where the work went, per frame after start-up (issue 16's cause breakdown).
  const double workFrames = double(std::max<size_t>(1, serverDist.count));
  json pixelsJson = json::object();
  for (size_t c = 0; c < nc; ++c) pixelsJson[camNames[c]] = runPixels[c].toJson(workFrames);
  if (serverDist.count) {
    const LevelWork t = runWork.total();
    std::printf("  work per frame after start-up: %.0f nodes checked (%.0f for a change, %.0f new), splits for a mixed "
                "vote %.0f, for visibility %.0f, not made for freeing nothing %.0f; voting settled early on %.0f\n",
                double(t.checked) / workFrames, double(t.checked - t.fresh) / workFrames, double(t.fresh) / workFrames,
                double(t.splitMixed) / workFrames, double(t.splitVisibility) / workFrames, double(t.pruned) / workFrames,
                double(t.early) / workFrames);
  }
  std::string fnRanges;
  for (size_t i = 0; i < fnFrames.size(); ++i) {
    size_t j = i;
    while (j + 1 < fnFrames.size() && fnFrames[j + 1] == fnFrames[j] + 1) ++j;
    fnRanges += (fnRanges.empty() ? "" : ",") + std::to_string(fnFrames[i]) +
                (j > i ? "-" + std::to_string(fnFrames[j]) : "");
    i = j;
  }
  if (scored) {
    std::printf("  accuracy after start-up (%u frames): false-negative volume max %.6f m^3, IoU mean %.3f, excess %.3f m^3 "
                "(occupied %.3f + unknown beyond ground-truth silhouettes' %.3f)\n",
                scored, maxFn, iouSum / scored, excessSum / scored, occupiedExcessSum / scored, unknownExcessSum / scored);
    if (abstain)
      std::printf("  camera nodes abstained on %.2f %% of their pixels (rules: foreground probability >= %.3f, "
                  "background's channels all < %u or two >= %u)\n",
                  100.0 * abstainShareSum / scored, segOpt.abstainProbability, segOpt.darkLevel, segOpt.clipLevel);
    std::printf("  frames with a false negative: %u of %u%s%s\n", framesWithFn, scored, fnRanges.empty() ? "" : ": ",
                fnRanges.c_str());
    std::printf("  silhouettes' person pixels: precision %.4f, recall %.4f, F %.4f; lowest recall %.4f (%s, frame %d)\n",
                segScore.precision(), segScore.recall(), segScore.fMeasure(), minRecall,
                minRecallCamera >= 0 ? cams[size_t(minRecallCamera)].name.c_str() : "-", minRecallFrame);
  }
  json missJson = json::array();
  if (a.explainMisses && misses.total()) {
    std::printf("  where the false negatives come from (%llu voxel-frames over %llu frames):\n%s",
                (unsigned long long)misses.total(), (unsigned long long)misses.frames, formatMissTable(misses, cams).c_str());
    for (size_t k = 0; k < size_t(MissCause::Count); ++k)
      for (size_t c = 0; c < misses.voxels.size(); ++c)
        if (misses.voxels[c][k])
          missJson.push_back({{"cause", missCauseName(MissCause(k))},
                              {"camera", c < nc ? cams[c].name : std::string()},
                              {"voxel_frames", misses.voxels[c][k]},
                              {"litre_frames", misses.voxels[c][k] * misses.voxelVolume * 1e3}});
  }
  if (remoteCams) std::printf("%s", remoteCams->summary().c_str());
  std::printf("wrote %s/octree.bt (OctoMap, %.4f m, %zu nodes), octree.ply (%zu boxes), both of frame %u, and preview.png\n",
              a.out.c_str(), bt.resolution, bt.nodes, plyBoxes, previewFrame);
  writeReport(a.report, {{"dataset", dir},
                         {"backend", a.backend},
                         {"device", deviceJson(dev->info())},
                         {"depth", a.depth},
                         {"unknown_depth", server.unknownDepth()},
                         {"free_votes", a.freeVotes},
                         {"free_majority", a.freeMajority},
                         {"static_depth", staticDepth},
                         {"silhouettes", a.silhouettes},
                         {"frames", frames},
                         {"static_occlusion_ms", staticMs},
                         {"mean_ms",
                          {{"segmentation", segMs / n},
                           {"camera_masks", maskMs / n},
                           {"server", serverMs / n},
                           {"robot_masks_device", robotMs / n},
                           {"octree_levels", levelsMs / n}}},
                         {"after_startup",
                          {{"server_ms", serverDist.toJson()},
                           {"octree_levels_ms", levelsDist.toJson()},
                           {"nodes_checked", visitedDist.toJson()},
                           {"slowest_frames", slowestJson},
                           {"node_budget", a.nodeBudget},
                           {"frame_budget_ms", a.frameBudgetMs},
                           {"coarse_frames", coarseFrames},
                           {"levels", levelJson},
                           {"work_per_frame", runWork.toJson(camNames, true, workFrames)},
                           {"changed_pixels_per_frame", pixelsJson}}},
                         {"host_waits",
                          {{"submits_per_frame", submits / n},
                           {"extra_transfers", extra},
                           {"indirect_readbacks_per_frame", indirect / n}}},
                         {"accuracy",
                          {{"scored_frames", scored},
                           {"max_false_negative_m3", maxFn},
                           {"max_false_negative_m3_all_frames", maxFnAll},
                           {"frames_with_false_negative", framesWithFn},
                           {"false_negative_frames", fnFrames},
                           {"mean_iou", scored ? iouSum / scored : 0.0},
                           {"mean_excess_m3", scored ? excessSum / scored : 0.0},
                           {"mean_occupied_excess_m3", scored ? occupiedExcessSum / scored : 0.0},
                           {"mean_unknown_excess_m3", scored ? unknownExcessSum / scored : 0.0},
                           {"mean_abstained_share", scored ? abstainShareSum / scored : 0.0}}},
                         {"segmentation",
                          {{"scores", segScore.toJson()},
                           {"min_frame_recall", minRecall},
                           {"min_frame_recall_frame", minRecallFrame},
                           {"min_frame_recall_camera", minRecallCamera >= 0 ? cams[size_t(minRecallCamera)].name : ""}}},
                         {"abstention",
                          {{"enabled", abstain},
                           {"probability", segOpt.abstainProbability},
                           {"dark_level", segOpt.darkLevel},
                           {"clip_level", segOpt.clipLevel},
                           {"distance", segOpt.abstainDistance}}},
                         {"light",
                          {{"tile", segOpt.gainTile},
                           {"compensation", segOpt.gainCompensation},
                           {"events", segOpt.lightEvents}}},
                         {"background_model",
                          {{"patterns", segOpt.patterns},
                           {"blend_weight", segOpt.blendWeight},
                           {"weight_gate_own", segOpt.weightGateOwn}}},
                         {"misses", missJson},
                         {"transport", remoteCams ? remoteCams->report() : json(nullptr)},
                         {"wall_s", msSince(wall) / 1000},
                         {"per_frame", perFrame}});
  // With ground-truth silhouettes a single freed occupied voxel breaks the safety property.
  if (gtSil && maxFnAll > 0) {
    std::fprintf(stderr, "reconstruct: an occupied voxel came out free with ground-truth silhouettes\n");
    return 1;
  }
  if (a.failOnFalseNegative && framesWithFn > 0) {
    std::fprintf(stderr, "reconstruct: occupied voxels came out free on %u frames after start-up\n", framesWithFn);
    return 1;
  }
  return 0;
}

}  // namespace hg

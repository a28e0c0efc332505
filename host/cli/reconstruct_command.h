#pragma once
// The `reconstruct` subcommand: every camera node's segmentation, the server's occlusion stage
// and the octree update, frame by frame, scored against the ground truth.
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"
#include "host/cli/cli_common.h"

namespace hg {

struct ReconstructArgs {
  std::string dataset, out = "hullgraph-reconstruct", backend = "cpu", report, silhouettes = "segment";
  std::string staticBreps;  // replaces the scene's static obstacles (hullgraph capture's JSON or an OBJ)
  uint32_t depth = 9, staticDepth = 0, frames = 0;
  int previewFrame = -1, unknownDepth = -1;
  bool fullUpdate = false;
  bool explainMisses = false;
  // The camera nodes' abstention rules (SegmentOptions); noAbstain: every camera vouches for all
  // its background pixels (the paper's rule). The defaults, abstention on and two free votes,
  // with the majority rule, are the configuration that frees no ground-truth voxel on the
  // default sequence nor (at depth 8) on bench/scenes/camouflage (bench/README.md, "Silhouettes to
  // trust"); --free-votes 1 --no-free-majority --no-abstain is the paper's.
  double abstainProbability = 0.02;
  uint32_t darkLevel = 64;
  uint32_t clipLevel = 250;
  double abstainDistance = 0;
  bool noAbstain = false;
  // The abstention mask grown to blocks of this many pixels before it leaves the camera node
  // (a power of two; 1: as segmented). Conservative, and far fewer bytes on the wire: at 1080p
  // 2x2 blocks take a camera's message from 14.4 to 6.4 KB for 1.4 % more excess volume
  // (bench/README.md, "Camera nodes on their own machines").
  uint32_t abstainBlock = 2;
  BackgroundArgs background;
  uint32_t freeVotes = 2;
  bool freeMajority = true;
  bool failOnFalseNegative = false;
  uint32_t nodeBudget = 0;
  double frameBudgetMs = 0;
  // The camera nodes as processes, pulled over ZeroMQ (host/net, host/cli/remote_cameras.h):
  // --distributed starts one per camera on loopback; `server --rig FILE` pulls from the
  // endpoints a rig file names.
  bool distributed = false;
  // Nodes at their own pace on the wall clock (not lockstep): each pull takes the newest frame
  // and cameras whose capture times differ from it by more than toleranceMs abstain.
  bool live = false;
  double toleranceMs = 2;
  std::vector<std::string> nodeDelays;  // "C:MS": camera C's node serves its results MS late
  std::string rig, codec = "zstd";
  double pullDeadlineMs = 0;            // per pull; 0: 60000 in lockstep, 50 live
  std::vector<std::string> faults;      // injected into --distributed's nodes (node_processes.h)
};

CLI::App* addReconstructCommand(CLI::App& app, ReconstructArgs& args);
// `server --rig FILE`: reconstruct with the silhouettes pulled from the rig's camera nodes.
CLI::App* addServerCommand(CLI::App& app, ReconstructArgs& args);
// The options a camera node's segmentation takes, shared by reconstruct and camera-node, and
// the same values as arguments for a node process.
void addNodeSegmentationOptions(CLI::App* command, ReconstructArgs& args);
std::vector<std::string> nodeSegmentationArgv(const ReconstructArgs& args);
// The quadtree level of --abstain-block (0 for 1 pixel).
uint32_t abstainBlockLevel(const ReconstructArgs& args);
int runReconstruct(const ReconstructArgs& args, const BackendOptions& backend, int threads);

}  // namespace hg

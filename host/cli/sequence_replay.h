#pragma once
// What `reconstruct` and the commands that replay a sequence the way it does (distance) share:
// the cached default dataset, the workcell and the camera nodes' options built from
// reconstruct's arguments, and a replay of frames up to one frame's snapshot.
#include <memory>
#include <string>

#include "engine/device.h"
#include "host/cli/reconstruct_command.h"
#include "host/server/server.h"
#include "host/synth/dataset_scene.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/segment/segment.h"

namespace hg {

// The default workcell at 960x540 in the cache, generated on first use.
std::string defaultDataset(int threads);

// The server's workcell for `a` (the static occlusion octree built here, once per rig).
Workcell reconstructWorkcell(const DatasetScene& d, const ReconstructArgs& a, int threads);
// The camera nodes' options for `a` on this scene (frame rate, start-up, robot hue, abstention).
SegmentOptions reconstructSegmentOptions(const Scene& scene, const ReconstructArgs& a);

// A mask the host holds (ground truth, a peer's) into the camera's pyramid, its change flags
// against the previous frame's (every pixel changed on the first).
void rebuildPyramid(QuadtreePyramid& p, const uint8_t* mask, const Camera& cam, bool first);

// The server's snapshot of frame `last`. With ground-truth silhouettes (`a.silhouettes == "gt"`)
// one full update of that frame (the incremental update's result, frame for frame); with the
// camera nodes (`segment`) every frame from 0, as they must learn the background. `progress`
// is called with the frames done.
std::shared_ptr<const Reconstruction> replayTo(Device& device, const DatasetScene& d, Server& server,
                                               const ReconstructArgs& a, uint32_t last,
                                               const std::function<void(uint32_t)>& progress = {});

}  // namespace hg

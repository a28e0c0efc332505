#pragma once
// The octree family: the server's projection checks and the level-by-level octree update of
// paper 000 section 2.2.2, as kernels dispatched by a frame graph on any backend.
//
// The tree is a persistent pool of nodes updated in place (blocks of 8 siblings; blocks of
// subtrees that go are released to a ring and taken again by later frames). A frame walks it
// top-down, level after level, from a work list that starts with the root:
//   octree.check  per item of the level: project the node into the cameras that may have a
//                 change under it; if none has a changed silhouette or robot pixel there (and
//                 the node existed last frame), leave it and its subtree untouched; otherwise
//                 vote, decide (below) and write the node's new state and votes;
//   octree.scan   one workgroup: numbers the level's actions in item order (the children's
//                 items, the blocks taken and released), so that every backend lays the tree
//                 out identically; sizes the next level and its indirect dispatch; keeps the
//                 level's statistics;
//   octree.emit   per item that acts on its children: a node that splits gets a block of fresh
//                 children, a node that stops being mixed releases its block (the items of a
//                 released subtree are counted out level by level), a node that stays mixed
//                 hands its children on; each writes its children's items for the next level.
// A frame's cost is the nodes it visits, not the tree's size: an unchanged tree costs a root.
//
// What "no changed pixel" means, so that the incremental tree is the full re-evaluation's
// (the conformance suite checks it every frame): the change flags of every present camera's
// silhouette and robot pyramids over the node's touched pixels; for a node that was free, only
// those of the camera that freed it (its vote alone frees the node again); for a node across a
// camera's plane, every pixel of that image if the node has children, none if it is a leaf (that
// camera's vote on it does not look at the image); for a leaf out of a camera's view or hidden
// there by a static obstacle, none of that camera's. A camera (or its robot mask) that comes or
// goes makes the next frame check every node (OctreeUpdate does that).
//
// What spares work without changing the result:
//   - a node with children tests its changes over its rectangle grown by 1 + 1/32 of its extent,
//     which holds every descendant's, and hands the cameras that had one to its children: only
//     those can have a change under them, so they test no other;
//   - a node keeps its cameras' votes (HG_OCT_N_VOTES, cameras 0..9); re-checked because some
//     cameras changed, it takes the others' votes from its previous self;
//   - voting stops once the votes so far settle the verdict whatever the rest vote (the votes
//     taken over from the parent, below, count first; octVotingDone), and a leaf does not test
//     the cameras it did not read for changes;
//   - a node that splits hands its children its free votes and its occupied ones where no
//     static obstacle covers a part (cameras 0..7): they take them over without projecting
//     into those cameras, and without testing their pixels for changes, until the parent's vote
//     stops being inheritable (then they re-vote: HG_OCT_RESET_SHIFT bits of their candidates).
//     The reference walk takes them over too, so this is the tree's definition, and a sound one:
//     a part's geometry lies inside its parent's, whose touched pixels hold its whole projection.
//
// The CPU backend runs octree.check with the corner projection in AVX2 lanes
// (octree_fast.cpp), lane k doing corner k's scalar operations in the same order.
//
// Per node and camera (octree_core.h): the 8 corners are projected (pinhole, undistorted images:
// cameras with lens distortion are refused; undistort the images first), and the touched pixels
// (within 1/64 pixel) are queried in the silhouette and robot pyramids. A camera votes
//   FREE       all background, wholly inside its image, no robot pixel, not partly hidden by a
//              static obstacle (static occlusion octree bits);
//   OCCUPIED   all foreground; MIXED both;
//   ABSTAIN    no frame this cycle, not in view, hidden by a static obstacle, or the arm (or the
//              camera's own abstention: pixels its segmentation cannot tell) covers all of it:
//              it never votes free on a part it cannot see;
//   UNDECIDED  background it cannot vouch for (straddles the image border or camera plane, the
//              arm, an abstention or a static obstacle covers a part).
// Decision: k FREE votes free the node, or, where fewer than k cameras judge all of it (vote FREE,
// OCCUPIED or MIXED), all of those that do (k = 1, the default: one FREE vote, the paper's rule;
// k = 2 keeps a node one camera's missed person pixels would free, if another sees the person
// there). Votes are taken in camera order until k are free. Otherwise it splits (MIXED) when below maxDepth and
//   - some camera votes MIXED over more than 2x2 pixels (finer nodes could not be told apart
//     in that camera: the paper's "single-pixel projections"), or
//   - some camera is UNDECIDED and the node is above unknownDepth: visibility boundaries (view
//     frustum, the arm's and static obstacles' shadows) are resolved only that far, since a
//     finer boundary of space nobody sees frees little and would cost most of the nodes;
// and, with k > 1 or the majority rule, some part of it could still come out free: a node that
// `occupied` cameras see as all foreground (with no static obstacle over a part) faces at least
// that many judges on every part, so it splits only when more cameras than that may vote free on
// a part (mixed, free or undecided votes; octMayFree) — the whole tree's verdicts, fewer nodes;
// else it is OCCUPIED when some camera sees foreground on it, else UNKNOWN. Both are not free:
// the reconstruction is conservative.
//
// A node budget (OctreeGrid::nodeBudget) bounds a frame's work when segmentation floods: octree.scan
// counts the nodes checked so far, and where the next level's items would take the frame past
// the budget, that level is the last that may split ("below maxDepth" above becomes "above that
// level"). Its first items, as many as the budget leaves, decide as the deepest level's do,
// occupied or unknown; the rest are left unknown without a check. So a frame checks at most the
// budget, and the coarse tree frees only what the whole one frees. The tree header says at which
// depth (coarse); such a frame's coarse leaves have no changed pixel to bring them back, so the
// pool makes the next frame check every node. The largest pool (HG_OCT_MAX_NODES) that fills runs its frames under
// a budget of its own until one fits again.
#include <cstdint>
#include <memory>
#include <string>
#include <span>
#include <vector>

#include "engine/camera.h"
#include "engine/frame_graph.h"
#include "octree/octree_params.h"
#include "quadtree/quadtree.h"

namespace hg {

// The grid: the cell [lo, hi] with 2^maxDepth cells per axis at the deepest level.
struct OctreeGrid {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Ones();
  uint32_t maxDepth = 9;
  uint32_t unknownDepth = 7;  // see above; maxDepth - 2 by default
  uint32_t freeVotes = 1;     // k above, >= 1
  // And the free votes must outnumber the cameras that see foreground on the node (a person
  // dressed like the wall behind him in some views is still seen in more of the others).
  bool freeMajority = false;
  // Nodes a frame may check (0: no limit): where the next level would pass it, that level is
  // the last refined: its nodes up to the budget stay whole leaves, occupied where a camera sees
  // foreground on them, else unknown, and the rest unknown unchecked. The frame after checks
  // every node.
  uint32_t nodeBudget = 0;
};

// The kernels' inputs for one rig: camera table and the pyramids of every camera, packed into
// one buffer when a frame is uploaded.
class OctreeInputs {
 public:
  // Throws InputError for a distorted camera, more than HG_OCT_MAX_CAMERAS cameras, a depth
  // above HG_OCT_MAX_DEPTH, or an empty cell.
  OctreeInputs(const std::vector<Camera>& cameras, const OctreeGrid& grid);

  // Camera c's pyramids this frame; silhouette null = no frame (the camera abstains), robot
  // null = no robot pixel in view, abstain null = the camera vouches for every background pixel
  // (else: the pixels its segmentation could not tell, which never vote free). Throws InputError
  // for a pyramid of the wrong size. The pyramids are borrowed, not copied: they must live until
  // the frame has run.
  void set(uint32_t c, const QuadtreePyramid* silhouette, const QuadtreePyramid* robot,
           const QuadtreePyramid* abstain = nullptr);
  // Camera c's silhouette (null: no frame) and abstentions; its robot pyramid is built on the
  // device and merged into the packed pyramids there (addOctreeRobotPass).
  void setWithDeviceRobot(uint32_t c, const QuadtreePyramid* silhouette, const QuadtreePyramid* abstain = nullptr);

  uint32_t cameraCount() const { return cameras_; }
  const QuadtreeLayout& layout(uint32_t c) const { return layouts_.at(c); }
  bool present(uint32_t c) const;
  uint32_t flags(uint32_t c) const;  // HG_OCT_CAM_PRESENT | HG_OCT_CAM_ROBOT | HG_OCT_CAM_ABSTAIN
  const std::vector<uint32_t>& cameraTable() const { return table_; }
  // Words of the packed pyramids, and the packing (every present camera's silhouette and robot
  // pyramids at their table offsets, the robot's change flags merged into the silhouette's
  // change plane) written to dst in one pass.
  size_t pyramidWords() const { return words_; }
  void packPyramids(uint32_t* dst) const;
  std::vector<uint32_t> packedPyramids() const;
  const OctreeGrid& grid() const { return grid_; }
  // The node budget from the next frame on (OctreeGrid::nodeBudget): a server may size it per
  // frame from the time it has left.
  void setNodeBudget(uint32_t nodes) { grid_.nodeBudget = nodes; }
  OctreeLevelParams params(uint32_t depth, uint32_t capacity, uint32_t items) const;

 private:
  uint32_t cameras_ = 0;
  OctreeGrid grid_;
  std::vector<QuadtreeLayout> layouts_;
  std::vector<uint32_t> table_;
  std::vector<const QuadtreePyramid*> sil_, robot_, abstain_;
  size_t words_ = 0;
};

// Which cameras had a frame, and a robot mask, last cycle. A camera (or its robot mask) that
// comes or goes changes what every node it sees may be, and its pixels' change flags say
// nothing then: the next frame must check every node.
class OctreePresence {
 public:
  // True when some camera's presence differs from the last call's (and on the first call).
  bool changed(const OctreeInputs& inputs);

 private:
  std::vector<uint32_t> last_;
};

// The static occlusion octree as the kernels read it: {firstChild, partial, full} per node.
using OctreeStaticNodes = std::vector<uint32_t>;

// The persistent state of the octree on one device: the node pool and the work list (imported
// into the caller's frame graph by addOctreePasses) and the static occlusion nodes, with the
// bookkeeping between frames: what the next frame starts from, when the pool must grow, and
// the tree as the host reads it after a frame.
//
// `capacity` nodes to start with (0: 2^(2 maxDepth + 4), at most 2^24: four times what a person
// in a full-HD rig takes at depth 9, since a surface's nodes grow fourfold per level; pages the
// pool never uses cost no memory on a host-memory device). A pool that would not hold its nodes
// in use and twice the blocks the last frame took grows to twice as many before the next frame,
// keeping its tree (growing costs a frame a few hundred ms on a VM, mostly first touches of new
// pages); a frame that overflows it anyway must be run again (endFrame() says so), from scratch.
class OctreePool {
 public:
  // workItems: the work list's items to start with (0: a quarter of the pool and 4096, at most
  // the pool and the root).
  // maxCapacity: the largest the pool grows to (0: HG_OCT_MAX_NODES; less for tests of a full
  // pool).
  OctreePool(Device& device, const OctreeInputs& shape, OctreeStaticNodes statics, uint32_t capacity = 0,
             uint32_t workItems = 0, uint32_t maxCapacity = 0);
  ~OctreePool();
  OctreePool(const OctreePool&) = delete;
  OctreePool& operator=(const OctreePool&) = delete;

  // Before a frame: grows the pool if the last frame left too little room (the graph's imports
  // are pointed at the new buffers) and sets the root's work item. force: check every node.
  void beginFrame(bool force);
  // After the frame ran: false when it overflowed the pool. The pool has then grown and holds a
  // bare root: run the frame again (beginFrame, execute, endFrame), which checks every node.
  bool endFrame();

  // The tree after endFrame(): header and nodes as laid out in octree_params.h, valid until the
  // next frame. On a host-memory device the tree buffer itself, elsewhere the frame's read-back.
  std::span<const uint32_t> tree() const { return view_; }
  uint32_t capacity() const { return capacity_; }
  // Items the work list holds. A frame visits each node at most once (the nodes in use before
  // it and those it creates), so the list is sized from the last frame's nodes and splits, not
  // from the pool: at depth 9 the pool starts at 4 M nodes, a frame visits about 1 M.
  uint32_t workItems() const { return workItems_; }
  // The depth at which the last frame's node budget stopped refining (0: it did not); the next
  // frame then checks every node.
  uint32_t coarseDepth() const { return coarse_; }
  // The budget the levels run under: the grid's (0: none), or less while the largest pool is
  // full and frames run under a budget that fits it.
  uint32_t budget(uint32_t configured) const;
  // Downloads after the frame's own submission (the part of the tree beyond the in-graph
  // read-back's estimate, or a grown pool's old tree); 0 on most frames.
  uint32_t extraTransfers() const { return extraTransfers_; }

 private:
  friend void addOctreePasses(FrameGraph&, OctreePool&, ResourceHandle, ResourceHandle, const OctreeInputs&);
  void allocate();
  void allocateWork();
  void grow();
  size_t treeWords() const;
  Device& device_;
  OctreeStaticNodes statics_;
  uint32_t maxDepth_;
  uint32_t maxCapacity_;
  uint32_t capacity_;
  uint32_t workItems_;
  bool hostMemory_;
  BufferPtr staticsBuf_, work_, treeBuf_;
  FrameGraph* graph_ = nullptr;
  ResourceHandle workH_, treeH_;
  bool upload_ = true;            // the tree buffer is new: tree0 (and ring0) go in first
  bool bare_ = true;              // ... and holds a bare root: the frame checks every node afresh
  std::vector<uint32_t> work0_;   // the work list's header and the root's item
  std::vector<uint32_t> tree0_;   // header and nodes of a new tree buffer
  std::vector<uint32_t> ring0_;   // its free blocks, from the ring's start
  std::vector<uint32_t> readback_;  // where the tree is not in host memory
  size_t readbackWords_ = 0;        // what the frame's own download covers
  std::span<const uint32_t> view_;
  uint32_t inUse_ = 0, taken_ = 0, extent_ = 1, coarse_ = 0;  // after the last frame
  uint32_t capBudget_ = 0;  // a budget while the largest pool is full (0: none)
  uint32_t extraTransfers_ = 0;
};

// Adds the octree's passes to the caller's graph: octree.begin (the root's work item, and a new
// pool's first words), then per level octree.check, octree.scan and octree.emit as passes the
// graph orders and synchronises (indirect dispatch where the backend has it), then, where the
// tree is not in host memory, octree.readback. `cameras` and `pyramids` are the versions the
// levels read (the camera table and the packed pyramids, written by the caller's passes).
// `shape` supplies the levels' parameters and must outlive the graph.
void addOctreePasses(FrameGraph& graph, OctreePool& pool, ResourceHandle cameras, ResourceHandle pyramids,
                     const OctreeInputs& shape);

// Adds "<prefix>" to a graph: octree.robot merges camera `camera`'s robot pyramid, built on the
// device, into the packed pyramids (see octree_params.h). Returns the pyramids' new version.
ResourceHandle addOctreeRobotPass(FrameGraph& graph, const std::string& prefix, const OctreeInputs& shape,
                                  uint32_t camera, ResourceHandle cameras, ResourceHandle robotPyramid,
                                  ResourceHandle pyramids);

// The family on its own: a graph that uploads host-packed inputs (camera table, every present
// camera's silhouette and robot pyramids) and runs the levels. The conformance suite and the
// octree's own benchmarks drive it; a whole reconstruction frame is the server's graph.
class OctreeKernels {
 public:
  OctreeKernels(Device& device, const OctreeInputs& shape, OctreeStaticNodes statics, uint32_t capacity = 0,
                uint32_t workItems = 0, uint32_t maxCapacity = 0);
  ~OctreeKernels();

  // One frame from `inputs` (the shape given at construction). force: check every node.
  // Returns the new tree, valid until the next run (OctreePool::tree()).
  std::span<const uint32_t> run(const OctreeInputs& inputs, bool force);
  std::span<const uint32_t> tree() const { return pool_.tree(); }
  uint32_t capacity() const { return pool_.capacity(); }
  // Device time of the last frame's passes (ms).
  double deviceMs() const { return deviceMs_; }
  FrameGraph& graph() { return graph_; }

 private:
  OctreePool pool_;
  FrameGraph graph_;
  ResourceHandle cam_, pyr_;
  const OctreeInputs* inputs_ = nullptr;
  std::vector<uint32_t> staging_;
  double deviceMs_ = 0;
};

// The upload pass's work: the camera table, and the packed pyramids straight into a host-visible
// buffer or through `staging` into a device-local one.
void uploadOctreeInputs(PassContext& ctx, const OctreeInputs& inputs, ResourceHandle cameras, ResourceHandle pyramids,
                        std::vector<uint32_t>& staging);

// Typed reads of a tree (header and nodes as laid out in octree_params.h). octreeHeader throws
// std::invalid_argument for a span shorter than the header; octreeNode does not check i.
OctreeTreeHeader octreeHeader(std::span<const uint32_t> tree);
inline OctreeNodeRecord octreeNode(std::span<const uint32_t> tree, uint32_t i) {
  const uint32_t* w = &tree[HG_OCT_HEADER_WORDS + size_t(HG_OCT_NODE_WORDS) * i];
  return {w[HG_OCT_N_CHILD], w[HG_OCT_N_RESULT], w[HG_OCT_N_VOTES]};
}
// The words of a tree whose header says `extent` node slots are used.
inline size_t octreeWords(uint32_t extent) { return HG_OCT_HEADER_WORDS + size_t(HG_OCT_NODE_WORDS) * extent; }

// The tree's node states in pre-order (children in octant order): a canonical form that does
// not depend on how nodes are laid out.
std::vector<uint8_t> octreePreorder(std::span<const uint32_t> tree);

// The reference: every node decided afresh, recursively from the root, with the same per-node
// logic (octree_core.h); returns the states in pre-order. The conformance suite compares each
// backend's incremental, level-by-level tree with it.
std::vector<uint8_t> octreeReferencePreorder(const OctreeInputs& inputs, const OctreeStaticNodes& statics);

}  // namespace hg

// Conformance cases of the octree family: six frames through the level-by-level
// kernels (incremental, a camera dropping out and coming back) against the recursive reference
// walk's node states, and the tree's words against the CPU backend's, bit for bit.
#include <array>
#include <cmath>
#include <random>
#include <tuple>

#include "backends/backends.h"
#include "host/conformance/conformance_cases.h"
#include "kernels/octree/octree.h"

namespace hg {

namespace {

enum class OctPattern { Spheres, Noise, Empty, Full };

const char* octPatternName(OctPattern p) {
  switch (p) {
    case OctPattern::Spheres: return "spheres";
    case OctPattern::Noise: return "noise";
    case OctPattern::Empty: return "empty";
    case OctPattern::Full: return "full";
  }
  return "?";
}

struct OctCase {
  uint32_t cameras = 4, width = 64, height = 48, depth = 5, capacity = 1u << 16, workItems = 0;
  OctPattern pattern = OctPattern::Spheres;
  bool statics = true;
  bool abstain = false;    // cameras send abstention masks (a moving band, and specks)
  uint32_t freeVotes = 1;  // k
  bool majority = false;
  // A node budget on frames 1, 2 and 4 (frame 5 follows a coarse frame and must be whole again),
  // and a pool that may not grow past maxCapacity nodes (0: the family's largest), so that a full
  // pool runs its frames under a budget of its own.
  uint32_t budget = 0, maxCapacity = 0;
};

std::vector<Camera> ringCameras(const OctCase& c) {
  std::vector<Camera> cams;
  for (uint32_t i = 0; i < c.cameras; ++i) {
    const double a = 2 * M_PI * (i + 0.3) / c.cameras;
    // Some cameras stand inside the cell, so nodes straddle their camera planes.
    const double r = i % 3 == 2 ? 1.2 : 2.6;
    Camera cam = Camera::lookAt({r * std::cos(a), r * std::sin(a), 1.0 + 0.4 * (i % 2)}, {0.1, -0.1, 0.8}, {0, 0, 1},
                                c.width, c.height, 70);
    cam.name = "cam" + std::to_string(i);
    cams.push_back(cam);
  }
  return cams;
}

// A random static occlusion tree: nodes split with probability 1/2 down to depth 3, full bits a
// subset of partial bits.
void randomStatics(std::mt19937& rng, uint32_t cameras, uint32_t node, uint32_t depth, OctreeStaticNodes& out) {
  const uint32_t mask = cameras >= 32 ? 0xFFFFFFFFu : (1u << cameras) - 1;
  const uint32_t partial = rng() & rng() & mask;
  out[3 * node + 1] = partial;
  out[3 * node + 2] = partial & rng() & rng();
  if (depth >= 3 || rng() % 2) return;
  const uint32_t first = uint32_t(out.size() / 3);
  out[3 * node] = first;
  out.resize(out.size() + 24, 0);
  for (uint32_t k = 0; k < 8; ++k) randomStatics(rng, cameras, first + k, depth + 1, out);
}

// Camera c's silhouette, robot and abstention masks at frame f.
void masks(const OctCase& oc, const Camera& cam, uint32_t c, uint32_t f, std::vector<uint8_t>& sil,
           std::vector<uint8_t>& robot, std::vector<uint8_t>& abstain) {
  const size_t n = size_t(cam.width) * cam.height;
  sil.assign(n, oc.pattern == OctPattern::Full ? 255 : 0);
  robot.assign(n, 0);
  abstain.assign(n, 0);
  if (oc.pattern == OctPattern::Noise) {
    std::mt19937 rng(1000 * c + f);
    for (auto& v : sil) v = rng() % 10 < 3 ? 255 : 0;
  }
  if (oc.pattern == OctPattern::Spheres) {
    const Eigen::Vector3d centres[] = {{0.3 + 0.1 * f, 0.2, 0.9}, {-0.6, -0.4 + 0.15 * f, 0.5}, {0.0, 0.7, 1.6}};
    const double radii[] = {0.35, 0.25, 0.15};
    for (int s = 0; s < 3; ++s) {
      Eigen::Vector2d px;
      if (!cam.project(centres[s], px)) continue;
      const double z = cam.toCamera(centres[s]).z(), r = radii[s] * cam.fx / z;
      for (uint32_t y = 0; y < cam.height; ++y)
        for (uint32_t x = 0; x < cam.width; ++x)
          if ((Eigen::Vector2d(x, y) - px).norm() < r) sil[size_t(y) * cam.width + x] = 255;
    }
  }
  // The robot: a rectangle moving across every other camera.
  if (c % 2 == 0 && oc.pattern != OctPattern::Empty) {
    const uint32_t x0 = (cam.width * (2 + f)) / 10, x1 = std::max(x0 + 1, (cam.width * (5 + f)) / 10);
    const uint32_t y0 = cam.height / 4, y1 = std::max(y0 + 1, (cam.height * 3) / 4);
    for (uint32_t y = y0; y < std::min(y1, cam.height); ++y)
      for (uint32_t x = x0; x < std::min(x1, cam.width); ++x) robot[size_t(y) * cam.width + x] = 255;
  }
  // Abstentions, only where the silhouette is background (as a camera node makes them): a band
  // moving down the image, across the spheres, and a few specks.
  if (oc.abstain) {
    std::mt19937 rng(77 * c + f);
    const uint32_t y0 = (cam.height * (1 + f + c % 3)) / 9, y1 = std::max(y0 + 1, (cam.height * (3 + f + c % 3)) / 9);
    for (uint32_t y = 0; y < cam.height; ++y)
      for (uint32_t x = 0; x < cam.width; ++x) {
        const size_t i = size_t(y) * cam.width + x;
        if (!sil[i] && ((y >= y0 && y < y1 && (c + x / 8) % 3 != 0) || rng() % 50 == 0)) abstain[i] = 255;
      }
  }
}

// Runs the frames on `dev`; calls check(frame, inputs, tree) after each.
template <class Check>
std::string runFrames(Device& dev, const OctCase& oc, const std::vector<Camera>& cams, const OctreeGrid& grid,
                      const OctreeStaticNodes& statics, Check&& check) {
  OctreeInputs in(cams, grid);
  OctreeKernels k(dev, in, statics, oc.capacity, oc.workItems, oc.maxCapacity);
  std::vector<QuadtreePyramid> sil(cams.size()), robot(cams.size()), abstain(cams.size());
  std::vector<bool> had(cams.size(), false);
  // Frames 1, 2 and 5 are incremental; 3 and 4 check everything (camera 1 goes and comes
  // back). Odd cameras show the previous frame's masks again on odd frames, so that a node
  // re-checked for some cameras' changes takes the others' votes from its previous self.
  for (uint32_t f = 0; f < 6; ++f) {
    bool presenceChanged = f == 0;
    for (uint32_t c = 0; c < cams.size(); ++c) {
      const bool present = !(f == 3 && c == 1);  // camera 1 drops out for a frame
      if (present != had[c]) presenceChanged = true;
      if (!present) {
        in.set(c, nullptr, nullptr);
        had[c] = false;
        continue;
      }
      std::vector<uint8_t> s, r, a;
      masks(oc, cams[c], c, c % 2 == 1 && f % 2 == 1 ? f - 1 : f, s, r, a);
      const QuadtreeLayout layout(cams[c].width, cams[c].height);
      const bool prev = !sil[c].words().empty();
      sil[c] = QuadtreePyramid(layout, quadtreeReference(layout, s.data(), prev ? sil[c].words().data() : nullptr));
      robot[c] = QuadtreePyramid(layout, quadtreeReference(layout, r.data(), prev ? robot[c].words().data() : nullptr));
      abstain[c] = QuadtreePyramid(layout, quadtreeReference(layout, a.data(), prev ? abstain[c].words().data() : nullptr));
      in.set(c, &sil[c], &robot[c], oc.abstain ? &abstain[c] : nullptr);
      had[c] = true;
    }
    in.setNodeBudget(f == 1 || f == 2 || f == 4 ? oc.budget : 0);
    const std::string bad = check(f, in, k.run(in, presenceChanged));
    if (!bad.empty()) return "frame " + std::to_string(f) + ": " + bad;
  }
  return {};
}

// The header's leaf counts per level (kept by octree.scan as the tree changes) and its count of
// nodes in use (kept by the pool's bookkeeping) against the tree itself, walked from the root.
std::string statsMismatch(std::span<const uint32_t> t, uint32_t maxDepth) {
  std::vector<std::array<uint32_t, 3>> want(maxDepth + 1, {0, 0, 0});
  uint32_t nodes = 0;
  auto walk = [&](auto&& self, uint32_t n, uint32_t d) -> void {
    ++nodes;
    const OctreeNodeRecord node = octreeNode(t, n);
    if (const uint32_t c = node.firstChild) {
      for (uint32_t k = 0; k < 8; ++k) self(self, c + k, d + 1);
      return;
    }
    const uint32_t s = node.state();
    ++want[d][0];
    want[d][1] += s == HG_OCT_OCCUPIED;
    want[d][2] += s == HG_OCT_UNKNOWN;
  };
  walk(walk, 0, 0);  // after octreePreorder, which rejects child links outside the pool
  const OctreeTreeHeader h = octreeHeader(t);
  if (nodes != h.nodes)
    return std::to_string(h.nodes) + " nodes in use in the header, " + std::to_string(nodes) + " in the tree";
  const char* names[3] = {"leaves", "occupied leaves", "unknown leaves"};
  for (uint32_t d = 0; d <= maxDepth; ++d) {
    const uint32_t have[3] = {h.levels[d].leaves, h.levels[d].occupied, h.levels[d].unknown};
    for (uint32_t k = 0; k < 3; ++k)
      if (have[k] != want[d][k])
        return "level " + std::to_string(d) + " " + names[k] + ": " + std::to_string(have[k]) + " in the header, " +
               std::to_string(want[d][k]) + " in the tree";
  }
  return {};
}

// The subtree of pre-order `t` at i ends before the returned index.
size_t skipSubtree(const std::vector<uint8_t>& t, size_t i) {
  size_t pending = 1;
  while (pending) {
    --pending;
    if (t.at(i++) == HG_OCT_MIXED) pending += 8;
  }
  return i;
}

// Whether the subtree of `t` at i has a free node (advancing i past it).
bool hasFree(const std::vector<uint8_t>& t, size_t& i) {
  const size_t end = skipSubtree(t, i);
  bool any = false;
  for (; i < end; ++i) any |= t[i] == HG_OCT_FREE;
  return any;
}

// A coarse tree `a` against the whole tree `b` (both in pre-order, same cell): everything free in
// a must be free in b. Returns the first pre-order index of a where it is not, or -1.
long freeOutsideWhole(const std::vector<uint8_t>& a, size_t& i, const std::vector<uint8_t>& b, size_t& j) {
  const uint8_t sa = a.at(i), sb = b.at(j);
  if (sa == HG_OCT_MIXED && sb == HG_OCT_MIXED) {
    ++i, ++j;
    for (int k = 0; k < 8; ++k)
      if (const long bad = freeOutsideWhole(a, i, b, j); bad >= 0) return bad;
    return -1;
  }
  const size_t at = i;
  if (sa == HG_OCT_FREE) {  // b's region must be free throughout
    size_t jj = j;
    const size_t end = skipSubtree(b, j);
    for (; jj < end; ++jj)
      if (b[jj] != HG_OCT_FREE && b[jj] != HG_OCT_MIXED) return long(at);
    i = at + 1;
    j = end;
    return -1;
  }
  j = skipSubtree(b, j);
  if (sb == HG_OCT_FREE) {  // a may be anything under a free leaf of b
    i = skipSubtree(a, i);
    return -1;
  }
  // b is occupied or unknown here: a must free nothing in it.
  return hasFree(a, i) ? long(at) : -1;
}

std::string runOctree(Device& dev, const OctCase& oc) {
  const std::vector<Camera> cams = ringCameras(oc);
  OctreeGrid grid;
  grid.lo = {-1.5, -1.5, 0};
  grid.hi = {1.5, 1.5, 2};
  grid.maxDepth = oc.depth;
  grid.unknownDepth = oc.depth > 2 ? oc.depth - 2 : oc.depth;
  grid.freeVotes = oc.freeVotes;
  grid.freeMajority = oc.majority;
  OctreeStaticNodes statics(3, 0);
  if (oc.statics) {
    std::mt19937 rng(oc.cameras * 7 + oc.width);
    randomStatics(rng, oc.cameras, 0, 0, statics);
  }
  // The CPU backend's trees, word for word.
  std::vector<std::vector<uint32_t>> cpuTrees;
  auto cpu = createDevice(BackendKind::Cpu);
  runFrames(*cpu, oc, cams, grid, statics, [&](uint32_t, const OctreeInputs&, std::span<const uint32_t> t) {
    cpuTrees.emplace_back(t.begin(), t.end());
    return std::string();
  });
  uint32_t coarseFrames = 0;
  const std::string bad = runFrames(dev, oc, cams, grid, statics, [&](uint32_t f, const OctreeInputs& in, std::span<const uint32_t> t) {
    // Words first: a corrupt tree is reported as such before anything walks its child links.
    const std::string words = firstMismatch(t, cpuTrees[f], [](size_t w) {
      if (w < HG_OCT_HEADER_WORDS) return "header word " + std::to_string(w);
      return "node " + std::to_string((w - HG_OCT_HEADER_WORDS) / HG_OCT_NODE_WORDS) + " word " +
             std::to_string((w - HG_OCT_HEADER_WORDS) % HG_OCT_NODE_WORDS);
    });
    if (!words.empty()) return words;
    const std::vector<uint8_t> want = octreeReferencePreorder(in, statics), got = octreePreorder(t);
    const OctreeTreeHeader header = octreeHeader(t);
    uint64_t checked = 0;
    for (uint32_t d = 0; d <= grid.maxDepth; ++d) checked += header.levels[d].checked;
    if (oc.budget && (f == 1 || f == 2 || f == 4) && checked > oc.budget)
      return std::to_string(checked) + " nodes checked under a budget of " + std::to_string(oc.budget);
    if (const uint32_t coarse = header.coarse) {
      // Left coarse by the budget: conservative against the whole tree, and consistent.
      ++coarseFrames;
      if (coarse > grid.maxDepth) return "coarse at depth " + std::to_string(coarse);
      size_t i = 0, j = 0;
      if (const long at = freeOutsideWhole(got, i, want, j); at >= 0)
        return "node " + std::to_string(at) + " in pre-order is free in the coarse tree (depth " + std::to_string(coarse) +
               ") but not in the whole one";
      return statsMismatch(t, grid.maxDepth);
    }
    if (got.size() != want.size())
      return std::to_string(got.size()) + " nodes, the reference walk has " + std::to_string(want.size());
    for (size_t i = 0; i < got.size(); ++i)
      if (got[i] != want[i])
        return "node " + std::to_string(i) + " in pre-order: state " + std::to_string(got[i]) + ", reference " +
               std::to_string(want[i]);
    if (want.size() < 2 && oc.pattern == OctPattern::Spheres && oc.width >= 17) return std::string("the tree never split: a vacuous case");
    return statsMismatch(t, grid.maxDepth);
  });
  if (!bad.empty()) return bad;
  if ((oc.budget || oc.maxCapacity) && coarseFrames == 0) return "no frame was left coarse: a vacuous case";
  return {};
}

// octree.robot against the host's packing: every camera's robot pyramid merged into the packed
// pyramids on the device must give the words OctreeInputs::packPyramids gives on the host with
// the same pyramids (camera 1 has no frame, so its words stay as they were).
std::string runOctreeRobot(Device& dev, uint32_t cameras, uint32_t width, uint32_t height) {
  OctCase oc;
  oc.cameras = cameras, oc.width = width, oc.height = height;
  const std::vector<Camera> cams = ringCameras(oc);
  OctreeGrid grid;
  grid.lo = {-1.5, -1.5, 0};
  grid.hi = {1.5, 1.5, 2};
  grid.maxDepth = 4;
  OctreeInputs host(cams, grid), device(cams, grid);
  std::vector<QuadtreePyramid> sil, robot, abstain;
  for (uint32_t c = 0; c < cameras; ++c) {
    const QuadtreeLayout layout(width, height);
    std::mt19937 rng(17 * c + width);
    std::vector<uint8_t> prev(size_t(width) * height), s(prev.size()), r(prev.size()), a(prev.size());
    for (auto* m : {&prev, &s, &r, &a})
      for (auto& v : *m) v = rng() % 4 == 0 ? 255 : 0;
    const auto before = quadtreeReference(layout, prev.data(), nullptr);
    sil.emplace_back(layout, quadtreeReference(layout, s.data(), before.data()));
    robot.emplace_back(layout, quadtreeReference(layout, r.data(), before.data()));
    abstain.emplace_back(layout, quadtreeReference(layout, a.data(), before.data()));
  }
  // Even cameras send abstentions too: their change flags join the silhouette's on both paths.
  for (uint32_t c = 0; c < cameras; ++c) {
    const bool present = !(c == 1 && cameras > 1);
    const QuadtreePyramid* a = present && c % 2 == 0 ? &abstain[c] : nullptr;
    host.set(c, present ? &sil[c] : nullptr, present ? &robot[c] : nullptr, a);
    device.setWithDeviceRobot(c, present ? &sil[c] : nullptr, a);
  }
  std::vector<uint32_t> want(host.pyramidWords(), 0), got(device.pyramidWords(), 0);
  host.packPyramids(want.data());
  std::vector<uint32_t> silOnly(device.pyramidWords(), 0);
  device.packPyramids(silOnly.data());
  FrameGraph g(dev);
  ResourceHandle cam = g.createPersistent("cameras", device.cameraTable().size() * 4);
  ResourceHandle pyr = g.createPersistent("pyramids", got.size() * 4);
  g.addPass(
      "upload",
      [&](PassBuilder& b) {
        cam = b.write(cam, AccessTransferWrite);
        pyr = b.write(pyr, AccessTransferWrite);
      },
      [&, c0 = cam, p0 = pyr](PassContext& ctx) {
        ctx.upload(c0, device.cameraTable().data(), device.cameraTable().size() * 4);
        ctx.upload(p0, silOnly.data(), silOnly.size() * 4);
      });
  for (uint32_t c = 0; c < cameras; ++c) {
    ResourceHandle r = g.createTransient("robot" + std::to_string(c), robot[c].words().size() * 4);
    g.addPass(
        "upload robot " + std::to_string(c), [&](PassBuilder& b) { r = b.write(r, AccessTransferWrite); },
        [&, c, r0 = r](PassContext& ctx) { ctx.upload(r0, robot[c].words().data(), robot[c].words().size() * 4); });
    pyr = addOctreeRobotPass(g, "merge " + std::to_string(c), device, c, cam, r, pyr);
  }
  g.addPass(
      "download",
      [&](PassBuilder& b) {
        b.read(pyr, AccessTransferRead);
        b.sideEffect();
      },
      [&, p = pyr](PassContext& ctx) { ctx.download(p, got.data(), got.size() * 4); });
  g.compile();
  g.execute();
  return firstMismatch(std::span<const uint32_t>(got), std::span<const uint32_t>(want),
                       [](size_t w) { return "pyramid word " + std::to_string(w); });
}

}  // namespace

namespace {

void addOctreeCases(const AddCase& add) {
  for (const auto& [cameras, width, height] : std::initializer_list<std::array<uint32_t, 3>>{
           {1, 1, 1}, {3, 17, 9}, {2, 64, 48}, {8, 641, 479}, {8, 1920, 1080}})
    add("octree",
        "robot merge " + std::to_string(cameras) + "x" + std::to_string(width) + "x" + std::to_string(height),
        [=](Device& d) { return runOctreeRobot(d, cameras, width, height); });
  struct Size {
    uint32_t cameras, width, height, depth;
  };
  const Size sizes[] = {{1, 1, 1, 4},     {1, 64, 48, 6},    {2, 17, 9, 5},       {2, 160, 120, 6},
                        {4, 64, 48, 6},   {8, 160, 120, 6},  {3, 641, 479, 5},    {8, 1920, 1080, 5}};
  const OctPattern patterns[] = {OctPattern::Spheres, OctPattern::Noise, OctPattern::Empty, OctPattern::Full};
  for (const Size& s : sizes)
    for (OctPattern p : patterns)
      for (bool statics : {true, false}) {
        if (s.width == 1920 && (p != OctPattern::Spheres || !statics)) continue;  // the big one once
        // One camera behind a random static tree sees next to nothing; alone, it decides every
        // node, so a wrong vote of its own cannot hide behind another camera's.
        if (s.cameras == 1 && s.width > 1 && statics) continue;
        OctCase c;
        c.cameras = s.cameras, c.width = s.width, c.height = s.height, c.pattern = p;
        // Noise is mixed everywhere and splits every node: one level less keeps it quick.
        c.depth = p == OctPattern::Noise ? std::min(s.depth, 5u) : s.depth;
        c.statics = statics;
        add("octree",
            std::to_string(s.cameras) + "x" + std::to_string(s.width) + "x" + std::to_string(s.height) + " depth " +
                std::to_string(c.depth) + " " + octPatternName(p) + (statics ? " statics" : ""),
            [c](Device& d) { return runOctree(d, c); });
      }
  // Edges: the shallowest tree, the deepest one the tests afford, and a node capacity so small
  // that frames run again with a larger tree.
  OctCase shallow;
  shallow.depth = 1;
  add("octree", "4x64x48 depth 1 spheres statics", [shallow](Device& d) { return runOctree(d, shallow); });
  OctCase deep;
  deep.cameras = 2, deep.depth = 10, deep.width = 96, deep.height = 72;
  add("octree", "2x96x72 depth 10 spheres statics", [deep](Device& d) { return runOctree(d, deep); });
  OctCase tight;
  tight.capacity = 64;
  add("octree", "4x64x48 depth 5 spheres statics capacity 64", [tight](Device& d) { return runOctree(d, tight); });
  // A work list of 16 items in a roomy pool: frames overflow the list alone and run again with a
  // longer one, and later frames lengthen it before they start.
  OctCase shortList;
  shortList.workItems = 16;
  add("octree", "4x64x48 depth 5 spheres statics work list 16", [shortList](Device& d) { return runOctree(d, shortList); });
  // The node budget: frames that stop refining where it runs out (conservative against the whole
  // tree, the frame after whole again), with k votes and abstentions too, and a pool that cannot
  // grow past 1024 nodes, which runs its frames under a budget of its own.
  for (const auto& [cameras, width, height, depth, budget, k, abstain] :
       std::initializer_list<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, bool>>{
           {4, 64, 48, 6, 600, 1, false}, {2, 17, 9, 5, 40, 1, false}, {8, 160, 120, 6, 3000, 2, true},
           {8, 1920, 1080, 5, 2000, 2, true}}) {
    OctCase c;
    c.cameras = cameras, c.width = width, c.height = height, c.depth = depth, c.budget = budget;
    c.freeVotes = k, c.abstain = abstain, c.majority = abstain;
    add("octree",
        std::to_string(cameras) + "x" + std::to_string(width) + "x" + std::to_string(height) + " depth " +
            std::to_string(depth) + " spheres statics" + (abstain ? " abstain" : "") + " k" + std::to_string(k) +
            " budget " + std::to_string(budget),
        [c](Device& d) { return runOctree(d, c); });
  }
  OctCase full;
  full.depth = 6, full.capacity = 256, full.maxCapacity = 1024;
  add("octree", "4x64x48 depth 6 spheres statics pool limit 1024", [full](Device& d) { return runOctree(d, full); });
  // The cameras' own abstentions, and free by agreement of k cameras (a free node then keeps
  // every camera's vote and is tested for all of their changes).
  for (const Size& s : {Size{4, 64, 48, 6}, Size{8, 160, 120, 6}, Size{3, 641, 479, 5}, Size{8, 1920, 1080, 5}})
    for (uint32_t k : {1u, 2u, 3u})
      for (bool abstain : {false, true})
        for (bool majority : {false, true}) {
          if (k == 1 && !abstain && !majority) continue;  // the cases above
          if (s.width == 1920 && (k != 2 || majority)) continue;
          if (majority && !abstain) continue;
          for (OctPattern p : {OctPattern::Spheres, OctPattern::Noise}) {
            if (p == OctPattern::Noise && s.width > 200) continue;
            OctCase c;
            c.cameras = s.cameras, c.width = s.width, c.height = s.height, c.depth = p == OctPattern::Noise ? 5 : s.depth;
            c.pattern = p, c.abstain = abstain, c.freeVotes = k, c.majority = majority;
            add("octree",
                std::to_string(s.cameras) + "x" + std::to_string(s.width) + "x" + std::to_string(s.height) + " depth " +
                    std::to_string(c.depth) + " " + octPatternName(p) + " statics" + (abstain ? " abstain" : "") +
                    " k" + std::to_string(k) + (majority ? " majority" : ""),
                [c](Device& d) { return runOctree(d, c); });
          }
        }
}

}  // namespace

HG_CONFORMANCE_FAMILY(octree, addOctreeCases);

}  // namespace hg

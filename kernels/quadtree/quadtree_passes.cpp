#include "engine/error.h"
#include "quadtree/quadtree.h"

namespace hg {

ResourceHandle addQuadtreePasses(FrameGraph& graph, const std::string& prefix,
                                 const QuadtreeLayout& layout, ResourceHandle mask,
                                 ResourceHandle pyramid) {
  const ResourceHandle previous = graph.previous(pyramid);
  ResourceHandle current = pyramid;
  graph.addPass(
      prefix + ".base",
      [&](PassBuilder& b) {
        b.read(mask);
        b.read(previous);
        current = b.write(current);
        b.kernel("quadtree.base");
      },
      [=](PassContext& ctx) {
        const auto grid = layout.baseGrid();
        ctx.dispatch("quadtree.base",
                     {groupsFor(grid[0], HG_QUADTREE_LOCAL_X),
                      groupsFor(grid[1], HG_QUADTREE_LOCAL_Y), 1},
                     {mask, previous, current}, layout.baseParams(ctx.frameIndex() > 0));
      });
  // Levels 0 and 1 come from the base pass. One pass per further level: each reads the level
  // below, so the graph orders them with barriers.
  for (uint32_t l = 2; l < layout.levelCount(); ++l) {
    const ResourceHandle in = current;
    graph.addPass(
        prefix + ".level" + std::to_string(l),
        [&](PassBuilder& b) {
          current = b.readWrite(in);
          b.kernel("quadtree.reduce");
        },
        [=, out = ResourceHandle{in.id, in.version + 1}](PassContext& ctx) {
          const QuadtreeLevel& L = layout.level(l);
          ctx.dispatch("quadtree.reduce",
                       {groupsFor(L.pitch, HG_QUADTREE_LOCAL_X),
                        groupsFor(L.height, HG_QUADTREE_LOCAL_Y), 1},
                       {out}, layout.reduceParams(l));
        });
  }
  return current;
}

QuadtreeBuilder::QuadtreeBuilder(Device& device, uint32_t width, uint32_t height, bool download)
    : layout_(width, height),
      graph_(device),
      result_(layout_, std::vector<uint32_t>(layout_.words(), 0)) {
  const size_t maskBytes = size_t(width) * height;
  ResourceHandle mask = graph_.createTransient("mask", maskBytes);
  const ResourceHandle pyramid = graph_.createHistory("pyramid", layout_.bytes());
  graph_.addPass(
      "upload mask", [&](PassBuilder& b) { mask = b.write(mask, AccessTransferWrite); },
      [this, mask, maskBytes](PassContext& ctx) { ctx.upload(mask, mask_, maskBytes); });
  const ResourceHandle built = addQuadtreePasses(graph_, "quadtree", layout_, mask, pyramid);
  if (download) {
    graph_.addPass(
        "download pyramid",
        [&](PassBuilder& b) {
          b.read(built, AccessTransferRead);
          b.sideEffect();
        },
        [this, built](PassContext& ctx) {
          ctx.download(built, result_.words().data(), layout_.bytes());
        });
  }
  graph_.compile();
}

const QuadtreePyramid& QuadtreeBuilder::build(const uint8_t* mask) {
  mask_ = mask;
  graph_.execute();
  return result_;
}

}  // namespace hg

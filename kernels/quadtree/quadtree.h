#pragma once
// The quadtree family's host side: pyramid layout, the host-side pyramid with its rectangle
// queries, the compact transfer encoding, the reference, and the frame-graph passes.
// Paper 000 §2.2.2, Figure 7: quadtrees over silhouettes (0 background, 255 foreground) and
// robot occlusion masks (0 free, 255 robot); nodes are empty, full or mixed, plus a per-node
// "changed since the previous frame" flag for the incremental octree update.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/frame_graph.h"
#include "quadtree/quadtree_params.h"

namespace hg {

enum class NodeState : uint8_t { Empty = 0, Full = 1, Mixed = 2 };
const char* nodeStateName(NodeState s);

struct QuadtreeLevel {
  uint32_t width = 0, height = 0;  // nodes
  uint32_t pitch = 0;              // words per row
  uint32_t offset = 0;             // word offset of the `any` plane
  uint32_t plane = 0;              // words per plane (pitch * height)
};

class QuadtreeLayout {
 public:
  QuadtreeLayout() = default;
  // Throws InputError for a zero or absurd (> 65536) dimension.
  QuadtreeLayout(uint32_t width, uint32_t height);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t levelCount() const { return static_cast<uint32_t>(levels_.size()); }
  uint32_t topLevel() const { return levelCount() - 1; }
  const QuadtreeLevel& level(uint32_t l) const { return levels_.at(l); }
  uint32_t words() const { return words_; }
  size_t bytes() const { return size_t(words_) * 4; }
  bool operator==(const QuadtreeLayout& o) const { return width_ == o.width_ && height_ == o.height_; }

  QuadtreeBaseParams baseParams(bool hasPrevious) const;
  // Invocations of quadtree.base: one per level-1 word (which builds levels 0 and 1).
  std::array<uint32_t, 2> baseGrid() const;
  QuadtreeReduceParams reduceParams(uint32_t dstLevel) const;

 private:
  uint32_t width_ = 0, height_ = 0, words_ = 0;
  std::vector<QuadtreeLevel> levels_;
};

// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// A pyramid downloaded to the host, with the queries the octree update makes per node.
class QuadtreePyramid {
 public:
  QuadtreePyramid() = default;
  QuadtreePyramid(QuadtreeLayout layout, std::vector<uint32_t> words);

  const QuadtreeLayout& layout() const { return layout_; }
  const std::vector<uint32_t>& words() const { return words_; }
  std::vector<uint32_t>& words() { return words_; }

  NodeState state(uint32_t level, uint32_t x, uint32_t y) const;
  bool changed(uint32_t level, uint32_t x, uint32_t y) const;

  // State of the image pixels inside `rect` (clipped to the image): empty, full or mixed;
  // nullopt when the rectangle misses the image entirely. Walks down from the root and stops at
  // coherent nodes, and as soon as the answer is known to be mixed. `visited` counts nodes.
  std::optional<NodeState> query(PixelRect rect, uint32_t* visited = nullptr) const;
  // Whether any pixel inside `rect` changed since the previous frame; unchanged nodes end the
  // descent at once.
  bool anyChanged(PixelRect rect, uint32_t* visited = nullptr) const;

  bool operator==(const QuadtreePyramid& o) const {
    return layout_ == o.layout_ && words_ == o.words_;
  }

  // The change flags made again from the node states, against `previous` (same layout) or, with
  // none, every in-image pixel changed: exactly what the quadtree family computes for a frame
  // whose previous frame was `previous`. A receiver that missed frames, or got them out of the
  // sender's order, makes its own change flags against what it last used.
  void rebaseChanges(const QuadtreePyramid* previous);
  // Every change flag cleared (a pyramid sent for its states alone encodes smaller).
  void clearChanges();
  // The mask grown to whole blocks of 2^level pixels: a block with any pixel set is all set (the
  // `any` plane of that level). Change flags against `previous` (nullptr: all changed). For a
  // mask whose set pixels may only grow safely (a camera's "cannot tell" pixels): coarser, it
  // encodes in fewer bytes.
  QuadtreePyramid coarsened(uint32_t level, const QuadtreePyramid* previous) const;
  // Level 0 as a mask, 0 or 255 per pixel (the level is the pixels themselves).
  std::vector<uint8_t> mask() const;
  void mask(std::vector<uint8_t>& out) const;

 private:
  bool bit(uint32_t level, uint32_t planeIndex, uint32_t x, uint32_t y) const;
  QuadtreeLayout layout_;
  std::vector<uint32_t> words_;
};

// Compact encoding for camera-to-server transfer: a header, then the node states top-down with
// a node's state present only when its parent is mixed (2 bits per node, 1 bit per pixel), then
// the change flags the same way under changed parents. decode(encode(p)) == p, bit for bit.
std::vector<uint8_t> encodeQuadtree(const QuadtreePyramid& pyramid);
// Throws InputError naming the problem on a truncated or malformed encoding.
QuadtreePyramid decodeQuadtree(std::span<const uint8_t> bytes);
// The same into `out`, reusing its storage when the size matches (a receiver decoding every
// frame of a camera touches no fresh memory). On an error `out` holds garbage.
void decodeQuadtree(std::span<const uint8_t> bytes, QuadtreePyramid& out);

// The reference pyramid of a mask given the previous frame's pyramid (nullptr: no previous
// frame). Runs the reference kernels over the whole grid on the calling thread.
std::vector<uint32_t> quadtreeReference(const QuadtreeLayout& layout, const uint8_t* mask,
                                        const uint32_t* previous);

// Adds the passes that build a pyramid from `mask` (width*height bytes, version as given) into
// the history resource `pyramid` (layout.bytes() bytes), comparing against previous(pyramid).
// Passes are named "<prefix>.base", "<prefix>.level<L>". Returns the final pyramid version.
ResourceHandle addQuadtreePasses(FrameGraph& graph, const std::string& prefix,
                                 const QuadtreeLayout& layout, ResourceHandle mask,
                                 ResourceHandle pyramid);

// A ready-made graph: upload a host mask, build the pyramid, download it. Used by the CLI, the
// conformance suite and the benchmarks.
class QuadtreeBuilder {
 public:
  QuadtreeBuilder(Device& device, uint32_t width, uint32_t height, bool download = true);
  // Builds the pyramid of `mask` (width*height bytes) against the previous call's pyramid.
  const QuadtreePyramid& build(const uint8_t* mask);
  const QuadtreePyramid& pyramid() const { return result_; }
  FrameGraph& graph() { return graph_; }
  const QuadtreeLayout& layout() const { return layout_; }

 private:
  QuadtreeLayout layout_;
  FrameGraph graph_;
  const uint8_t* mask_ = nullptr;
  QuadtreePyramid result_;
};

}  // namespace hg

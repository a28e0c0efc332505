#include "host/segment/camera_node.h"

#include "engine/error.h"

namespace hg {

CameraNode::CameraNode(Device& device, uint32_t width, uint32_t height, SegmentOptions options, bool robotMask,
                       CameraNodeOutputs outputs)
    : device_(device), width_(width), height_(height), options_(options), robotMask_(robotMask) {
  options_.validate();
  if (width == 0 || height == 0 || size_t(width) * height > (size_t(1) << 28))
    throw InputError("camera node: bad image size " + std::to_string(width) + "x" + std::to_string(height));
  layout_ = QuadtreeLayout(width, height);
  pyramid_ = QuadtreePyramid(layout_, std::vector<uint32_t>(layout_.words(), 0));
  table_ = segmentSigmoidTable(options_);
  const uint32_t pixels = width * height;
  const size_t plane = size_t(segmentGroups(pixels)) * 4;
  if (outputs.probability) probability_.resize(pixels);
  if (outputs.silhouette) silhouette_.resize(pixels);
  if (outputs.bnnProbability) bnnProbability_.resize(pixels);
  if (outputs.abstention) abstention_.resize(pixels);
  if (outputs.frame) frameSeen_.resize(size_t(pixels) * 3);
  if (outputs.abstention && outputs.pyramid) abstentionPyramid_ = pyramid_;

  graph_ = std::make_unique<FrameGraph>(device_);
  FrameGraph& g = *graph_;
  ResourceHandle frame = g.createTransient("frame", plane * 3);
  ResourceHandle mask;
  if (robotMask_) mask = g.createTransient("robot mask", plane);
  model_ = g.createPersistent("model", segmentModelBytes(options_, pixels));
  ResourceHandle table = g.createPersistent("sigmoid table", 256);
  const ResourceHandle silhouette = g.createHistory("silhouette", plane);
  g.addPass(
      "upload",
      [&](PassBuilder& b) {
        frame = b.write(frame, AccessTransferWrite);
        if (robotMask_) mask = b.write(mask, AccessTransferWrite);
        table = b.write(table, AccessTransferWrite);
      },
      [this, frame, mask, table, pixels](PassContext& ctx) {
        ctx.upload(frame, rgb_, size_t(pixels) * 3);
        if (robotMask_) ctx.upload(mask, mask_, pixels);
        // 256 bytes: cheaper to send each frame than to track whether the buffer is fresh.
        ctx.upload(table, table_.data(), table_.size());
      });
  const SegmentHandles seg =
      addSegmentPasses(g, "segment", options_, width, height, frame, mask, model_, table, silhouette, &frame_);
  gains_ = seg.gains;
  ResourceHandle built, abstain, abstainBuilt;
  if (outputs.pyramid) {
    const ResourceHandle history = g.createHistory("silhouette pyramid", layout_.bytes());
    built = addQuadtreePasses(g, "quadtree", layout_, seg.silhouette, history);
  }
  if (outputs.abstention) {
    abstain = addSegmentAbstainPass(g, "segment", options_, width, height, seg);
    if (outputs.pyramid) {
      const ResourceHandle history = g.createHistory("abstention pyramid", layout_.bytes());
      abstainBuilt = addQuadtreePasses(g, "abstention.quadtree", layout_, abstain, history);
    }
  }
  g.addPass(
      "download",
      [&](PassBuilder& b) {
        if (outputs.probability) b.read(seg.probability, AccessTransferRead);
        if (outputs.bnnProbability) b.read(seg.bnnProbability, AccessTransferRead);
        if (outputs.silhouette || !outputs.pyramid) b.read(seg.silhouette, AccessTransferRead);
        if (outputs.pyramid) b.read(built, AccessTransferRead);
        if (outputs.abstention) b.read(abstain, AccessTransferRead);
        if (abstainBuilt.valid()) b.read(abstainBuilt, AccessTransferRead);
        if (outputs.frame) b.read(seg.frame, AccessTransferRead);
        b.sideEffect();
      },
      [this, seg, built, abstain, abstainBuilt, pixels, outputs](PassContext& ctx) {
        if (outputs.probability) ctx.download(seg.probability, probability_.data(), pixels);
        if (outputs.bnnProbability) ctx.download(seg.bnnProbability, bnnProbability_.data(), pixels);
        if (outputs.silhouette) ctx.download(seg.silhouette, silhouette_.data(), pixels);
        if (outputs.pyramid) ctx.download(built, pyramid_.words().data(), layout_.bytes());
        if (outputs.abstention) ctx.download(abstain, abstention_.data(), pixels);
        if (abstainBuilt.valid()) ctx.download(abstainBuilt, abstentionPyramid_.words().data(), layout_.bytes());
        if (outputs.frame) ctx.download(seg.frame, frameSeen_.data(), frameSeen_.size());
      });
  g.compile();
}

void CameraNode::step(const uint8_t* rgb, const uint8_t* mask) {
  if (robotMask_ && !mask) throw std::logic_error("camera node built for a robot mask ran without one");
  rgb_ = rgb;
  mask_ = mask;
  graph_->execute();
  ++frame_;
}

std::vector<uint8_t> CameraNode::model() {
  Buffer& b = graph_->persistentBuffer(model_);
  std::vector<uint8_t> out(b.size());
  device_.download(b, 0, out.data(), out.size());
  return out;
}

std::vector<uint32_t> CameraNode::gains() {
  if (!gains_.valid()) return {};
  Buffer& b = graph_->persistentBuffer(gains_);
  std::vector<uint32_t> out(b.size() / 4);
  device_.download(b, 0, out.data(), b.size());
  return out;
}

}  // namespace hg

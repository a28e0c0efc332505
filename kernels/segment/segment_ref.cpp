// CPU reference of the segment family (the specification the GLSL and OpenCL versions match bit
// for bit) and the family's registration. The per-pixel arithmetic is segment_core.h.
#include <algorithm>
#include <cstring>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "segment/segment.cl.h"
#include "segment/segment.h"
#include "segment/segment_core.h"
#include "segment/segment_fast.h"
#if HG_HAVE_SPIRV
#include "segment/segment_abstain.spv.h"
#include "segment/segment_bnn.spv.h"
#include "segment/segment_spatial.spv.h"
#endif

namespace hg {
namespace {

// Pixel i's patterns from the model's planes (segment_params.h layout).
SegPixel loadPixel(const uint8_t* model, size_t plane, uint32_t patterns, size_t i) {
  const uint16_t* weights = reinterpret_cast<const uint16_t*>(model + 3 * size_t(patterns) * plane);
  SegPixel m{};
  for (uint32_t k = 0; k < patterns; ++k) {
    m.r[k] = model[(3 * k + 0) * plane + i];
    m.g[k] = model[(3 * k + 1) * plane + i];
    m.b[k] = model[(3 * k + 2) * plane + i];
    m.w[k] = weights[k * plane + i];
  }
  return m;
}

// Invocation g of segment.bnn: pixels 4g .. 4g+3.
void bnnInvocation(const SegmentBnnParams& p, const uint8_t* rgb, const uint8_t* mask, const uint8_t* prev,
                   uint8_t* model, uint8_t* prob, uint32_t g) {
  if (g >= p.groups) return;
  const size_t plane = size_t(p.groups) * 4;  // bytes of one byte plane
  uint16_t* weights = reinterpret_cast<uint16_t*>(model + 3 * size_t(p.patterns) * plane);
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    if (i >= p.pixels) {
      prob[i] = 0;
      continue;
    }
    const SegPixel m = loadPixel(model, plane, p.patterns, i);
    const bool robot = p.hasMask != 0 && mask[i] != 0;
    const bool prevFg = p.hasPrevious != 0 && prev[i] != 0;
    const SegResult res = segmentPixel(p, m, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], robot, prevFg);
    for (uint32_t k = 0; k < p.patterns; ++k) {
      model[(3 * k + 0) * plane + i] = uint8_t(res.model.r[k]);
      model[(3 * k + 1) * plane + i] = uint8_t(res.model.g[k]);
      model[(3 * k + 2) * plane + i] = uint8_t(res.model.b[k]);
      weights[k * plane + i] = uint16_t(res.model.w[k]);
    }
    prob[i] = uint8_t(res.prob);
  }
}

// Invocation g of segment.spatial.
void spatialInvocation(const SegmentSpatialParams& p, const uint8_t* in, const uint8_t* table, uint8_t* out,
                       uint8_t* sil, uint32_t g) {
  if (g >= p.groups) return;
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    uint32_t v = 0;
    if (i < p.pixels) {
      const int x = int(i % p.width), y = int(i / p.width);
      if (p.passThrough) {
        v = in[i];
      } else {
        uint32_t sum = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int sx = std::clamp(x + dx, 0, int(p.width) - 1);
            const int sy = std::clamp(y + dy, 0, int(p.height) - 1);
            sum += uint32_t((dx == 0 ? 2 : 1) * (dy == 0 ? 2 : 1)) * in[size_t(sy) * p.width + sx];
          }
        v = table[(sum + 8) >> 4];
      }
    }
    out[i] = uint8_t(v);
    if (p.writeSilhouette) sil[i] = i < p.pixels && v >= p.fgThreshold ? 255 : 0;
  }
}

// Invocation g of segment.abstain.
void abstainInvocation(const SegmentAbstainParams& p, const uint8_t* rgb, const uint8_t* model, const uint8_t* prob,
                       const uint8_t* sil, uint8_t* out, uint32_t g) {
  if (g >= p.groups) return;
  const size_t plane = size_t(p.groups) * 4;
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    if (i >= p.pixels) {
      out[i] = 0;
      continue;
    }
    const SegPixel m = loadPixel(model, plane, p.patterns, i);
    out[i] = segAbstains(p, m, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], prob[i], sil[i] != 0) ? 255 : 0;
  }
}

template <class F>
void forEachInvocation1D(const CpuKernelArgs& a, F&& f) {
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const auto id = a.groupId(g);
    for (uint32_t lx = 0; lx < a.localSize[0]; ++lx) f(id[0] * a.localSize[0] + lx);
  }
}

void bnnRef(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentBnnParams>();
  forEachInvocation1D(a, [&](uint32_t g) {
    bnnInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint8_t>(),
                  a.buffers[2].as<const uint8_t>(), a.buffers[3].as<uint8_t>(), a.buffers[4].as<uint8_t>(), g);
  });
}

void spatialRef(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentSpatialParams>();
  forEachInvocation1D(a, [&](uint32_t g) {
    spatialInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[2].as<const uint8_t>(),
                      a.buffers[1].as<uint8_t>(), a.buffers[3].as<uint8_t>(), g);
  });
}

void abstainRef(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentAbstainParams>();
  forEachInvocation1D(a, [&](uint32_t g) {
    abstainInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint8_t>(),
                      a.buffers[2].as<const uint8_t>(), a.buffers[3].as<const uint8_t>(), a.buffers[4].as<uint8_t>(), g);
  });
}

}  // namespace

void segmentAbstainReference(const SegmentAbstainParams& p, const uint8_t* rgb, const uint32_t* model,
                             const uint8_t* probability, const uint8_t* silhouette, uint8_t* abstain) {
  for (uint32_t g = 0; g < p.groups; ++g)
    abstainInvocation(p, rgb, reinterpret_cast<const uint8_t*>(model), probability, silhouette, abstain, g);
}

void segmentBnnReference(const SegmentBnnParams& p, const uint8_t* rgb, const uint8_t* mask,
                         const uint8_t* prevSilhouette, uint32_t* model, uint8_t* prob) {
  for (uint32_t g = 0; g < p.groups; ++g)
    bnnInvocation(p, rgb, mask, prevSilhouette, reinterpret_cast<uint8_t*>(model), prob, g);
}

void segmentSpatialReference(const SegmentSpatialParams& p, const uint8_t* in, const uint8_t* table,
                             uint8_t* out, uint8_t* silhouette) {
  for (uint32_t g = 0; g < p.groups; ++g) spatialInvocation(p, in, table, out, silhouette, g);
}

SegmentReference::SegmentReference(const SegmentOptions& options, uint32_t width, uint32_t height)
    : options_(options), width_(width), height_(height) {
  options_.validate();
  const size_t plane = size_t(segmentGroups(width * height)) * 4;
  model_.assign(segmentModelBytes(options_, width * height) / 4, 0);
  rgb_.assign(plane * 3, 0);
  mask_.assign(plane, 0);
  probability_.assign(plane, 0);
  silhouette_.assign(plane, 0);
  abstention_.assign(plane, 0);
  scratch_.assign(plane, 0);
  table_ = segmentSigmoidTable(options_);
}

void SegmentReference::run(const uint8_t* rgb, const uint8_t* mask) {
  const uint32_t pixels = width_ * height_;
  std::memcpy(rgb_.data(), rgb, size_t(pixels) * 3);
  if (mask) std::memcpy(mask_.data(), mask, pixels);
  const SegmentBnnParams bp = segmentBnnParams(options_, pixels, frame_, mask != nullptr);
  segmentBnnReference(bp, rgb_.data(), mask_.data(), silhouette_.data(), model_.data(), scratch_.data());
  SegmentSpatialParams sp{};
  sp.width = width_;
  sp.height = height_;
  sp.pixels = pixels;
  sp.groups = bp.groups;
  sp.fgThreshold = options_.fgThreshold;
  sp.passThrough = options_.spatialIterations == 0 ? 1 : 0;
  const uint32_t passes = std::max(1u, options_.spatialIterations);
  for (uint32_t it = 0; it < passes; ++it) {
    sp.writeSilhouette = it + 1 == passes ? 1 : 0;
    segmentSpatialReference(sp, scratch_.data(), table_.data(), probability_.data(), silhouette_.data());
    if (it + 1 < passes) std::swap(scratch_, probability_);
  }
  segmentAbstainReference(segmentAbstainParams(options_, pixels), rgb_.data(), model_.data(), probability_.data(),
                          silhouette_.data(), abstention_.data());
  ++frame_;
}

namespace {

void registerSegmentKernels(KernelRegistry& r) {
  KernelDesc bnn;
  bnn.name = "segment.bnn";
  bnn.bufferCount = 5;
  bnn.paramBytes = sizeof(SegmentBnnParams);
  bnn.localSize = {HG_SEGMENT_LOCAL_X, 1, 1};
  bnn.cpuReference = bnnRef;
  bnn.cpuFast = segmentBnnFast;
  bnn.openclSource = hg_cl_segment;
  bnn.openclEntry = "segment_bnn";
  KernelDesc spatial = bnn;
  spatial.name = "segment.spatial";
  spatial.bufferCount = 4;
  spatial.paramBytes = sizeof(SegmentSpatialParams);
  spatial.cpuReference = spatialRef;
  spatial.cpuFast = segmentSpatialFast;
  spatial.openclEntry = "segment_spatial";
  KernelDesc abstain = bnn;
  abstain.name = "segment.abstain";
  abstain.bufferCount = 5;
  abstain.paramBytes = sizeof(SegmentAbstainParams);
  abstain.cpuReference = abstainRef;
  abstain.cpuFast = segmentAbstainFast;
  abstain.openclEntry = "segment_abstain";
#if HG_HAVE_SPIRV
  bnn.spirv = hg_spv_segment_bnn;
  spatial.spirv = hg_spv_segment_spatial;
  abstain.spirv = hg_spv_segment_abstain;
#endif
  r.add(std::move(bnn));
  r.add(std::move(spatial));
  r.add(std::move(abstain));
}

}  // namespace

HG_KERNEL_FAMILY(segment, registerSegmentKernels);

}  // namespace hg

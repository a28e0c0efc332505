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
#include "segment/segment_compensate.spv.h"
#include "segment/segment_event.spv.h"
#include "segment/segment_gain.spv.h"
#include "segment/segment_spatial.spv.h"
#endif

namespace hg {

SegPixel segmentLoadPixel(const uint8_t* model, size_t plane, uint32_t patterns, size_t i) {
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

namespace {

// Invocation g of segment.bnn: pixels 4g .. 4g+3.
void bnnInvocation(const SegmentBnnParams& p, const uint8_t* rgb, const uint8_t* mask, const uint8_t* prev,
                   uint8_t* model, uint8_t* prob, bool event, uint32_t g) {
  if (g >= p.groups) return;
  const size_t plane = size_t(p.groups) * 4;  // bytes of one byte plane
  uint16_t* weights = reinterpret_cast<uint16_t*>(model + 3 * size_t(p.patterns) * plane);
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    if (i >= p.pixels) {
      prob[i] = 0;
      continue;
    }
    const SegPixel m = segmentLoadPixel(model, plane, p.patterns, i);
    const bool robot = p.hasMask != 0 && mask[i] != 0;
    const bool prevFg = p.hasPrevious != 0 && prev[i] != 0;
    const SegResult res = segmentPixel(p, m, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], robot, prevFg, event);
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

// Pixel (x, y)'s correction in channel ch from a tile grid of gains (segment.gain's layout).
uint32_t correctionAt(const uint32_t* gains, uint32_t shift, uint32_t tilesX, uint32_t tilesY, uint32_t x,
                      uint32_t y, uint32_t ch) {
  const SegGainAxis ax = segGainAxis(x, shift, tilesX), ay = segGainAxis(y, shift, tilesY);
  auto at = [&](uint32_t tx, uint32_t ty) { return gains[(ty * tilesX + tx) * HG_SEGMENT_GAIN_WORDS + ch]; };
  return segGainMix(ax, ay, shift, at(ax.t0, ay.t0), at(ax.t1, ay.t0), at(ax.t0, ay.t1), at(ax.t1, ay.t1));
}

// Invocation g of segment.abstain.
void abstainInvocation(const SegmentAbstainParams& p, const uint8_t* rgb, const uint8_t* model, const uint8_t* prob,
                       const uint8_t* sil, const uint32_t* gains, uint8_t* out, uint32_t g) {
  if (g >= p.groups) return;
  const size_t plane = size_t(p.groups) * 4;
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    if (i >= p.pixels) {
      out[i] = 0;
      continue;
    }
    uint32_t c[3] = {HG_SEGMENT_GAIN_ONE, HG_SEGMENT_GAIN_ONE, HG_SEGMENT_GAIN_ONE};
    if (p.tileShift != 0)
      for (uint32_t ch = 0; ch < 3; ++ch)
        c[ch] = correctionAt(gains, p.tileShift, p.tilesX, p.tilesY, uint32_t(i % p.width), uint32_t(i / p.width), ch);
    const SegPixel m = segmentLoadPixel(model, plane, p.patterns, i);
    out[i] = segAbstains(p, m, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], prob[i], sil[i] != 0, c[0], c[1], c[2]) ? 255
                                                                                                                  : 0;
  }
}

// Invocation t of segment.gain: tile t's corrections (segment_params.h).
void gainInvocation(const SegmentGainParams& p, const uint8_t* rgb, const uint8_t* mask, const uint8_t* prev,
                    const uint8_t* model, uint32_t* gains, uint32_t t) {
  if (t >= p.tilesX * p.tilesY) return;
  uint32_t* out = gains + size_t(t) * HG_SEGMENT_GAIN_WORDS;
  if (p.firstFrame) {
    out[0] = out[1] = out[2] = HG_SEGMENT_GAIN_ONE;
    out[3] = out[4] = 0;
    return;
  }
  const size_t plane = size_t(p.groups) * 4;
  const uint32_t T = 1u << p.tileShift, step = 1u << p.sampleShift;
  const uint32_t x0 = (t % p.tilesX) * T, y0 = (t / p.tilesX) * T;
  const uint32_t x1 = std::min(p.width, x0 + T), y1 = std::min(p.height, y0 + T);
  // Both passes visit the same samples; the second sums those near the first's median.
  auto forSamples = [&](auto&& f) {
    for (uint32_t y = y0; y < y1; y += step)
      for (uint32_t x = x0; x < x1; x += step) {
        const size_t i = size_t(y) * p.width + x;
        const SegPixel m = segmentLoadPixel(model, plane, p.patterns, i);
        const uint32_t r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
        const SegGainSample s = segGainSample(p, m, r, g, b, p.hasMask && mask[i] != 0, p.hasPrevious && prev[i] != 0);
        if (s.ok) f(r, g, b, s, segGainBin(r + g + b, s.r + s.g + s.b));
      }
  };
  SegGainHist h{};
  uint32_t count = 0;
  forSamples([&](uint32_t, uint32_t, uint32_t, const SegGainSample&, uint32_t bin) {
    ++h.n[bin];
    ++count;
  });
  out[3] = out[4] = 0;
  if (count < p.countMin) return;
  const uint32_t med = segGainMedian(h, count);
  out[4] = med + 1;
  uint32_t n = 0, sm[3] = {0, 0, 0}, sr[3] = {0, 0, 0};
  forSamples([&](uint32_t r, uint32_t g, uint32_t b, const SegGainSample& s, uint32_t bin) {
    if (bin + 1 < med || bin > med + 1) return;
    ++n;
    sm[0] += s.r, sm[1] += s.g, sm[2] += s.b;
    sr[0] += r, sr[1] += g, sr[2] += b;
  });
  const uint32_t lumRaw = sr[0] + sr[1] + sr[2];
  if (lumRaw < 24 * n) return;  // too dark at the sensor for a ratio: keep the last corrections
  // A tile lit unevenly by the change (a shadow's edge, a lamp's falloff) has no one ratio:
  // unless three quarters of its samples agree with the median it keeps its corrections.
  if (4 * n < 3 * count) return;
  // too dark at the sensor for a ratio: keep the last corrections
  const uint32_t lum = segGainCorrection(sm[0] + sm[1] + sm[2], lumRaw, 3 * n, HG_SEGMENT_GAIN_ONE);
  for (uint32_t ch = 0; ch < 3; ++ch) out[ch] = segGainCorrection(sm[ch], sr[ch], n, lum);
  out[3] = n;
}

// segment.event's single invocation (segment_params.h).
void eventInvocation(const SegmentGainParams& p, uint32_t* gains) {
  const uint32_t tiles = p.tilesX * p.tilesY;
  uint32_t estimated = 0, darker = 0, brighter = 0;
  for (uint32_t t = 0; t < tiles; ++t) {
    const uint32_t m = gains[t * HG_SEGMENT_GAIN_WORDS + 4];
    if (m == 0) continue;
    ++estimated;
    darker += m - 1 < HG_SEGMENT_EVENT_NEAR_LO ? 1 : 0;
    brighter += m - 1 > HG_SEGMENT_EVENT_NEAR_HI ? 1 : 0;
  }
  uint32_t* out = gains + size_t(tiles) * HG_SEGMENT_GAIN_WORDS;
  out[0] = segEventFires(estimated, darker, brighter, tiles) ? 1 : 0;
  out[1] = darker;
  out[2] = brighter;
  out[3] = estimated;
}

// Invocation g of segment.compensate.
void compensateInvocation(const SegmentGainParams& p, const uint8_t* rgb, const uint32_t* gains, uint8_t* out,
                          uint32_t g) {
  if (g >= p.groups) return;
  for (uint32_t j = 0; j < 4; ++j) {
    const size_t i = size_t(g) * 4 + j;
    for (uint32_t ch = 0; ch < 3; ++ch) {
      uint32_t v = 0;
      if (i < p.pixels) {
        const uint32_t c = correctionAt(gains, p.tileShift, p.tilesX, p.tilesY, uint32_t(i % p.width),
                                        uint32_t(i / p.width), ch);
        v = segCompensate(rgb[3 * i + ch], c);
      }
      out[3 * i + ch] = uint8_t(v);
    }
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
  const bool event = p.lightEvent != 0 && a.buffers[5].as<const uint32_t>()[p.eventWord] != 0;
  forEachInvocation1D(a, [&](uint32_t g) {
    bnnInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint8_t>(),
                  a.buffers[2].as<const uint8_t>(), a.buffers[3].as<uint8_t>(), a.buffers[4].as<uint8_t>(), event, g);
  });
}

void eventRef(const CpuKernelArgs& a) {
  if (a.groupBegin == 0) eventInvocation(a.param<SegmentGainParams>(), a.buffers[0].as<uint32_t>());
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
                      a.buffers[2].as<const uint8_t>(), a.buffers[3].as<const uint8_t>(),
                      a.buffers[5].as<const uint32_t>(), a.buffers[4].as<uint8_t>(), g);
  });
}

void gainRef(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentGainParams>();
  forEachInvocation1D(a, [&](uint32_t t) {
    gainInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint8_t>(),
                   a.buffers[2].as<const uint8_t>(), a.buffers[3].as<const uint8_t>(), a.buffers[4].as<uint32_t>(), t);
  });
}

void compensateRef(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentGainParams>();
  forEachInvocation1D(a, [&](uint32_t g) {
    compensateInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint32_t>(),
                         a.buffers[2].as<uint8_t>(), g);
  });
}

}  // namespace

void segmentAbstainReference(const SegmentAbstainParams& p, const uint8_t* rgb, const uint32_t* model,
                             const uint8_t* probability, const uint8_t* silhouette, const uint32_t* gains,
                             uint8_t* abstain) {
  for (uint32_t g = 0; g < p.groups; ++g)
    abstainInvocation(p, rgb, reinterpret_cast<const uint8_t*>(model), probability, silhouette, gains, abstain, g);
}

void segmentGainReference(const SegmentGainParams& p, const uint8_t* rgb, const uint8_t* mask,
                          const uint8_t* prevSilhouette, const uint32_t* model, uint32_t* gains) {
  for (uint32_t t = 0; t < p.tilesX * p.tilesY; ++t)
    gainInvocation(p, rgb, mask, prevSilhouette, reinterpret_cast<const uint8_t*>(model), gains, t);
}

void segmentCompensateReference(const SegmentGainParams& p, const uint8_t* rgb, const uint32_t* gains, uint8_t* out) {
  for (uint32_t g = 0; g < p.groups; ++g) compensateInvocation(p, rgb, gains, out, g);
}

void segmentBnnReference(const SegmentBnnParams& p, const uint8_t* rgb, const uint8_t* mask,
                         const uint8_t* prevSilhouette, uint32_t* model, const uint32_t* gains, uint8_t* prob) {
  const bool event = p.lightEvent != 0 && gains[p.eventWord] != 0;
  for (uint32_t g = 0; g < p.groups; ++g)
    bnnInvocation(p, rgb, mask, prevSilhouette, reinterpret_cast<uint8_t*>(model), prob, event, g);
}

void segmentEventReference(const SegmentGainParams& p, uint32_t* gains) { eventInvocation(p, gains);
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
  if (segmentGainStats(options_)) {
    raw_.assign(plane * 3, 0);
    gains_.assign(segmentGainWords(options_, width, height), 0);
  }
  mask_.assign(plane, 0);
  probability_.assign(plane, 0);
  silhouette_.assign(plane, 0);
  abstention_.assign(plane, 0);
  scratch_.assign(plane, 0);
  table_ = segmentSigmoidTable(options_);
}

void SegmentReference::run(const uint8_t* rgb, const uint8_t* mask) {
  const uint32_t pixels = width_ * height_;
  if (mask) std::memcpy(mask_.data(), mask, pixels);
  std::memcpy(rgb_.data(), rgb, size_t(pixels) * 3);
  if (segmentGainStats(options_)) {
    std::memcpy(raw_.data(), rgb, size_t(pixels) * 3);
    const SegmentGainParams gp = segmentGainParams(options_, width_, height_, frame_, mask != nullptr);
    segmentGainReference(gp, raw_.data(), mask_.data(), silhouette_.data(), model_.data(), gains_.data());
    if (options_.lightEvents) segmentEventReference(gp, gains_.data());
    if (options_.gainCompensation) segmentCompensateReference(gp, raw_.data(), gains_.data(), rgb_.data());
  }
  const SegmentBnnParams bp = segmentBnnParams(options_, width_, height_, frame_, mask != nullptr);
  segmentBnnReference(bp, rgb_.data(), mask_.data(), silhouette_.data(), model_.data(),
                      gains_.empty() ? nullptr : gains_.data(), scratch_.data());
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
  segmentAbstainReference(segmentAbstainParams(options_, width_, height_), rgb_.data(), model_.data(),
                          probability_.data(), silhouette_.data(), gains_.empty() ? nullptr : gains_.data(),
                          abstention_.data());
  ++frame_;
}

namespace {

void registerSegmentKernels(KernelRegistry& r) {
  KernelDesc bnn;
  bnn.name = "segment.bnn";
  bnn.bufferCount = 6;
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
  abstain.bufferCount = 6;
  KernelDesc gain = bnn;
  gain.name = "segment.gain";
  gain.bufferCount = 5;
  gain.paramBytes = sizeof(SegmentGainParams);
  gain.cpuReference = gainRef;
  gain.cpuFast = nullptr;
  gain.openclEntry = "segment_gain";
  KernelDesc event = gain;
  event.name = "segment.event";
  event.bufferCount = 1;
  event.cpuReference = eventRef;
  event.openclEntry = "segment_event";
  KernelDesc compensate = gain;
  compensate.name = "segment.compensate";
  compensate.bufferCount = 3;
  compensate.cpuReference = compensateRef;
  compensate.cpuFast = segmentCompensateFast;
  compensate.openclEntry = "segment_compensate";
#if HG_HAVE_SPIRV
  bnn.spirv = hg_spv_segment_bnn;
  spatial.spirv = hg_spv_segment_spatial;
  abstain.spirv = hg_spv_segment_abstain;
  gain.spirv = hg_spv_segment_gain;
  compensate.spirv = hg_spv_segment_compensate;
  event.spirv = hg_spv_segment_event;
#endif
  r.add(std::move(bnn));
  r.add(std::move(spatial));
  r.add(std::move(abstain));
  r.add(std::move(gain));
  r.add(std::move(compensate));
  r.add(std::move(event));
}

}  // namespace

HG_KERNEL_FAMILY(segment, registerSegmentKernels);

}  // namespace hg

// The segment family's options, parameter blocks and frame-graph passes.
#include <cmath>
#include <string>

#include "engine/error.h"
#include "segment/segment.h"
#include "segment/segment_core.h"

namespace hg {
namespace {

uint32_t fixed16(double v, uint32_t lo, uint32_t hi) {
  return std::clamp(uint32_t(std::lround(v * 65535.0)), lo, hi);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("segmentation option " + what);
}

}  // namespace

namespace {

uint32_t tileShiftOf(uint32_t tile) {
  uint32_t s = 0;
  while ((1u << s) < tile) ++s;
  return s;
}

}  // namespace

void SegmentOptions::setFrameRate(double fps) {
  if (!(fps > 0 && fps <= 10000)) throw InputError("frame rate must be in (0, 10000] frames per second");
  betaFast = std::min(0.5, 1.0 / (4.0 * fps));
  betaSlow = std::max(1.0 / 65536, 1.0 / (1800.0 * fps));
  trainingFrames = uint32_t(std::lround(1.5 * fps));
}

void SegmentOptions::validate() const {
  require(patterns >= 1 && patterns <= HG_SEGMENT_MAX_PATTERNS, "patterns must be 1..4");
  require(sigma >= 2 && sigma <= 36, "sigma must be in [2, 36] levels");
  require(activationMin > 0 && activationMin < 1, "activation threshold must be in (0, 1)");
  require(fgPrior > 0 && fgPrior < 1, "foreground prior must be in (0, 1)");
  require(betaFast > 0 && betaFast < 1 && betaSlow > 0 && betaSlow < 1, "learning rates must be in (0, 1)");
  require(newWeight > 0 && newWeight <= 1 && firstWeight > 0 && firstWeight <= 1, "weights must be in (0, 1]");
  require(followShift <= 7, "follow shift must be 0..7");
  require(fgThreshold >= 1 && fgThreshold <= 255, "threshold must be 1..255");
  require(spatialIterations <= 4, "spatial iterations must be 0..4");
  require(spatialGain > 0 && spatialGain <= 100, "spatial gain must be in (0, 100]");
  require(spatialCentre > 0 && spatialCentre < 1, "spatial centre must be in (0, 1)");
  require(hueToleranceDeg > 0 && hueToleranceDeg <= 75, "hue tolerance must be in (0, 75] degrees");
  require(saturationMin >= 0 && saturationMin < 1, "saturation threshold must be in [0, 1)");
  require(abstainProbability > 0 && abstainProbability <= 1, "abstention probability must be in (0, 1]");
  require(darkLevel <= 255, "dark level must be 0..255");
  require(clipLevel >= 1 && clipLevel <= 256, "clip level must be 1..256");
  require(gainTile == 0 || (gainTile >= 8 && gainTile <= 128 && (gainTile & (gainTile - 1)) == 0),
          "gain tile must be 0 (off) or a power of two in [8, 128] pixels");
  require(abstainDistance >= 0 && abstainDistance <= 442, "abstention distance must be in [0, 442] levels");
  require(blendWeight >= 0 && blendWeight <= 1, "blend weight must be in [0, 1] (0: off)");
  const int hx = 2 * robotColour[0] - robotColour[1] - robotColour[2];
  const int hy = robotColour[1] - robotColour[2];
  require(!robotHue || hx != 0 || hy != 0, "robot colour must have a hue (it is grey)");
}

uint32_t segmentGroups(uint32_t pixels) { return (pixels + 3) / 4; }

size_t segmentModelBytes(const SegmentOptions& o, uint32_t pixels) {
  return size_t(segmentGroups(pixels)) * 4 * 5 * o.patterns;
}

double segmentModelBytesPerPixel(const SegmentOptions& o) { return 5.0 * o.patterns; }

SegmentBnnParams segmentBnnParams(const SegmentOptions& o, uint32_t width, uint32_t height, uint64_t frame,
                                  bool hasMask) {
  const uint32_t pixels = width * height;
  SegmentBnnParams p{};
  if (o.lightEvents && segmentGainStats(o)) {
    const SegmentGainParams g = segmentGainParams(o, width, height, frame, hasMask);
    p.lightEvent = 1;
    p.eventWord = g.tilesX * g.tilesY * HG_SEGMENT_GAIN_WORDS;
  }
  p.pixels = pixels;
  p.groups = segmentGroups(pixels);
  p.patterns = o.patterns;
  p.clampDiff = std::min(147u, uint32_t(std::ceil(4 * o.sigma)));
  p.kernelMul = std::max(1u, uint32_t(std::lround(4096.0 / (o.sigma * o.sigma))));
  p.activationMin = fixed16(o.activationMin, 1, 65535);
  p.fgPrior = fixed16(o.fgPrior, 1, 65535);
  p.betaFast = std::clamp(uint32_t(std::lround(o.betaFast * 65536.0)), 1u, 65535u);
  p.betaSlow = std::clamp(uint32_t(std::lround(o.betaSlow * 65536.0)), 1u, 65535u);
  p.newWeight = fixed16(o.newWeight, 1, 65535);
  p.firstWeight = fixed16(o.firstWeight, 1, 65535);
  p.followShift = o.followShift;
  p.firstFrame = frame == 0 ? 1 : 0;
  p.training = frame < o.trainingFrames ? 1 : 0;
  p.hasPrevious = frame > 0 ? 1 : 0;
  p.fgThreshold = o.fgThreshold;
  p.hasMask = hasMask ? 1 : 0;
  const double hx = 4.0 * (2 * o.robotColour[0] - o.robotColour[1] - o.robotColour[2]);
  const double hy = 7.0 * (o.robotColour[1] - o.robotColour[2]);
  const double len = std::hypot(hx, hy);
  p.robotX = len > 0 ? int32_t(std::lround(256 * hx / len)) : 0;
  p.robotY = len > 0 ? int32_t(std::lround(256 * hy / len)) : 0;
  p.hueTan = uint32_t(std::lround(256 * std::tan(o.hueToleranceDeg * M_PI / 180)));
  p.satMin = uint32_t(std::lround(256 * o.saturationMin));
  p.valueMin = o.valueMin;
  if (!o.robotHue) p.hueTan = 0, p.valueMin = 256;  // nothing under the mask looks like the robot
  p.weightGateOwn = o.weightGateOwn ? 1 : 0;
  if (o.blendWeight > 0) {
    p.blendWeightMin = fixed16(o.blendWeight, 1, 65535);
    // The firing radius: the largest squared distance at which a pattern neuron still fires.
    uint32_t d2 = 0;
    while (d2 < 3 * p.clampDiff * p.clampDiff && segActivationOf(p, d2 + 1) >= p.activationMin) ++d2;
    p.blendD2 = d2;
    p.blendSep2 = d2;
  }
  return p;
}


bool segmentGainStats(const SegmentOptions& o) { return o.gainTile != 0 && (o.gainCompensation || o.lightEvents); }

size_t segmentGainWords(const SegmentOptions& o, uint32_t width, uint32_t height) {
  const SegmentGainParams g = segmentGainParams(o, width, height, 0, false);
  return size_t(g.tilesX) * g.tilesY * HG_SEGMENT_GAIN_WORDS + HG_SEGMENT_EVENT_WORDS;
}

SegmentGainParams segmentGainParams(const SegmentOptions& o, uint32_t width, uint32_t height, uint64_t frame,
                                    bool hasMask) {
  SegmentGainParams p{};
  p.width = width;
  p.height = height;
  p.pixels = width * height;
  p.groups = segmentGroups(p.pixels);
  p.patterns = o.patterns;
  p.tileShift = tileShiftOf(std::max(8u, o.gainTile));
  const uint32_t T = 1u << p.tileShift;
  p.tilesX = (width + T - 1) / T;
  p.tilesY = (height + T - 1) / T;
  p.firstFrame = frame == 0 ? 1 : 0;
  p.hasMask = hasMask ? 1 : 0;
  p.hasPrevious = frame > 0 ? 1 : 0;
  p.weightMin = 65535 / 4;
  p.lumMin = 48;   // 16 a channel: darker patterns quantise the ratio too coarsely
  p.clipMax = 250;
  p.sampleShift = 1;
  // A quarter of a full tile's samples: a tile mostly hidden by people, the robot or clipping
  // keeps its last correction rather than trust a few pixels.
  const uint32_t side = T >> p.sampleShift;
  p.countMin = std::max(4u, side * side / 4);
  return p;
}

SegmentAbstainParams segmentAbstainParams(const SegmentOptions& o, uint32_t width, uint32_t height) {
  const uint32_t pixels = width * height;
  SegmentAbstainParams p{};
  p.pixels = pixels;
  p.width = width;
  if (o.gainTile != 0 && o.gainCompensation) {
    const SegmentGainParams g = segmentGainParams(o, width, height, 1, false);
    p.tileShift = g.tileShift;
    p.tilesX = g.tilesX;
    p.tilesY = g.tilesY;
  }
  p.groups = segmentGroups(pixels);
  p.patterns = o.patterns;
  p.probMin = o.abstainProbability >= 1 ? 256u : std::clamp(uint32_t(std::ceil(o.abstainProbability * 255.0)), 1u, 255u);
  p.darkMax = o.darkLevel;
  p.clipMin = o.clipLevel;
  p.looseMin2 = o.abstainDistance > 0 ? uint32_t(std::floor(o.abstainDistance * o.abstainDistance)) : 0xFFFFFFFFu;
  p.weightMin = 65535 / 4;
  const SegmentBnnParams bp = segmentBnnParams(o, width, height, 1, false);
  p.blendWeightMin = bp.blendWeightMin;
  p.blendSep2 = bp.blendSep2;
  p.blendD2 = bp.blendD2;
  return p;
}

std::vector<uint8_t> segmentSigmoidTable(const SegmentOptions& o) {
  std::vector<uint8_t> t(256);
  for (int v = 0; v < 256; ++v)
    t[v] = uint8_t(std::lround(255.0 / (1.0 + std::exp(-o.spatialGain * (v / 255.0 - o.spatialCentre)))));
  return t;
}

SegmentHandles addSegmentPasses(FrameGraph& graph, const std::string& prefix, const SegmentOptions& options,
                                uint32_t width, uint32_t height, ResourceHandle frame, ResourceHandle mask,
                                ResourceHandle model, ResourceHandle table, ResourceHandle silhouette,
                                const uint64_t* frameIndex) {
  options.validate();
  const uint32_t pixels = width * height;
  const uint32_t groups = segmentGroups(pixels);
  const Groups grid{groupsFor(groups, HG_SEGMENT_LOCAL_X), 1, 1};
  const ResourceHandle prevSil = graph.previous(silhouette);
  ResourceHandle prob = graph.createTransient(prefix + ".probability0", size_t(groups) * 4);
  const bool hasMask = mask.valid();
  ResourceHandle gains;
  if (segmentGainStats(options)) {
    // The tiles' statistics are taken from the sensor's frame against the model as it stood
    // before this frame; then the light-event verdict, and the corrections divided out, so that
    // everything after sees the compensated frame.
    const SegmentGainParams gp0 = segmentGainParams(options, width, height, 0, hasMask);
    const uint32_t tiles = gp0.tilesX * gp0.tilesY;
    gains = graph.createPersistent(prefix + ".gains", segmentGainWords(options, width, height) * 4);
    const Groups tileGrid{groupsFor(tiles, HG_SEGMENT_LOCAL_X), 1, 1};
    graph.addPass(
        prefix + ".gain",
        [&](PassBuilder& b) {
          b.read(frame);
          if (hasMask) b.read(mask);
          b.read(prevSil);
          b.read(model);
          b.readWrite(gains);
          b.kernel("segment.gain");
        },
        [=, gainsOut = ResourceHandle{gains.id, gains.version + 1}](PassContext& ctx) {
          ctx.dispatch("segment.gain", tileGrid, {frame, hasMask ? mask : prevSil, prevSil, model, gainsOut},
                       segmentGainParams(options, width, height, *frameIndex, hasMask));
        });
    gains = ResourceHandle{gains.id, gains.version + 1};
    if (options.lightEvents) {
      graph.addPass(
          prefix + ".event",
          [&](PassBuilder& b) {
            b.readWrite(gains);
            b.kernel("segment.event");
          },
          [=, gainsOut = ResourceHandle{gains.id, gains.version + 1}](PassContext& ctx) {
            ctx.dispatch("segment.event", Groups{1, 1, 1}, {gainsOut}, segmentGainParams(options, width, height, 1, hasMask));
          });
      gains = ResourceHandle{gains.id, gains.version + 1};
    }
  }
  if (options.gainCompensation && gains.valid()) {
    const ResourceHandle comp0 = graph.createTransient(prefix + ".compensated", size_t(groups) * 12);
    const ResourceHandle comp{comp0.id, comp0.version + 1};
    graph.addPass(
        prefix + ".compensate",
        [&](PassBuilder& b) {
          b.read(frame);
          b.read(gains);
          b.write(comp0);
          b.kernel("segment.compensate");
        },
        [=](PassContext& ctx) {
          ctx.dispatch("segment.compensate", grid, {frame, gains, comp}, segmentGainParams(options, width, height, 1, hasMask));
        });
    frame = comp;
  }
  graph.addPass(
      prefix + ".bnn",
      [&](PassBuilder& b) {
        b.read(frame);
        if (hasMask) b.read(mask);
        b.read(prevSil);
        if (gains.valid()) b.read(gains);
        b.readWrite(model);
        b.write(prob);
        b.kernel("segment.bnn");
      },
      [=, modelOut = ResourceHandle{model.id, model.version + 1},
       probOut = ResourceHandle{prob.id, prob.version + 1}](PassContext& ctx) {
        // Without light events binding 5 is not read; the previous silhouette stands in for it.
        ctx.dispatch("segment.bnn", grid,
                     {frame, hasMask ? mask : prevSil, prevSil, modelOut, probOut, gains.valid() ? gains : prevSil},
                     segmentBnnParams(options, width, height, *frameIndex, hasMask));
      });
  prob = ResourceHandle{prob.id, prob.version + 1};
  const ResourceHandle bnnProb = prob;
  const uint32_t passes = std::max(1u, options.spatialIterations);
  ResourceHandle silOut{silhouette.id, silhouette.version + 1};
  for (uint32_t it = 0; it < passes; ++it) {
    const bool last = it + 1 == passes;
    const ResourceHandle in = prob;
    const ResourceHandle out0 = graph.createTransient(prefix + ".probability" + std::to_string(it + 1), size_t(groups) * 4);
    const ResourceHandle out{out0.id, out0.version + 1};
    SegmentSpatialParams sp{};
    sp.width = width;
    sp.height = height;
    sp.pixels = pixels;
    sp.groups = groups;
    sp.writeSilhouette = last ? 1 : 0;
    sp.fgThreshold = options.fgThreshold;
    sp.passThrough = options.spatialIterations == 0 ? 1 : 0;
    graph.addPass(
        prefix + ".spatial" + std::to_string(it),
        [&](PassBuilder& b) {
          b.read(in);
          b.read(table);
          b.write(out0);
          if (last) b.write(silhouette);
          b.kernel("segment.spatial");
        },
        [=](PassContext& ctx) {
          ctx.dispatch("segment.spatial", grid, {in, out, table, last ? silOut : out}, sp);
        });
    prob = out;
  }
  return {frame, gains, prob, silOut, bnnProb, ResourceHandle{model.id, model.version + 1}};
}

ResourceHandle addSegmentAbstainPass(FrameGraph& graph, const std::string& prefix, const SegmentOptions& options,
                                     uint32_t width, uint32_t height, const SegmentHandles& seg) {
  const uint32_t pixels = width * height;
  const uint32_t groups = segmentGroups(pixels);
  const Groups grid{groupsFor(groups, HG_SEGMENT_LOCAL_X), 1, 1};
  const ResourceHandle out0 = graph.createTransient(prefix + ".abstention", size_t(groups) * 4);
  const ResourceHandle out{out0.id, out0.version + 1};
  const SegmentAbstainParams ap = segmentAbstainParams(options, width, height);
  graph.addPass(
      prefix + ".abstain",
      [&](PassBuilder& b) {
        b.read(seg.frame);
        b.read(seg.model);
        b.read(seg.probability);
        b.read(seg.silhouette);
        if (seg.gains.valid()) b.read(seg.gains);
        b.write(out0);
        b.kernel("segment.abstain");
      },
      [=](PassContext& ctx) {
        // Without compensation binding 5 is not read; the model stands in for it.
        ctx.dispatch("segment.abstain", grid,
                     {seg.frame, seg.model, seg.probability, seg.silhouette, out, seg.gains.valid() ? seg.gains : seg.model}, ap);
      });
  return out;
}

}  // namespace hg

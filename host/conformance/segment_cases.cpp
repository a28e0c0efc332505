// Conformance cases of the segment family: a short sequence through the device's camera-node
// graph (BNN, spatial network, binarization) against SegmentReference, frame after frame:
// probabilities, silhouettes, abstention masks, gain corrections and the learned model, bit for bit.
#include <cmath>
#include <random>

#include "host/conformance/conformance_cases.h"
#include "host/segment/camera_node.h"
#include "kernels/segment/segment.h"
#include "kernels/segment/segment_core.h"

namespace hg {

namespace {

enum class SegPattern { Noise, Scene, Flat, Full, Light, Sway };

const char* segPatternName(SegPattern p) {
  switch (p) {
    case SegPattern::Noise: return "noise";
    case SegPattern::Scene: return "scene";
    case SegPattern::Flat: return "flat";
    case SegPattern::Full: return "full";
    case SegPattern::Light: return "light";
    case SegPattern::Sway: return "sway";
  }
  return "?";
}

// Frame `f` of a pattern: rgb (w*h*3) and the robot mask (w*h).
void makeFrame(SegPattern pattern, uint32_t w, uint32_t h, uint32_t f, std::vector<uint8_t>& rgb,
               std::vector<uint8_t>& mask) {
  std::mt19937 noise(1234 + f);
  std::mt19937 base(99);  // the same background every frame
  rgb.resize(size_t(w) * h * 3);
  mask.assign(size_t(w) * h, 0);
  const int fx0 = int(f * w / 12), fx1 = fx0 + int(w / 3) + 1;   // a person walking right
  const int fy0 = int(h / 4), fy1 = int(h) - int(h / 5);
  const int rx0 = int(w / 2) - int(f * w / 20), rx1 = rx0 + int(w / 4) + 1;  // the robot moving left
  const int ry0 = int(h / 3), ry1 = ry0 + int(h / 3) + 1;
  const double gain = 1.0 + 0.02 * std::sin(0.7 * f);  // lighting drift
  // Light: at frame 4 the whole view drops to 45 % (a lamp switched off: a light event), from
  // frame 5 on its left part darkens further and its right brightens (a soft edge between), so
  // compensation has work in every tile.
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      uint8_t* p = &rgb[3 * i];
      const uint32_t b = base();
      const int n = int(noise() % 7) - 3;
      auto put = [&](int r, int g, int bl) {
        p[0] = uint8_t(std::clamp(int(r * gain) + n, 0, 255));
        p[1] = uint8_t(std::clamp(int(g * gain) + n, 0, 255));
        p[2] = uint8_t(std::clamp(int(bl * gain) + n, 0, 255));
      };
      switch (pattern) {
        case SegPattern::Noise: {
          const uint32_t v = noise();
          p[0] = uint8_t(v), p[1] = uint8_t(v >> 8), p[2] = uint8_t(v >> 16);
          mask[i] = (v >> 24) % 5 == 0 ? 255 : 0;
          break;
        }
        case SegPattern::Flat: put(90, 120, 100); break;
        case SegPattern::Light: {
          const double t = std::clamp((double(x) - 0.4 * w) / (0.2 * w + 1), 0.0, 1.0);
          const double k = f < 4 ? 1.0 : f < 5 ? 0.45 : 0.45 * (0.8 + 0.5 * t);
          const bool person = f >= 3 && int(x) >= fx0 && int(x) < fx1 && int(y) >= fy0 && int(y) < fy1;
          if (person)
            put(200, 60, 40);
          else
            put(int((b % 200 + 30) * k), int(((b >> 8) % 200 + 30) * k), int(((b >> 16) % 200 + 30) * k));
          break;
        }
        case SegPattern::Full: f < 3 ? put(90, 120, 100) : put(200, 40, 180); break;
        case SegPattern::Sway: {
          // Stripes of two colours with soft edges, swaying by up to 3 pixels with a period of 6
          // frames (a dynamic background: the mixes at the edges are blends), a person from frame 3.
          const double shift = 3.0 * std::sin(2 * M_PI * f / 6.0);
          const double u = std::fmod(double(x) + double(y / 4) + shift + 64.0, 8.0);
          const double t = std::clamp(std::abs(u - 4.0) - 1.0, 0.0, 2.0) / 2.0;
          const bool person = f >= 3 && int(x) >= fx0 && int(x) < fx1 && int(y) >= fy0 && int(y) < fy1;
          if (person)
            put(200, 60, 40);
          else
            put(int(40 + 150 * t), int(50 + 140 * t), int(30 + 120 * t));
          break;
        }
        case SegPattern::Scene: {
          const int xi = int(x), yi = int(y);
          const bool robot = xi >= rx0 && xi < rx1 && yi >= ry0 && yi < ry1;
          const bool person = f >= 3 && xi >= fx0 && xi < fx1 && yi >= fy0 && yi < fy1;
          if (robot) mask[i] = 255;
          if (person)
            put(40 + (x % 7) * 3, 70, 160);
          else if (robot)
            put(242 - int(y % 5) * 20, 140 - int(y % 5) * 12, 26);
          else
            put(int(b % 200) + 20, int((b >> 8) % 200) + 20, int((b >> 16) % 200) + 20);
          break;
        }
      }
    }
}

std::string describeByte(const char* what, size_t i, uint32_t w, uint8_t got, uint8_t want) {
  return std::string(what) + " differs at pixel (" + std::to_string(i % w) + ", " + std::to_string(i / w) + "): got " +
         std::to_string(got) + " expected " + std::to_string(want);
}

std::string runSegment(Device& dev, SegPattern pattern, uint32_t w, uint32_t h, const SegmentOptions& opt,
                       uint32_t frames) {
  const bool withMask = pattern == SegPattern::Scene || pattern == SegPattern::Noise;
  CameraNodeOutputs outputs;
  outputs.probability = true;
  outputs.silhouette = true;
  outputs.pyramid = false;
  outputs.abstention = true;
  CameraNode node(dev, w, h, opt, withMask, outputs);
  SegmentReference ref(opt, w, h);
  std::vector<uint8_t> rgb, mask;
  const size_t pixels = size_t(w) * h;
  bool eventSeen = false;
  for (uint32_t f = 0; f < frames; ++f) {
    makeFrame(pattern, w, h, f, rgb, mask);
    node.step(rgb.data(), withMask ? mask.data() : nullptr);
    ref.run(rgb.data(), withMask ? mask.data() : nullptr);
    const std::string at = "frame " + std::to_string(f) + ": ";
    for (size_t i = 0; i < pixels; ++i) {
      if (node.probability()[i] != ref.probability()[i])
        return at + describeByte("probability", i, w, node.probability()[i], ref.probability()[i]);
      if (node.silhouette()[i] != ref.silhouette()[i])
        return at + describeByte("silhouette", i, w, node.silhouette()[i], ref.silhouette()[i]);
      if (node.abstention()[i] != ref.abstention()[i])
        return at + describeByte("abstention", i, w, node.abstention()[i], ref.abstention()[i]);
    }
    const std::vector<uint32_t> gains = node.gains();
    if (opt.lightEvents && !ref.gains().empty()) {
      const SegmentGainParams gp = segmentGainParams(opt, w, h, f, withMask);
      const uint32_t* ev = &ref.gains()[size_t(gp.tilesX) * gp.tilesY * HG_SEGMENT_GAIN_WORDS];
      eventSeen = eventSeen || ev[0] != 0;
    }
    if (gains != ref.gains()) {
      for (size_t i = 0; i < gains.size(); ++i)
        if (gains[i] != ref.gains()[i])
          return at + "gain word " + std::to_string(i) + ": got " + std::to_string(gains[i]) + " expected " +
                 std::to_string(ref.gains()[i]);
      return at + "gain buffer sizes differ";
    }
  }
  // The light pattern must exercise segment.bnn's re-learning branch wherever a tile is large
  // enough to hold a median.
  if (pattern == SegPattern::Light && opt.lightEvents && segmentGainStats(opt) && w * h >= 64 * 48 && !eventSeen)
    return "no light event fired on the light pattern";
  // The sway pattern must exercise the blend rule where new patterns start at the blend weight
  // (at the default rates they take seconds to reach it): in its last frame some background pixel
  // is explained by a blend only.
  if (pattern == SegPattern::Sway && opt.blendWeight > 0 && opt.newWeight >= opt.blendWeight && w * h >= 64 * 48) {
    const SegmentBnnParams bp = segmentBnnParams(opt, w, h, frames, withMask);
    const auto* model = reinterpret_cast<const uint8_t*>(ref.model().data());
    size_t blends = 0;
    for (size_t i = 0; i < pixels; ++i)
      blends += ref.silhouette()[i] == 0 &&
                segByBlendOnly(segmentLoadPixel(model, size_t(bp.groups) * 4, bp.patterns, i), bp.patterns,
                               bp.blendWeightMin, bp.blendSep2, bp.blendD2, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
    if (blends == 0) return "no background pixel of the sway pattern was a blend";
  }
  const std::vector<uint8_t> got = node.model();
  const auto* want = reinterpret_cast<const uint8_t*>(ref.model().data());
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != want[i]) return "model byte " + std::to_string(i) + " differs after " + std::to_string(frames) + " frames";
  return {};
}

}  // namespace

namespace {

void addSegmentCases(const AddCase& add) {
  const std::pair<uint32_t, uint32_t> sizes[] = {{1, 1}, {3, 1}, {1, 5}, {7, 3}, {64, 48}, {641, 479}, {1920, 1080}};
  struct Mode {
    const char* name;
    SegmentOptions opt;
  };
  SegmentOptions standard;
  standard.robotHue = true;
  standard.trainingFrames = 3;
  standard.gainTile = 64;
  standard.gainCompensation = true;
  standard.lightEvents = true;
  standard.blendWeight = 1.0 / 8;
  SegmentOptions single = standard;
  single.blendWeight = 0;
  single.patterns = 1;
  single.spatialIterations = 0;
  SegmentOptions four = standard;
  four.patterns = 4;
  four.spatialIterations = 1;
  four.sigma = 3;
  four.followShift = 0;
  // Abstention rules that fire often on these patterns (the standard ones fire on dark and
  // clipped colours, and near the person's edges).
  four.abstainProbability = 0.05;
  four.darkLevel = 120;
  four.clipLevel = 180;
  single.abstainProbability = 1;
  single.darkLevel = 0;
  single.gainTile = 0;
  four.gainTile = 8;  // several tiles even on the small images; light events without compensation
  four.lightEvents = true;
  four.blendWeight = 1.0 / 8;
  four.newWeight = 1.0 / 4;  // patterns qualify for blends within the short sequences
  four.weightGateOwn = true;
  // The shipped defaults (no gain statistics, no blends): the CPU backend's fast abstention path.
  SegmentOptions shipped;
  shipped.robotHue = true;
  shipped.trainingFrames = 3;
  const Mode modes[] = {{"K3 spatial2", standard},
                        {"K1 no-spatial", single},
                        {"K4 spatial1 sigma3", four},
                        {"K3 defaults", shipped}};
  const SegPattern patterns[] = {SegPattern::Scene, SegPattern::Noise, SegPattern::Flat, SegPattern::Full,
                                 SegPattern::Light, SegPattern::Sway};
  for (auto [w, h] : sizes)
    for (SegPattern p : patterns)
      for (const Mode& m : modes) {
        // Full HD once per pattern: the reference is slow and the small sizes cover the modes.
        if (w == 1920 && &m != &modes[0]) continue;
        const uint32_t frames = w * h > 100000 ? 6 : 10;
        add("segment", std::to_string(w) + "x" + std::to_string(h) + " " + segPatternName(p) + " " + m.name,
            [w, h, p, opt = m.opt, frames](Device& d) { return runSegment(d, p, w, h, opt, frames); });
      }
}

}  // namespace

HG_CONFORMANCE_FAMILY(segment, addSegmentCases);

}  // namespace hg

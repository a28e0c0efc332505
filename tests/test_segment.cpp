// The segment family's behaviour against what paper 000 asks of it: quiet backgrounds under
// noise and lighting drift, objects segmented as they appear, a person standing still not
// absorbed, no learning under the robot, its hue model, the spatial network's filling and
// cleaning; and the camera node's pyramid.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "backends/backends.h"
#include "engine/error.h"
#include "host/segment/camera_node.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/segment/segment.h"
#include "kernels/segment/segment_core.h"

namespace hg {
namespace {

constexpr uint32_t W = 32, H = 24, N = W * H;

struct Frame {
  std::vector<uint8_t> rgb = std::vector<uint8_t>(N * 3);
  std::vector<uint8_t> mask = std::vector<uint8_t>(N, 0);
  void set(uint32_t i, int r, int g, int b) {
    rgb[3 * i] = uint8_t(std::clamp(r, 0, 255));
    rgb[3 * i + 1] = uint8_t(std::clamp(g, 0, 255));
    rgb[3 * i + 2] = uint8_t(std::clamp(b, 0, 255));
  }
};

// A textured background with sensor noise (sigma ~2 levels) and a global gain.
Frame background(uint32_t frame, double gain = 1.0) {
  Frame f;
  std::mt19937 noise(frame * 7919 + 1);
  std::normal_distribution<double> n(0, 2);
  for (uint32_t i = 0; i < N; ++i) {
    const int base = 60 + int((i * 37) % 120);
    f.set(i, int(base * gain + n(noise)), int((base + 20) * gain + n(noise)), int((200 - base) * gain + n(noise)));
  }
  return f;
}

bool inBox(uint32_t i, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
  const uint32_t x = i % W, y = i / W;
  return x >= x0 && x < x1 && y >= y0 && y < y1;
}

size_t count(const std::vector<uint8_t>& v, size_t n = N) {
  size_t c = 0;
  for (size_t i = 0; i < n; ++i) c += v[i] != 0;
  return c;
}

SegmentOptions options30fps() {
  SegmentOptions o;
  o.setFrameRate(30);
  return o;
}

TEST(SegmentKernel, ActivationIsAGaussianWithinTolerance) {
  SegmentOptions o;
  for (double sigma : {2.0, 8.0, 20.0}) {
    o.sigma = sigma;
    const SegmentBnnParams p = segmentBnnParams(o, 1, 1, 5, false);
    uint32_t prev = 65535;
    for (uint32_t d = 0; d < 256; ++d) {
      const uint32_t a = segActivation(p, d, 0, 0);
      EXPECT_LE(a, prev) << "not monotone at d=" << d;
      prev = a;
      const double gauss = std::exp(-double(d) * d / (2 * sigma * sigma));
      EXPECT_NEAR(a / 65535.0, gauss, 0.045) << "sigma " << sigma << " d " << d;
      if (d >= std::ceil(4 * sigma)) { EXPECT_EQ(a, 0u) << "support ends at 4 sigma"; }
    }
  }
}

TEST(SegmentKernel, RobotHueModelSeparatesTheArmFromSkinAndShirts) {
  SegmentOptions o;
  o.robotHue = true;
  o.robotColour = {242, 140, 26};
  const SegmentBnnParams p = segmentBnnParams(o, 1, 1, 5, true);
  // The arm lit, in shade and bright; skin, a blue shirt, grey trousers, the grey floor.
  EXPECT_TRUE(segRobotLike(p, 242, 140, 26));
  EXPECT_TRUE(segRobotLike(p, 107, 57, 9));
  EXPECT_TRUE(segRobotLike(p, 255, 188, 36));
  EXPECT_FALSE(segRobotLike(p, 217, 166, 128));  // skin: similar hue, too little saturation
  EXPECT_FALSE(segRobotLike(p, 51, 89, 178));
  EXPECT_FALSE(segRobotLike(p, 38, 38, 46));
  EXPECT_FALSE(segRobotLike(p, 133, 133, 128));
  EXPECT_FALSE(segRobotLike(p, 20, 12, 2));  // too dark to have a hue
  o.robotHue = false;
  EXPECT_FALSE(segRobotLike(segmentBnnParams(o, 1, 1, 5, true), 242, 140, 26));
}

TEST(SegmentBehaviour, NoisyDriftingBackgroundStaysQuiet) {
  SegmentReference ref(options30fps(), W, H);
  size_t fp = 0, frames = 0;
  for (uint32_t f = 0; f < 600; ++f) {
    // 20 % brighter over 20 s at 30 fps.
    ref.run(background(f, 1.0 + 0.2 * f / 600.0).rgb.data(), nullptr);
    if (f > 45) { fp += count(ref.silhouette()), ++frames; }
  }
  EXPECT_GT(frames, 500u);
  EXPECT_LT(double(fp) / (frames * N), 0.001);
}

// Also with the moving-texture options (four patterns, blends, the own-output weight gate): none
// may let a person who stands still be learned sooner.
TEST(SegmentBehaviour, PersonStandingStillIsNotAbsorbedWithin30Seconds) {
  for (bool textures : {false, true}) {
    SCOPED_TRACE(textures ? "moving-texture options" : "defaults");
    SegmentOptions o = options30fps();
    if (textures) o.patterns = 4, o.blendWeight = 1.0 / 8, o.weightGateOwn = true;
    SegmentReference ref(o, W, H);
    const uint32_t arrive = 60, frames = arrive + 30 * 30;
    for (uint32_t f = 0; f < frames; ++f) {
      Frame fr = background(f);
      std::mt19937 noise(f);
      for (uint32_t i = 0; i < N; ++i)
        if (f >= arrive && inBox(i, 8, 4, 20, 22)) fr.set(i, 40 + int(noise() % 5), 60 + int(noise() % 5), 150 + int(noise() % 5));
      ref.run(fr.rgb.data(), nullptr);
      if (f < arrive) continue;
      size_t inside = 0, outside = 0;
      for (uint32_t i = 0; i < N; ++i) (inBox(i, 8, 4, 20, 22) ? inside : outside) += ref.silhouette()[i] != 0;
      ASSERT_GE(inside, size_t(12 * 18 - 4)) << "the person fades at frame " << f << " (" << (f - arrive) / 30.0 << " s)";
      ASSERT_LE(outside, 12u) << "frame " << f;
    }
  }
}

TEST(SegmentBehaviour, BackgroundReturnsAsSoonAsAnObjectLeaves) {
  SegmentReference ref(options30fps(), W, H);
  for (uint32_t f = 0; f < 300; ++f) {
    Frame fr = background(f);
    for (uint32_t i = 0; i < N; ++i)
      if (f >= 60 && f < 240 && inBox(i, 4, 4, 16, 16)) fr.set(i, 250, 20, 20);
    ref.run(fr.rgb.data(), nullptr);
    if (f >= 242) { EXPECT_LE(count(ref.silhouette()), 2u) << "frame " << f; }
  }
}

TEST(SegmentBehaviour, NoLearningUnderTheRobotAndItsHueIsBackground) {
  SegmentOptions o = options30fps();
  o.robotHue = true;
  o.robotColour = {242, 140, 26};
  SegmentReference ref(o, W, H);
  auto robotIn = [](uint32_t i) { return inBox(i, 0, 0, 10, 24); };
  std::vector<uint32_t> before;
  for (uint32_t f = 0; f < 120; ++f) {
    Frame fr = background(f);
    if (f >= 60) {
      for (uint32_t i = 0; i < N; ++i)
        if (robotIn(i)) {
          fr.mask[i] = 255;
          // The arm, shaded; two rows where a blue sleeve passes in front of it.
          if (i / W == 10 || i / W == 11)
            fr.set(i, 51, 89, 178);
          else
            fr.set(i, 242 - int(i % 3) * 40, 140 - int(i % 3) * 24, 26);
        }
    }
    if (f == 61) before = ref.model();
    ref.run(fr.rgb.data(), fr.mask.data());
    if (f < 62) continue;
    for (uint32_t i = 0; i < N; ++i) {
      const bool sleeve = robotIn(i) && (i / W == 10 || i / W == 11);
      if (robotIn(i) && (i / W < 8 || i / W > 13)) { EXPECT_EQ(ref.silhouette()[i], 0) << "arm pixel " << i; }
      if (sleeve && i % W >= 1 && i % W <= 8) { EXPECT_NE(ref.silhouette()[i], 0) << "sleeve pixel " << i; }
    }
  }
  // The model of every masked pixel is exactly as it was when the arm arrived.
  const std::vector<uint32_t>& after = ref.model();
  const auto* b = reinterpret_cast<const uint8_t*>(before.data());
  const auto* a = reinterpret_cast<const uint8_t*>(after.data());
  const size_t plane = size_t(segmentGroups(N)) * 4;
  for (uint32_t k = 0; k < o.patterns; ++k)
    for (uint32_t i = 0; i < N; ++i)
      if (robotIn(i)) {
        for (uint32_t c = 0; c < 3; ++c) EXPECT_EQ(a[(3 * k + c) * plane + i], b[(3 * k + c) * plane + i]);
        const size_t w = 3 * o.patterns * plane + 2 * (k * plane + i);
        EXPECT_EQ(a[w] | a[w + 1] << 8, b[w] | b[w + 1] << 8);
      }
}

TEST(SegmentBehaviour, SpatialNetworkFillsHolesAndRemovesSpecks) {
  SegmentOptions o;
  o.spatialIterations = 2;
  const std::vector<uint8_t> table = segmentSigmoidTable(o);
  std::vector<uint8_t> in(segmentGroups(N) * 4, 0), out(in.size()), tmp(in.size()), sil(in.size());
  for (uint32_t i = 0; i < N; ++i) in[i] = inBox(i, 10, 6, 22, 18) ? 240 : 10;
  in[12 * W + 16] = 10;  // a hole in the blob
  in[3 * W + 3] = 250;   // an isolated speck
  SegmentSpatialParams p{W, H, N, segmentGroups(N), 0, o.fgThreshold, 0, 0};
  segmentSpatialReference(p, in.data(), table.data(), tmp.data(), sil.data());
  p.writeSilhouette = 1;
  segmentSpatialReference(p, tmp.data(), table.data(), out.data(), sil.data());
  EXPECT_NE(sil[12 * W + 16], 0) << "hole not filled";
  EXPECT_EQ(sil[3 * W + 3], 0) << "speck kept";
  for (uint32_t i = 0; i < N; ++i)
    if (inBox(i, 10, 6, 22, 18)) { EXPECT_NE(sil[i], 0) << i; }
}

// A step in the light (the whole view to 60 %, a lamp switched off): without compensation the
// background turns foreground and stays so (pixels judged foreground learn at the slow rate);
// with it the next frame is background again, a person entering later (covering under half of
// each tile: a tile's median is robust to that much, not more, which is one reason compensation
// is off by default) is still found whole, and the range rules judge the patterns as the sensor
// now sees them.
TEST(SegmentBehaviour, GainCompensationHoldsTheBackgroundThroughALightStep) {
  auto run = [](uint32_t tile) {
    SegmentOptions o = options30fps();
    o.gainTile = tile ? tile : 64;
    o.gainCompensation = tile != 0;
    o.lightEvents = false;
    o.darkLevel = 80;  // the dimmed background's brightest channel stays below this, the lit one's not
    SegmentReference ref(o, W, H);
    struct Out {
      size_t fgAfterStep = 0, personMissed = 0, abstainLit = 0, abstainDim = 0;
    } out;
    for (uint32_t f = 0; f < 200; ++f) {
      const double gain = f < 90 ? 1.0 : 0.6;
      Frame fr = background(f, gain);
      for (uint32_t i = 0; i < N; ++i)
        if (f >= 150 && inBox(i, 13, 4, 17, 22)) fr.set(i, 230, 40, 40);
      ref.run(fr.rgb.data(), nullptr);
      if (f == 89) out.abstainLit = count(ref.abstention());
      if (f >= 92 && f < 150) out.fgAfterStep = std::max(out.fgAfterStep, count(ref.silhouette()));
      if (f == 149) out.abstainDim = count(ref.abstention());
      size_t missed = 0;
      for (uint32_t i = 0; i < N; ++i) missed += f >= 152 && inBox(i, 13, 4, 17, 22) && ref.silhouette()[i] == 0;
      out.personMissed = std::max(out.personMissed, missed);
    }
    return out;
  };
  const auto off = run(0), on = run(8);
  EXPECT_GT(off.fgAfterStep, N / 2) << "the step should defeat the uncompensated model";
  EXPECT_LE(on.fgAfterStep, N / 50);
  EXPECT_LE(on.personMissed, 4u);  // at most the corners the spatial network rounds off
  EXPECT_EQ(off.personMissed, 0u);
  // Dark by the sensor's reading after the step: the dimmed patterns' pixels abstain.
  EXPECT_LT(on.abstainLit, N / 4);
  EXPECT_GT(on.abstainDim, on.abstainLit + N / 8);
}

// A light event (the view to 50 % at once) re-learns the background that was background the frame
// before, in that frame; a person standing in view since before keeps his model and stays
// foreground, even one whose colours are the background's relit; without events the background
// stays foreground.
TEST(SegmentBehaviour, LightEventRelearnsTheBackgroundNotAStandingPerson) {
  auto run = [](bool events) {
    SegmentOptions o = options30fps();
    o.gainTile = 8;
    o.lightEvents = events;
    SegmentReference ref(o, W, H);
    size_t fgAfter = 0, personMissed = 0;
    for (uint32_t f = 0; f < 200; ++f) {
      const double light = f < 120 ? 1.0 : 0.5;
      Frame fr = background(f, light);
      // The hardest person for the rule: the background's own colours at 60 % (a relit match of
      // every pattern behind him), kept by having been foreground the frame before.
      const Frame dim = background(f, 0.6 * light);
      for (uint32_t i = 0; i < N; ++i)
        if (f >= 60 && inBox(i, 8, 4, 20, 22)) std::copy_n(&dim.rgb[3 * i], 3, &fr.rgb[3 * i]);
      ref.run(fr.rgb.data(), nullptr);
      if (f < 122) continue;
      size_t outside = 0, missed = 0;
      for (uint32_t i = 0; i < N; ++i) {
        const bool person = inBox(i, 8, 4, 20, 22), fg = ref.silhouette()[i] != 0;
        outside += !person && fg;
        missed += person && !fg;
      }
      fgAfter = std::max(fgAfter, outside);
      personMissed = std::max(personMissed, missed);
    }
    return std::pair(fgAfter, personMissed);
  };
  const auto [offFg, offMissed] = run(false);
  const auto [onFg, onMissed] = run(true);
  EXPECT_GT(offFg, N / 3);
  EXPECT_LE(onFg, N / 50);
  EXPECT_LE(onMissed, 4u);  // the corners the spatial network rounds off
  EXPECT_LE(offMissed, 4u);
}

// A pixel that has learned two background surfaces (a leaf and the gap behind it, say) sees their
// mix when an edge between them sways across it. With blends that mix is background, reported
// unknown, and leaves the two patterns as they are; without, it replaces the weakest pattern and
// is foreground. A colour off the line between them stays foreground either way, and so does a
// mix of patterns the model does not hold with the blend weight.
TEST(SegmentKernel, BlendOfTwoHeldPatternsIsBackgroundAndUnknown) {
  SegmentOptions o;
  o.setFrameRate(8);
  SegPixel m{};
  const uint32_t dark[3] = {70, 85, 66}, bright[3] = {200, 210, 140};  // neither dark nor clipped
  for (uint32_t k = 0; k < 3; ++k) {
    const uint32_t* c = k == 0 ? dark : bright;
    m.r[k] = c[0], m.g[k] = c[1], m.b[k] = c[2];
  }
  m.w[0] = 65535 * 4 / 10, m.w[1] = 65535 * 4 / 10, m.w[2] = 300;  // pattern 2: a stale copy
  const uint32_t mix[3] = {135, 148, 103}, off[3] = {200, 60, 50};
  auto step = [&](double blendWeight, const uint32_t* x, const SegPixel& model) {
    o.blendWeight = blendWeight;
    return segmentPixel(segmentBnnParams(o, 4, 4, 100, false), model, x[0], x[1], x[2], false, false, false);
  };
  auto unknown = [&](double blendWeight, const uint32_t* x, const SegPixel& model) {
    o.blendWeight = blendWeight;
    return segAbstains(segmentAbstainParams(o, 4, 4), model, x[0], x[1], x[2], 0, false, HG_SEGMENT_GAIN_ONE,
                       HG_SEGMENT_GAIN_ONE, HG_SEGMENT_GAIN_ONE);
  };
  const SegResult without = step(0, mix, m), with = step(1.0 / 8, mix, m);
  EXPECT_GE(without.prob, o.fgThreshold);
  EXPECT_EQ(without.model.r[2], mix[0]);  // the mix replaced the stale pattern
  EXPECT_LT(with.prob, o.fgThreshold);
  for (uint32_t k = 0; k < 3; ++k) EXPECT_EQ(with.model.w[k], m.w[k]) << "a blend leaves the model as it is";
  EXPECT_EQ(with.model.r[2], m.r[2]);
  EXPECT_TRUE(unknown(1.0 / 8, mix, with.model));
  EXPECT_FALSE(unknown(0, mix, with.model));
  EXPECT_FALSE(unknown(1.0 / 8, dark, m)) << "a pattern's own colour is no blend";
  EXPECT_GE(step(1.0 / 8, off, m).prob, o.fgThreshold);
  SegPixel weak = m;
  weak.w[1] = 65535 / 16;
  EXPECT_GE(step(1.0 / 8, mix, weak).prob, o.fgThreshold) << "both ends must be held with the blend weight";
}

TEST(SegmentOptionsTest, BadOptionsAreInputErrors) {
  auto bad = [](auto change) {
    SegmentOptions o;
    change(o);
    EXPECT_THROW(o.validate(), InputError);
  };
  bad([](SegmentOptions& o) { o.patterns = 0; });
  bad([](SegmentOptions& o) { o.patterns = 5; });
  bad([](SegmentOptions& o) { o.sigma = 1; });
  bad([](SegmentOptions& o) { o.betaSlow = 0; });
  bad([](SegmentOptions& o) { o.spatialIterations = 9; });
  bad([](SegmentOptions& o) { o.gainTile = 48; });
  bad([](SegmentOptions& o) { o.gainTile = 4; });
  bad([](SegmentOptions& o) { o.gainTile = 256; });
  bad([](SegmentOptions& o) { o.blendWeight = -0.1; });
  bad([](SegmentOptions& o) { o.blendWeight = 1.5; });
  bad([](SegmentOptions& o) { o.robotHue = true, o.robotColour = {100, 100, 100}; });
  SegmentOptions o;
  EXPECT_THROW(o.setFrameRate(0), InputError);
  EXPECT_NO_THROW(o.validate());
  EXPECT_EQ(segmentModelBytes(o, 1920 * 1080), size_t(1920) * 1080 * 15);
}

TEST(CameraNodeTest, PyramidIsTheSilhouettesQuadtree) {
  auto dev = createDevice(BackendKind::Cpu, {});
  CameraNodeOutputs out;
  out.probability = true;
  CameraNode node(*dev, W, H, options30fps(), false, out);
  std::vector<uint32_t> previous;
  for (uint32_t f = 0; f < 70; ++f) {
    Frame fr = background(f);
    for (uint32_t i = 0; i < N; ++i)
      if (f >= 50 && inBox(i, f - 45, 3, f - 35, 15)) fr.set(i, 250, 250, 20);
    node.step(fr.rgb.data());
    const QuadtreeLayout layout(W, H);
    const auto want = quadtreeReference(layout, node.silhouette().data(), previous.empty() ? nullptr : previous.data());
    ASSERT_EQ(node.pyramid().words(), want) << "frame " << f;
    previous = want;
    if (f >= 52 && f - 35 <= W) { EXPECT_GT(count(node.silhouette()), 100u) << "frame " << f; }
  }
  EXPECT_THROW(CameraNode(*dev, 0, 10, SegmentOptions{}, false), InputError);
}

}  // namespace
}  // namespace hg

#include "host/conformance/conformance.h"

#include <chrono>
#include <cstring>
#include <random>

#include "host/conformance/conformance_cases.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/util/util_params.h"

namespace hg {
namespace {

// Runs a kernel's CPU reference over the whole grid on this thread, on host vectors: the
// expected output of every non-family-specific case.
void referenceDispatch(const KernelDesc& k, Groups groups, std::vector<std::vector<uint32_t>*> bufs,
                       const void* params) {
  std::vector<CpuBufferView> views;
  for (auto* b : bufs) views.push_back({b->data(), b->size() * 4});
  CpuKernelArgs a;
  a.groups = groups;
  a.localSize = k.localSize;
  a.groupBegin = 0;
  a.groupEnd = groups[0] * groups[1] * groups[2];
  a.buffers = views;
  a.params = params;
  k.cpuReference(a);
}

std::string wordName(size_t i) { return "word " + std::to_string(i); }

// ---------------------------------------------------------------- util

std::string runIota(Device& dev, uint32_t n) {
  const KernelDesc& k = KernelRegistry::global().get("util.iota");
  const UtilIotaParams p{n, 2654435761u, 12345, 0};
  const Groups g{groupsFor(n, HG_UTIL_LOCAL_X), 1, 1};
  std::vector<uint32_t> want(size_t(g[0]) * HG_UTIL_LOCAL_X, 0);
  referenceDispatch(k, g, {&want}, &p);
  auto buf = dev.createBuffer({want.size() * 4, BufferUsage::DeviceLocal, "iota"});
  std::vector<uint32_t> got(want.size());
  auto cl = dev.createCommandList();
  cl->fill(*buf, 0, buf->size(), 0);
  BufferBarrier b1[] = {{buf.get(), AccessTransferWrite, AccessShaderWrite}};
  cl->barrier(b1);
  Buffer* bufs[] = {buf.get()};
  cl->dispatch(dev.kernel("util.iota"), g, bufs, &p, sizeof p);
  BufferBarrier b2[] = {{buf.get(), AccessShaderWrite, AccessTransferRead}};
  cl->barrier(b2);
  cl->download(*buf, 0, got.data(), got.size() * 4);
  dev.submitAndWait(*cl);
  return firstMismatch(got, want, wordName);
}

std::string runAdd(Device& dev, uint32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint32_t> src(n), dst(n);
  for (auto& v : src) v = rng();
  for (auto& v : dst) v = rng();
  const UtilCountParams p{n, 0, 0, 0};
  const Groups g{groupsFor(n, HG_UTIL_LOCAL_X), 1, 1};
  std::vector<uint32_t> want = dst, srcCopy = src;
  referenceDispatch(KernelRegistry::global().get("util.add"), g, {&srcCopy, &want}, &p);
  auto bs = dev.createBuffer({n * 4ull, BufferUsage::DeviceLocal, "src"});
  auto bd = dev.createBuffer({n * 4ull, BufferUsage::DeviceLocal, "dst"});
  dev.upload(*bs, 0, src.data(), n * 4ull);
  dev.upload(*bd, 0, dst.data(), n * 4ull);
  auto cl = dev.createCommandList();
  Buffer* bufs[] = {bs.get(), bd.get()};
  cl->dispatch(dev.kernel("util.add"), g, bufs, &p, sizeof p);
  dev.submitAndWait(*cl);
  std::vector<uint32_t> got(n);
  dev.download(*bd, 0, got.data(), n * 4ull);
  return firstMismatch(got, want, wordName);
}

std::string runIndirect(Device& dev, uint32_t count) {
  // groups_for writes the group counts that the iota dispatch then reads.
  std::vector<uint32_t> countBuf{count}, args(4, 0);
  const UtilCountParams gp{0, HG_UTIL_LOCAL_X, 0, 0};
  referenceDispatch(KernelRegistry::global().get("util.groups_for"), {1, 1, 1},
                    {&countBuf, &args}, &gp);
  const uint32_t cap = 4096;
  const UtilIotaParams ip{cap, 1, 1, 0};
  std::vector<uint32_t> want(cap, 0);
  referenceDispatch(KernelRegistry::global().get("util.iota"), {args[0], args[1], args[2]},
                    {&want}, &ip);
  auto bc = dev.createBuffer({4, BufferUsage::DeviceLocal, "count"});
  auto ba = dev.createBuffer({16, BufferUsage::DeviceLocal, "args"});
  auto bo = dev.createBuffer({cap * 4, BufferUsage::DeviceLocal, "out"});
  dev.upload(*bc, 0, &count, 4);
  std::vector<uint32_t> zeros(cap, 0), got(cap);
  dev.upload(*bo, 0, zeros.data(), cap * 4);
  auto cl = dev.createCommandList();
  Buffer* ca[] = {bc.get(), ba.get()};
  cl->dispatch(dev.kernel("util.groups_for"), {1, 1, 1}, ca, &gp, sizeof gp);
  BufferBarrier b[] = {{ba.get(), AccessShaderWrite, AccessIndirectRead}};
  cl->barrier(b);
  Buffer* o[] = {bo.get()};
  cl->dispatchIndirect(dev.kernel("util.iota"), *ba, 0, o, &ip, sizeof ip);
  dev.submitAndWait(*cl);
  dev.download(*bo, 0, got.data(), cap * 4);
  return firstMismatch(got, want, wordName);
}

// ---------------------------------------------------------------- quadtree

enum class Pattern { Random, Blobs, AllEmpty, AllFull, Checkerboard, SinglePixel, EmptyToFull };
const char* patternName(Pattern p) {
  switch (p) {
    case Pattern::Random: return "random";
    case Pattern::Blobs: return "blobs";
    case Pattern::AllEmpty: return "all-empty";
    case Pattern::AllFull: return "all-full";
    case Pattern::Checkerboard: return "checkerboard";
    case Pattern::SinglePixel: return "single-pixel";
    case Pattern::EmptyToFull: return "empty-to-full";
  }
  return "?";
}

std::vector<uint8_t> makeMask(Pattern p, uint32_t w, uint32_t h, uint32_t seed) {
  std::vector<uint8_t> m(size_t(w) * h, 0);
  std::mt19937 rng(seed * 7919u + w * 31u + h);
  switch (p) {
    case Pattern::Random:
      for (auto& v : m) v = (rng() & 1) ? static_cast<uint8_t>(1 + rng() % 255) : 0;
      break;
    case Pattern::Blobs:
      for (int k = 0; k < 5; ++k) {
        const double cx = rng() % w, cy = rng() % h;
        const double rx = 1 + rng() % (w / 3 + 1), ry = 1 + rng() % (h / 3 + 1);
        for (uint32_t y = 0; y < h; ++y)
          for (uint32_t x = 0; x < w; ++x) {
            const double dx = (x - cx) / rx, dy = (y - cy) / ry;
            if (dx * dx + dy * dy <= 1) m[size_t(y) * w + x] = 255;
          }
      }
      break;
    case Pattern::AllEmpty:
      break;
    case Pattern::AllFull:
      std::fill(m.begin(), m.end(), 255);
      break;
    case Pattern::Checkerboard:
      for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) m[size_t(y) * w + x] = ((x + y + seed) & 1) ? 255 : 0;
      break;
    case Pattern::SinglePixel:
      m[size_t(rng() % h) * w + rng() % w] = 255;
      break;
    case Pattern::EmptyToFull:
      if (seed > 1) std::fill(m.begin(), m.end(), 255);
      break;
  }
  return m;
}

std::string describePyramidWord(const QuadtreeLayout& layout, size_t word) {
  static const char* planes[] = {"any", "all", "chg"};
  for (uint32_t l = layout.levelCount(); l-- > 0;) {
    const QuadtreeLevel& L = layout.level(l);
    if (word >= L.offset) {
      const size_t rel = word - L.offset;
      const size_t plane = rel / L.plane, inPlane = rel % L.plane;
      return "level " + std::to_string(l) + " plane " + planes[plane] + " row " +
             std::to_string(inPlane / L.pitch) + " nodes " +
             std::to_string(inPlane % L.pitch * 32) + ".." +
             std::to_string(inPlane % L.pitch * 32 + 31);
    }
  }
  return "word " + std::to_string(word);
}

// Three frames: a first frame with no previous, a different frame, and a repeat of it.
std::string runQuadtree(Device& dev, uint32_t w, uint32_t h, Pattern pattern) {
  QuadtreeBuilder builder(dev, w, h);
  const QuadtreeLayout& layout = builder.layout();
  std::vector<uint32_t> prev;
  for (uint32_t frame = 0; frame < 3; ++frame) {
    const auto mask = makeMask(pattern, w, h, frame == 0 ? 1 : 2);
    const auto& got = builder.build(mask.data());
    const auto want = quadtreeReference(layout, mask.data(), frame ? prev.data() : nullptr);
    const std::string diff = firstMismatch(got.words(), want, [&](size_t i) {
      return describePyramidWord(layout, i);
    });
    if (!diff.empty()) return "frame " + std::to_string(frame) + ": " + diff;
    prev = want;
  }
  return {};
}

}  // namespace

std::string firstMismatch(std::span<const uint32_t> got, std::span<const uint32_t> want,
                          const std::function<std::string(size_t)>& describe) {
  if (got.size() != want.size())
    return "size " + std::to_string(got.size()) + " words, expected " + std::to_string(want.size());
  size_t bad = 0, first = got.size();
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != want[i]) {
      if (first == got.size()) first = i;
      ++bad;
    }
  if (!bad) return {};
  char hex[64];
  std::snprintf(hex, sizeof hex, "got 0x%08x expected 0x%08x", got[first], want[first]);
  return std::to_string(bad) + " of " + std::to_string(got.size()) + " words differ; first at " +
         describe(first) + ": " + hex;
}

std::vector<std::string> conformanceFamilies() { return {"util", "quadtree", "raster", "segment", "octree"}; }

std::vector<ConformanceCase> conformanceCases(const std::string& family) {
  std::vector<ConformanceCase> cases;
  auto add = [&](const std::string& fam, std::string name, std::function<std::string(Device&)> f) {
    if (family.empty() || family == fam) cases.push_back({fam, std::move(name), std::move(f)});
  };
  add("util", "empty dispatch", [](Device& d) {
    auto cl = d.createCommandList();
    cl->dispatch(d.kernel("util.empty"), {1, 1, 1}, {}, nullptr, 0);
    d.submitAndWait(*cl);
    return std::string();
  });
  for (uint32_t n : {1u, 1000u, 1u << 20})
    add("util", "iota n=" + std::to_string(n), [n](Device& d) { return runIota(d, n); });
  for (uint32_t n : {1u, 4099u})
    add("util", "add n=" + std::to_string(n), [n](Device& d) { return runAdd(d, n, n); });
  for (uint32_t c : {0u, 1u, 777u})
    add("util", "indirect count=" + std::to_string(c), [c](Device& d) { return runIndirect(d, c); });

  // Edge sizes: a single pixel, one row or column, odd word pitches and heights, an exact
  // power of two, and full HD.
  const std::pair<uint32_t, uint32_t> sizes[] = {{1, 1},   {2, 1},     {1, 77},    {97, 2},
                                                 {64, 64}, {641, 479}, {1920, 1080}};
  const Pattern patterns[] = {Pattern::Random,       Pattern::Blobs,       Pattern::AllEmpty,
                              Pattern::AllFull,      Pattern::Checkerboard, Pattern::SinglePixel,
                              Pattern::EmptyToFull};
  for (auto [w, h] : sizes)
    for (Pattern p : patterns)
      add("quadtree", std::to_string(w) + "x" + std::to_string(h) + " " + patternName(p),
          [w, h, p](Device& d) { return runQuadtree(d, w, h, p); });
  addRasterCases(add);
  addSegmentCases(add);
  addOctreeCases(add);
  return cases;
}

std::vector<ConformanceResult> runConformance(Device& device, const std::string& family,
                                              const std::function<void(size_t, size_t)>& progress) {
  std::vector<ConformanceResult> out;
  const auto cases = conformanceCases(family);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    ConformanceResult r{c.family, c.name, false, {}, 0};
    const size_t messagesBefore = device.debugMessages().size();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      r.detail = c.run(device);
      r.passed = r.detail.empty();
    } catch (const std::exception& e) {
      r.detail = std::string("error: ") + e.what();
    }
    const auto msgs = device.debugMessages();
    if (r.passed && msgs.size() > messagesBefore) {
      r.passed = false;
      r.detail = "validation: " + msgs[messagesBefore];
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(r));
    if (progress) progress(i + 1, cases.size());
  }
  return out;
}

}  // namespace hg

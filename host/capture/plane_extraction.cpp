#include "host/capture/plane_extraction.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "engine/error.h"

namespace hg {

namespace {

struct Cell {
  PointMoments m;
  Plane plane;
  double rms = 0, z = 0;
  uint32_t valid = 0;
  bool planar = false;
};

// Largest depth step between neighbouring pixels of one surface: the slope of a plane seen at
// 75 degrees (the sensor's own limit) over a pixel of a 58-degree, 640-wide sensor is ~1.3 % of
// the depth, and four noise sigmas cover two noisy samples.
inline float jumpLimit(float z, const PlaneExtractionOptions& o) {
  return z * (0.015f + 4 * float(o.noiseAt1m) * z) + 4 * float(o.noiseFloor);
}

int findRoot(std::vector<int>& parent, int a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

}  // namespace

uint32_t fillDepthHoles(std::vector<float>& z, uint32_t W, uint32_t H, const PlaneExtractionOptions& opt) {
  uint32_t filled = 0;
  auto fillLine = [&](size_t start, size_t stride, uint32_t count) {
    int64_t last = -1;
    for (uint32_t i = 0; i < count; ++i) {
      const float zi = z[start + i * stride];
      if (zi <= 0) continue;
      if (last >= 0 && i - last > 1 && uint32_t(i - last - 1) <= opt.holeGap) {
        const float zl = z[start + size_t(last) * stride];
        if (std::abs(zi - zl) <= jumpLimit(std::max(zi, zl), opt) * float(i - last)) {
          for (int64_t k = last + 1; k < i; ++k) {
            const float t = float(k - last) / float(i - last);
            z[start + size_t(k) * stride] = zl + t * (zi - zl);
            ++filled;
          }
        }
      }
      last = i;
    }
  };
  for (uint32_t v = 0; v < H; ++v) fillLine(size_t(v) * W, 1, W);
  for (uint32_t u = 0; u < W; ++u) fillLine(u, W, H);
  return filled;
}

PlaneExtractor::PlaneExtractor(const Camera& intrinsics, const PlaneExtractionOptions& o) : cam_(intrinsics), opt_(o) {
  if (cam_.width == 0 || cam_.height == 0) throw InputError("plane extraction: the depth camera has no image size");
  if (opt_.cellSize < 3) throw InputError("plane extraction: cells must be at least 3 pixels wide");
  const size_t n = size_t(cam_.width) * cam_.height;
  rayX_.resize(n);
  rayY_.resize(n);
  for (uint32_t v = 0; v < cam_.height; ++v)
    for (uint32_t u = 0; u < cam_.width; ++u) {
      Eigen::Vector2d xn((u - cam_.cx) / cam_.fx, (v - cam_.cy) / cam_.fy);
      if (cam_.hasDistortion()) xn = cam_.undistort(xn);
      rayX_[size_t(v) * cam_.width + u] = float(xn.x());
      rayY_[size_t(v) * cam_.width + u] = float(xn.y());
    }
}

FramePlanes PlaneExtractor::extract(const std::vector<float>& depthIn) const {
  const uint32_t W = cam_.width, H = cam_.height, C = opt_.cellSize;
  if (depthIn.size() != size_t(W) * H)
    throw InputError("plane extraction: depth image has " + std::to_string(depthIn.size()) + " pixels, the camera " +
                     std::to_string(W) + "x" + std::to_string(H));
  FramePlanes out;
  std::vector<float> z(depthIn);
  for (auto& d : z)
    if (!(d > 0 && d <= opt_.maxDepth)) d = 0;

  out.filledPixels = fillDepthHoles(z, W, H, opt_);

  // Cells.
  const uint32_t CW = (W + C - 1) / C, CH = (H + C - 1) / C;
  out.cells = CW * CH;
  std::vector<Cell> cells(size_t(CW) * CH);
  for (uint32_t cy = 0; cy < CH; ++cy)
    for (uint32_t cx = 0; cx < CW; ++cx) {
      Cell& c = cells[size_t(cy) * CW + cx];
      const uint32_t u0 = cx * C, v0 = cy * C, u1 = std::min(W, u0 + C), v1 = std::min(H, v0 + C);
      bool jump = false;
      double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      uint32_t n = 0;
      for (uint32_t v = v0; v < v1 && !jump; ++v) {
        const size_t row = size_t(v) * W;
        for (uint32_t u = u0; u < u1; ++u) {
          const float d = z[row + u];
          if (d <= 0) continue;
          if (u + 1 < u1) {
            const float r = z[row + u + 1];
            if (r > 0 && std::abs(r - d) > jumpLimit(d, opt_)) { jump = true; break; }
          }
          if (v + 1 < v1) {
            const float b = z[row + W + u];
            if (b > 0 && std::abs(b - d) > jumpLimit(d, opt_)) { jump = true; break; }
          }
          const double x = double(rayX_[row + u]) * d, y = double(rayY_[row + u]) * d, zz1 = d;
          sx += x; sy += y; sz += zz1;
          xx += x * x; xy += x * y; xz += x * zz1; yy += y * y; yz += y * zz1; zz += zz1 * zz1;
          ++n;
        }
      }
      c.valid = n;
      if (jump || n < opt_.minValidFraction * double((u1 - u0) * (v1 - v0)) || n < 6) continue;
      c.m.weight = n;
      c.m.sum = {sx, sy, sz};
      c.m.outer << xx, xy, xz, xy, yy, yz, xz, yz, zz;
      c.plane = Plane::fit(c.m, &c.rms);
      c.z = sz / n;
      if (c.plane.normal.dot(c.m.mean()) > 0) c.plane.flip();
      c.planar = c.rms <= opt_.planarSigmas * opt_.sigma(c.z);
      out.planarCells += c.planar;
    }

  // Region growing from the flattest cells (relative to the noise at their depth).
  std::vector<uint32_t> order;
  for (uint32_t i = 0; i < cells.size(); ++i)
    if (cells[i].planar) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return cells[a].rms / opt_.sigma(cells[a].z) < cells[b].rms / opt_.sigma(cells[b].z);
  });
  const double cosGrow = std::cos(opt_.growAngleDeg * M_PI / 180);
  std::vector<int> cellLabel(cells.size(), -1);  // region index, -2 tried (left out)
  struct Region {
    PointMoments m;
    Plane plane;
    std::vector<uint32_t> cells;
  };
  std::vector<Region> regions;
  std::vector<uint32_t> queue;
  for (uint32_t seed : order) {
    if (cellLabel[seed] != -1) continue;
    Region r;
    r.m = cells[seed].m;
    r.plane = cells[seed].plane;
    const int id = int(regions.size());
    cellLabel[seed] = id;
    queue.assign(1, seed);
    size_t refitAt = 2;
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t c = queue[qi];
      r.cells.push_back(c);
      const uint32_t cx = c % CW, cy = c / CW;
      const int64_t nbr[4][2] = {{int64_t(cx) - 1, cy}, {int64_t(cx) + 1, cy}, {cx, int64_t(cy) - 1}, {cx, int64_t(cy) + 1}};
      for (const auto& nb : nbr) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= CW || nb[1] >= CH) continue;
        const uint32_t k = uint32_t(nb[1] * CW + nb[0]);
        if (cellLabel[k] != -1 || !cells[k].planar) continue;
        if (cells[k].plane.normal.dot(r.plane.normal) < cosGrow) continue;
        if (std::abs(r.plane.distance(cells[k].m.mean())) > opt_.growSigmas * opt_.sigma(cells[k].z)) continue;
        cellLabel[k] = id;
        r.m.add(cells[k].m);
        queue.push_back(k);
      }
      if (queue.size() >= refitAt) {
        refitAt *= 2;
        const Eigen::Vector3d n0 = r.plane.normal;
        r.plane = Plane::fit(r.m);
        if (r.plane.normal.dot(n0) < 0) r.plane.flip();
      }
    }
    if (r.cells.size() < opt_.minSegmentCells) {
      for (uint32_t c : r.cells) cellLabel[c] = -2;
      continue;
    }
    r.plane = Plane::fit(r.m);
    if (r.plane.normal.dot(r.m.mean()) > 0) r.plane.flip();
    regions.push_back(std::move(r));
  }

  // Neighbouring regions on one plane (split by a seed order or a row of bad cells) merge.
  std::vector<int> parent(regions.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto samePlane = [&](const Region& a, const Region& b) {
    if (a.plane.normal.dot(b.plane.normal) < cosGrow) return false;
    const Eigen::Vector3d ma = a.m.mean(), mb = b.m.mean();
    return std::abs(a.plane.distance(mb)) <= opt_.growSigmas * opt_.sigma(mb.z()) &&
           std::abs(b.plane.distance(ma)) <= opt_.growSigmas * opt_.sigma(ma.z());
  };
  for (uint32_t cy = 0; cy < CH; ++cy)
    for (uint32_t cx = 0; cx < CW; ++cx) {
      const int a = cellLabel[size_t(cy) * CW + cx];
      if (a < 0) continue;
      for (const int b : {cx + 1 < CW ? cellLabel[size_t(cy) * CW + cx + 1] : -1,
                          cy + 1 < CH ? cellLabel[size_t(cy + 1) * CW + cx] : -1}) {
        if (b < 0) continue;
        const int ra = findRoot(parent, a), rb = findRoot(parent, b);
        if (ra != rb && samePlane(regions[ra], regions[rb])) {
          parent[rb] = ra;
          regions[ra].m.add(regions[rb].m);
          regions[ra].cells.insert(regions[ra].cells.end(), regions[rb].cells.begin(), regions[rb].cells.end());
          regions[rb].cells.clear();
          const Eigen::Vector3d n0 = regions[ra].plane.normal;
          regions[ra].plane = Plane::fit(regions[ra].m);
          if (regions[ra].plane.normal.dot(n0) < 0) regions[ra].plane.flip();
        }
      }
    }
  std::vector<int> segOf(regions.size(), -1);
  for (size_t i = 0; i < regions.size(); ++i)
    if (findRoot(parent, int(i)) == int(i)) {
      segOf[i] = int(out.segments.size());
      PlaneSegment s;
      s.plane = regions[i].plane;
      s.moments = regions[i].m;
      s.cells = uint32_t(regions[i].cells.size());
      out.segments.push_back(std::move(s));
    }
  for (auto& l : cellLabel)
    if (l >= 0) l = segOf[findRoot(parent, l)];

  // Pixel labels: segment cells whole, then the ring of other cells pixel by pixel.
  out.labels.assign(size_t(W) * H, -1);
  std::vector<uint32_t> pixels(out.segments.size(), 0);
  for (uint32_t cy = 0; cy < CH; ++cy)
    for (uint32_t cx = 0; cx < CW; ++cx) {
      const size_t ci = size_t(cy) * CW + cx;
      const uint32_t u0 = cx * C, v0 = cy * C, u1 = std::min(W, u0 + C), v1 = std::min(H, v0 + C);
      const int l = cellLabel[ci];
      if (l >= 0) {
        for (uint32_t v = v0; v < v1; ++v)
          for (uint32_t u = u0; u < u1; ++u)
            if (z[size_t(v) * W + u] > 0) out.labels[size_t(v) * W + u] = l;
        pixels[l] += cells[ci].valid;
        continue;
      }
      int cand[8];
      int nc = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int64_t x = int64_t(cx) + dx, y = int64_t(cy) + dy;
          if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= CW || y >= CH) continue;
          const int k = cellLabel[size_t(y) * CW + size_t(x)];
          if (k >= 0 && std::find(cand, cand + nc, k) == cand + nc) cand[nc++] = k;
        }
      if (nc == 0) continue;
      for (uint32_t v = v0; v < v1; ++v)
        for (uint32_t u = u0; u < u1; ++u) {
          const size_t i = size_t(v) * W + u;
          const float d = z[i];
          if (d <= 0) continue;
          const Eigen::Vector3d p(double(rayX_[i]) * d, double(rayY_[i]) * d, d);
          const double limit = opt_.pixelSigmas * opt_.sigma(d);
          int best = -1;
          double bestDist = limit;
          for (int k = 0; k < nc; ++k) {
            const double dist = std::abs(out.segments[cand[k]].plane.distance(p));
            if (dist <= bestDist) { bestDist = dist; best = cand[k]; }
          }
          if (best < 0) continue;
          // Outline only: pixels by a depth edge include flying pixels and mixed returns, which
          // would pull the plane towards the background.
          out.labels[i] = best;
          ++pixels[best];
        }
    }

  // Outlines.
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  std::vector<std::vector<uint32_t>> segCells(out.segments.size());
  for (size_t ci = 0; ci < cells.size(); ++ci)
    if (cellLabel[ci] >= 0) segCells[cellLabel[ci]].push_back(uint32_t(ci));
  std::vector<PlaneSegment> kept;
  std::vector<int> remap(out.segments.size(), -1);
  for (size_t s = 0; s < out.segments.size(); ++s) {
    PlaneSegment& seg = out.segments[s];
    const Eigen::Vector3d n0 = seg.plane.normal;
    seg.plane = Plane::fit(seg.moments, &seg.rms);
    if (seg.plane.normal.dot(n0) < 0) seg.plane.flip();
    seg.pixels = pixels[s];
    seg.meanDepth = seg.moments.mean().z();
    uint32_t cx0 = CW, cy0 = CH, cx1 = 0, cy1 = 0;
    for (uint32_t ci : segCells[s]) {
      cx0 = std::min(cx0, ci % CW); cx1 = std::max(cx1, ci % CW);
      cy0 = std::min(cy0, ci / CW); cy1 = std::max(cy1, ci / CW);
    }
    const int u0 = int(cx0 == 0 ? 0 : (cx0 - 1) * C), v0 = int(cy0 == 0 ? 0 : (cy0 - 1) * C);
    const int u1 = int(std::min(W, (cx1 + 2) * C)), v1 = int(std::min(H, (cy1 + 2) * C));
    // A one-pixel border of zeros, so contours close along the image edge.
    cv::Mat mask = cv::Mat::zeros(v1 - v0 + 2, u1 - u0 + 2, CV_8U);
    for (int v = v0; v < v1; ++v) {
      const int32_t* lab = &out.labels[size_t(v) * W];
      uint8_t* row = mask.ptr<uint8_t>(v - v0 + 1);
      for (int u = u0; u < u1; ++u) row[u - u0 + 1] = lab[u] == int32_t(s) ? 255 : 0;
    }
    // Opening removes the one-pixel spurs flying pixels leave along depth edges.
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours.empty()) continue;
    const auto& contour = *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
      return cv::contourArea(a) < cv::contourArea(b);
    });
    if (contour.size() < 3) continue;
    const PlaneFrame frame = PlaneFrame::of(seg.plane, seg.moments.mean());
    bg::model::linestring<Point2> ring, simple;
    for (const cv::Point& q : contour) {
      const int u = q.x - 1 + u0, v = q.y - 1 + v0;
      const size_t i = size_t(v) * W + u;
      const Eigen::Vector3d ray(rayX_[i], rayY_[i], 1.0);
      const double dn = seg.plane.normal.dot(ray);
      // A ray grazing the plane would land far away: keep the point at its measured depth.
      const double t = std::abs(dn) > 0.05 ? seg.plane.offset / dn : std::max(0.0f, z[i]);
      bg::append(ring, frame.to2d(t * ray));
    }
    bg::append(ring, ring.front());
    bg::simplify(ring, simple, opt_.simplifyPixels * seg.meanDepth / cam_.fx);
    std::vector<Eigen::Vector3d> outline;
    for (size_t i = 0; i + 1 < simple.size(); ++i) outline.push_back(frame.to3d(simple[i]));
    const Polygon2 poly = projectOutline(frame, outline);
    if (bg::area(poly) <= 0) continue;
    seg.outline = liftRing(frame, poly);
    remap[s] = int(kept.size());
    kept.push_back(std::move(seg));
  }
  for (auto& l : out.labels)
    if (l >= 0) l = remap[l];
  out.segments = std::move(kept);
  return out;
}

}  // namespace hg

#include "host/capture/brep_score.h"

#include <algorithm>
// Boost 1.74's Geometry pulls in headers Boost itself has deprecated; the notice is noise here.
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_point.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cstdio>
#include <limits>

namespace hg {
namespace {

namespace bg = boost::geometry;
using Pt = bg::model::d2::point_xy<double>;
using Poly = bg::model::polygon<Pt, /*ClockWise=*/false, /*Closed=*/true>;
using MultiPoly = bg::model::multi_polygon<Poly>;
using V3 = Eigen::Vector3d;

// Overlaps below this (m^2, a 0.1 mm square) are the rounding of faces that merely share an edge,
// as the two halves of a split face do with their neighbours.
constexpr double kMinOverlap = 1e-8;

constexpr double kDeg = M_PI / 180.0;

// Twice the area times the unit normal (Newell), exact for planar polygons, convex or not.
V3 newell(const std::vector<V3>& p) {
  V3 n = V3::Zero();
  for (size_t i = 0; i < p.size(); ++i) n += p[i].cross(p[(i + 1) % p.size()]);
  return n;
}

// Area-weighted centroid by a fan of signed triangles, so non-convex outlines come out right.
V3 centroid(const std::vector<V3>& p, const V3& normal) {
  V3 sum = V3::Zero();
  double w = 0;
  for (size_t i = 1; i + 1 < p.size(); ++i) {
    const double a = normal.dot((p[i] - p[0]).cross(p[i + 1] - p[0]));
    sum += a * (p[0] + p[i] + p[i + 1]) / 3.0;
    w += a;
  }
  if (std::abs(w) < 1e-15) {
    sum = V3::Zero();
    for (const V3& q : p) sum += q;
    return p.empty() ? sum : V3(sum / double(p.size()));
  }
  return sum / w;
}

// A 2D frame on a plane: (u, v, n) right-handed, so an outline counter-clockwise seen from the
// normal side stays counter-clockwise in (u, v).
struct PlaneFrame {
  V3 origin, u, v, n;
  PlaneFrame(const V3& normal, const V3& o) : origin(o), n(normal) {
    u = n.unitOrthogonal();
    v = n.cross(u);
  }
  // Orthogonal projection into the plane.
  Pt to2d(const V3& p) const {
    const V3 d = p - origin;
    return Pt(d.dot(u), d.dot(v));
  }
  V3 to3d(double x, double y) const { return origin + x * u + y * v; }
};

// The outline as a valid Boost polygon; false when degenerate (fewer than 3 distinct points or
// no area). Boost's set operations are undefined on invalid input, and captured outlines may
// come slightly self-intersecting out of fusion and simplification: when correcting orientation
// and closure, dropping duplicate points and spikes does not make it valid, the convex hull of
// its points stands in. That overstates a non-convex face's extent, but only for outlines that
// were broken to begin with, and it never loses the overlap a match needs.
bool makePolygon(const std::vector<Pt>& pts, Poly& out) {
  out.clear();
  if (pts.size() < 3) return false;
  out.outer().assign(pts.begin(), pts.end());
  bg::correct(out);
  bg::unique(out);
  bg::remove_spikes(out);
  if (out.outer().size() < 4 || !bg::is_valid(out)) {
    bg::model::multi_point<Pt> mp(pts.begin(), pts.end());
    out.clear();
    bg::convex_hull(mp, out);
    bg::correct(out);
  }
  return out.outer().size() >= 4 && bg::area(out) > 0 && bg::is_valid(out);
}

double pointSegmentDistance(const V3& p, const V3& a, const V3& b) {
  const V3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Largest distance from a point sampled every kBoundaryStep on closed outline a to the exact
// segments of closed outline b: the only error is the sampling of a, at most half a step.
double directedHausdorff(const std::vector<V3>& a, const std::vector<V3>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const V3& a0 = a[i];
    const V3& a1 = a[(i + 1) % a.size()];
    const int n = std::max(1, int(std::ceil((a1 - a0).norm() / kBoundaryStep)));
    for (int k = 0; k < n; ++k) {
      const V3 p = a0 + (a1 - a0) * (double(k) / n);
      double best = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < b.size(); ++j)
        best = std::min(best, pointSegmentDistance(p, b[j], b[(j + 1) % b.size()]));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

// A uniform grid of points inside the face, so the fraction of samples seen is the fraction of
// area seen. Cell centres, never the boundary, where a neighbour's depth would decide.
std::vector<V3> sampleFace(const GroundTruthFace& f, double spacing) {
  std::vector<V3> out;
  if (f.outline.size() < 3 || !(f.area > 0)) return out;
  const PlaneFrame frame(f.normal, f.outline[0]);
  std::vector<Pt> pts;
  for (const V3& p : f.outline) pts.push_back(frame.to2d(p));
  Poly poly;
  if (!makePolygon(pts, poly)) return out;
  bg::model::box<Pt> box;
  bg::envelope(poly, box);
  const double w = box.max_corner().x() - box.min_corner().x();
  const double h = box.max_corner().y() - box.min_corner().y();
  // At least ~16 samples, or one face's fraction seen is too coarse to compare with 50 %.
  double s = std::min(spacing > 0 ? spacing : 0.02, std::sqrt(f.area / 16.0));
  for (int attempt = 0; attempt < 6 && out.size() < 16; ++attempt, s *= 0.5) {
    out.clear();
    const long nu = std::clamp(long(std::ceil(w / s)), 1L, 4096L);
    const long nv = std::clamp(long(std::ceil(h / s)), 1L, 4096L);
    for (long j = 0; j < nv; ++j)
      for (long i = 0; i < nu; ++i) {
        const Pt q(box.min_corner().x() + (i + 0.5) * w / nu, box.min_corner().y() + (j + 0.5) * h / nv);
        if (bg::within(q, poly)) out.push_back(frame.to3d(q.x(), q.y()));
      }
  }
  return out;
}

std::string faceLabel(const GroundTruthFace& f) {
  static const char* axes[] = {"x", "y", "z"};
  std::string dir;
  for (int k = 0; k < 3; ++k)
    if (std::abs(f.normal[k]) > 0.999) dir = std::string(f.normal[k] > 0 ? "+" : "-") + axes[k];
  if (dir.empty()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", f.normal.x(), f.normal.y(), f.normal.z());
    dir = buf;
  }
  return f.obstacle + "#" + std::to_string(f.index) + " " + dir;
}

nlohmann::json numberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

std::string fmt(double x, const char* spec) {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

}  // namespace

std::vector<GroundTruthFace> groundTruthFaces(const Scene& scene) {
  std::vector<GroundTruthFace> out;
  for (const StaticObstacle& o : scene.statics) {
    for (size_t k = 0; k < o.mesh.faces.size(); ++k) {
      const auto& idx = o.mesh.faces[k];
      if (idx.size() < 3) continue;
      GroundTruthFace f;
      f.obstacle = o.mesh.name;
      f.index = uint32_t(k);
      for (uint32_t i : idx) f.outline.push_back(o.mesh.vertices.at(i));
      const V3 n2 = newell(f.outline);
      if (n2.norm() < 1e-12) continue;
      f.normal = n2.normalized();
      f.area = 0.5 * n2.norm();
      f.offset = f.normal.dot(centroid(f.outline, f.normal));
      out.push_back(std::move(f));
    }
  }
  return out;
}

void markVisibility(std::vector<GroundTruthFace>& faces, const WorkcellRenderer& renderer,
                    const std::vector<Camera>& trueCameras, const VisibilityRule& rule) {
  std::vector<std::vector<V3>> samples(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) samples[f] = sampleFace(faces[f], rule.sampleSpacing);
  std::vector<uint32_t> seen(faces.size(), 0);
  const double cosMax = std::cos(rule.maxIncidenceDeg * kDeg);
  for (const Camera& full : trueCameras) {
    if (full.width == 0 || full.height == 0) continue;
    const uint32_t w = std::max<uint32_t>(1, rule.renderWidth ? rule.renderWidth : full.width);
    const uint32_t h = std::max<uint32_t>(1, uint32_t(std::lround(double(full.height) * w / full.width)));
    const Camera cam = full.resized(w, h);
    const std::vector<uint16_t> depth = renderer.renderDepth(cam);
    const V3 c = cam.center();
    const V3 zAxis = cam.R.row(2).transpose();
    for (size_t f = 0; f < faces.size(); ++f) {
      const GroundTruthFace& face = faces[f];
      if (samples[f].empty()) continue;
      size_t visible = 0;
      for (const V3& p : samples[f]) {
        const V3 toCam = c - p;
        if (face.normal.dot(toCam) <= cosMax * toCam.norm()) continue;  // grazing or behind
        Eigen::Vector2d px;
        if (!cam.project(p, px) || !cam.inImage(px)) continue;
        const long i = std::clamp(std::lround(px.x()), 0L, long(w) - 1);
        const long j = std::clamp(std::lround(px.y()), 0L, long(h) - 1);
        const uint16_t d = depth[size_t(j) * w + size_t(i)];
        if (d == 0) {  // nothing on the ray: nothing in front either
          ++visible;
          continue;
        }
        // Compare with where the pixel's centre ray meets the face's plane, not with the sample's
        // own depth: the sample lies up to half a pixel off that ray, which on an oblique face
        // is several centimetres of depth at 160 pixels across, more than a table top's
        // thickness. Against the plane, the tolerance only has to absorb millimetre rounding;
        // and the rest of a convex solid lies behind each of its face planes, so a ray that just
        // misses the face near its edge still counts as unoccluded.
        const V3 ray = cam.rayDirection(double(i), double(j));
        const double denom = face.normal.dot(ray);
        double expected = cam.toCamera(p).z();
        if (denom < -1e-6) {
          const double t = (face.offset - face.normal.dot(c)) / denom;
          if (t > 0) expected = t * ray.dot(zAxis);
        }
        if (1e-3 * d >= expected - kDepthTolerance) ++visible;
      }
      if (double(visible) >= rule.minVisibleFraction * double(samples[f].size())) ++seen[f];
    }
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    faces[f].framesSeen = seen[f];
    faces[f].required = faces[f].area >= rule.minArea && seen[f] >= rule.minFrames;
  }
}

BrepScore scoreBrep(const CapturedBrep& brep, const std::vector<GroundTruthFace>& gt,
                    const ScoreOptions& o) {
  BrepScore s;
  s.groundTruthFaces = uint32_t(gt.size());
  std::vector<char> matchedAny(brep.faces.size(), 0);
  std::vector<V3> capturedNormal(brep.faces.size());
  for (size_t j = 0; j < brep.faces.size(); ++j) {
    const CapturedFace& cf = brep.faces[j];
    if (cf.role == FaceRole::Obstacle)
      ++s.capturedObstacleFaces;
    else
      ++s.capturedOtherFaces;
    // Normalised here so a slightly off-unit normal from a file cannot skew angle or offset.
    const double len = cf.normal.norm();
    capturedNormal[j] = len > 0 ? V3(cf.normal / len) : V3::Zero();
  }
  const double cosMax = std::cos(o.maxNormalDeg * kDeg);

  std::vector<double> hausdorff;
  for (size_t g = 0; g < gt.size(); ++g) {
    const GroundTruthFace& G = gt[g];
    FaceScore fs;
    fs.gt = g;
    if (G.required) ++s.required;
    const V3 cg = centroid(G.outline, G.normal);
    const PlaneFrame frame(G.normal, cg);
    std::vector<Pt> gpts;
    for (const V3& p : G.outline) gpts.push_back(frame.to2d(p));
    Poly gpoly;
    if (makePolygon(gpts, gpoly)) {
      const double gArea = bg::area(gpoly);
      MultiPoly covered;
      double bestOverlap = 0, bestOffset = 0;
      for (size_t j = 0; j < brep.faces.size(); ++j) {
        const CapturedFace& cf = brep.faces[j];
        if (cf.role != FaceRole::Obstacle || cf.outline.size() < 3) continue;
        const V3& n = capturedNormal[j];
        const double cosAngle = n.dot(G.normal);
        if (cosAngle < cosMax) continue;
        const double off = std::abs(n.dot(cg) - cf.offset);
        if (off > o.maxOffset) continue;
        std::vector<Pt> cpts;
        for (const V3& p : cf.outline) cpts.push_back(frame.to2d(p));
        Poly cpoly;
        if (!makePolygon(cpts, cpoly)) continue;
        MultiPoly inter;
        bg::intersection(gpoly, cpoly, inter);
        const double overlap = bg::area(inter);
        if (!(overlap > kMinOverlap)) continue;
        ++fs.matches;
        matchedAny[j] = 1;
        MultiPoly merged;
        bg::union_(covered, cpoly, merged);
        covered = std::move(merged);
        // Ties go to the nearer plane: a face 4 cm behind (a shelf panel behind a board's end)
        // can cover a small face exactly as fully as the face's own capture does.
        const bool tie = std::abs(overlap - bestOverlap) <= 1e-6 * std::max(overlap, bestOverlap);
        if (fs.matched < 0 || (tie ? off < bestOffset : overlap > bestOverlap)) {
          bestOverlap = overlap;
          bestOffset = off;
          fs.matched = int(j);
          fs.normalErrorDeg = std::acos(std::clamp(cosAngle, -1.0, 1.0)) / kDeg;
          fs.offsetErrorMm = 1000.0 * off;
        }
      }
      if (fs.matches > 0) {
        MultiPoly inside;
        bg::intersection(covered, gpoly, inside);
        fs.coverage = std::clamp(bg::area(inside) / gArea, 0.0, 1.0);
        const auto& best = brep.faces[size_t(fs.matched)].outline;
        fs.hausdorffMm = 1000.0 * std::max(directedHausdorff(G.outline, best),
                                           directedHausdorff(best, G.outline));
      }
      fs.found = fs.matches > 0 && fs.coverage >= o.minCoverage;
    }
    if (G.required && fs.found) {
      ++s.requiredFound;
      s.maxNormalErrorDeg = std::max(s.maxNormalErrorDeg, fs.normalErrorDeg);
      s.maxOffsetErrorMm = std::max(s.maxOffsetErrorMm, fs.offsetErrorMm);
      hausdorff.push_back(fs.hausdorffMm);
    }
    s.faces.push_back(fs);
  }
  for (size_t j = 0; j < brep.faces.size(); ++j)
    if (brep.faces[j].role == FaceRole::Obstacle && !matchedAny[j]) ++s.spurious;
  if (!hausdorff.empty()) {
    std::sort(hausdorff.begin(), hausdorff.end());
    const size_t m = hausdorff.size() / 2;
    s.medianHausdorffMm = hausdorff.size() % 2 ? hausdorff[m] : 0.5 * (hausdorff[m - 1] + hausdorff[m]);
  }
  return s;
}

nlohmann::json BrepScore::toJson(const std::vector<GroundTruthFace>& gt) const {
  nlohmann::json rows = nlohmann::json::array();
  for (const FaceScore& f : faces) {
    const GroundTruthFace& G = gt.at(f.gt);
    rows.push_back({{"obstacle", G.obstacle},
                    {"index", G.index},
                    {"normal", {G.normal.x(), G.normal.y(), G.normal.z()}},
                    {"offset_m", G.offset},
                    {"area_m2", G.area},
                    {"frames_seen", G.framesSeen},
                    {"required", G.required},
                    {"found", f.found},
                    {"matched", f.matched},
                    {"matches", f.matches},
                    {"coverage", f.coverage},
                    {"normal_error_deg", numberOrNull(f.normalErrorDeg)},
                    {"offset_error_mm", numberOrNull(f.offsetErrorMm)},
                    {"hausdorff_mm", numberOrNull(f.hausdorffMm)}});
  }
  return {{"faces", std::move(rows)},
          {"summary",
           {{"ground_truth_faces", groundTruthFaces},
            {"required", required},
            {"required_found", requiredFound},
            {"captured_obstacle_faces", capturedObstacleFaces},
            {"captured_other_faces", capturedOtherFaces},
            {"spurious", spurious},
            {"max_normal_error_deg", maxNormalErrorDeg},
            {"max_offset_error_mm", maxOffsetErrorMm},
            {"median_hausdorff_mm", medianHausdorffMm}}}};
}

std::string BrepScore::table(const std::vector<GroundTruthFace>& gt, bool allFaces) const {
  std::string t =
      "| face | area m² | frames | required | found | matches | coverage | normal ° | offset mm | "
      "Hausdorff mm |\n"
      "|---|---:|---:|:---:|:---:|---:|---:|---:|---:|---:|\n";
  for (const FaceScore& f : faces) {
    const GroundTruthFace& G = gt.at(f.gt);
    if (!allFaces && !G.required && f.matches == 0) continue;
    t += "| " + faceLabel(G) + " | " + fmt(G.area, "%.3f") + " | " + std::to_string(G.framesSeen) +
         " | " + (G.required ? "yes" : "") + " | " + (f.found ? "yes" : G.required ? "**no**" : "no") + " | " +
         std::to_string(f.matches) + " | " + fmt(100 * f.coverage, "%.0f %%") + " | " +
         fmt(f.normalErrorDeg, "%.2f") + " | " + fmt(f.offsetErrorMm, "%.1f") + " | " +
         fmt(f.hausdorffMm, "%.1f") + " |\n";
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\nRequired faces found: %u / %u (of %u ground-truth faces). Captured: %u obstacle "
                "faces (%u spurious), %u floor / wall / robot faces. Over the found required faces: "
                "max normal error %.2f°, max offset error %.1f mm, median boundary Hausdorff "
                "%.1f mm.\n",
                requiredFound, required, groundTruthFaces, capturedObstacleFaces, spurious,
                capturedOtherFaces, maxNormalErrorDeg, maxOffsetErrorMm, medianHausdorffMm);
  return t + buf;
}

}  // namespace hg

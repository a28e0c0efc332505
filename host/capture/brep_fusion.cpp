#include "host/capture/brep_fusion.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace hg {

Eigen::Isometry3d cameraToWorld(const Camera& c) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = c.R.transpose();
  T.translation() = -c.R.transpose() * c.t;
  return T;
}

namespace {

struct Observation {
  PointMoments m;  // camera frame, unweighted
  Plane plane;     // camera frame
  std::vector<Eigen::Vector3d> outline;
  double meanDepth = 0;
  uint32_t pixels = 0;
  int face = -1;
};

struct FrameRecord {
  Eigen::Isometry3d tracked, pose;  // camera -> world
  std::vector<Observation> obs;
};

struct Face {
  PointMoments m;  // world, weighted
  Plane plane;
  PlaneFrame frame;
  MultiPolygon2 area;  // in frame
  std::set<uint32_t> frames;
  bool alive = true;
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return K;
}

MultiPolygon2 unite(const MultiPolygon2& a, const Polygon2& b) {
  if (bg::area(b) <= 0) return a;
  MultiPolygon2 out;
  bg::union_(a, b, out);
  return out;
}

}  // namespace

struct BrepFusion::Impl {
  FusionOptions o;
  std::vector<FrameRecord> frames;
  std::vector<Face> faces;
  FusionStats stats;
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();  // world-side, of the last frame

  double obsWeight(const Observation& ob) const {
    const double s = o.sigma(ob.meanDepth);
    return 1.0 / (s * s);
  }

  // How well observation `ob` seen from `pose` fits face f; negative when it does not match.
  double matchCost(const Observation& ob, const Eigen::Isometry3d& pose, const Face& f) const {
    const Plane wp = ob.plane.transformed(pose);
    const double ang = angleDeg(wp.normal, f.plane.normal);
    if (ang > o.matchAngleDeg) return -1;
    const Eigen::Vector3d c = pose * ob.m.mean();
    // Parallel planes a few centimetres apart are different faces (a table top's edge and the
    // leg under it): the tolerance is the noise at the segment's depth, not a fixed slab.
    const double limit = std::max(o.matchDistance, 3 * o.sigma(ob.meanDepth));
    const double dist = std::abs(f.plane.distance(c));
    if (dist > limit) return -1;
    std::vector<Eigen::Vector3d> w;
    for (const auto& p : ob.outline) w.push_back(pose * p);
    const Polygon2 poly = projectOutline(f.frame, w);
    if (bg::area(poly) <= 0) return -1;
    const double gap = bg::distance(poly, f.area);
    if (gap > o.matchGap) return -1;
    return ang / o.matchAngleDeg + dist / limit + gap / o.matchGap;
  }

  int bestFace(const Observation& ob, const Eigen::Isometry3d& pose, std::vector<int>* all = nullptr) const {
    int best = -1;
    double bestCost = 1e30;
    for (size_t i = 0; i < faces.size(); ++i) {
      if (!faces[i].alive) continue;
      const double c = matchCost(ob, pose, faces[i]);
      if (c < 0) continue;
      if (all) all->push_back(int(i));
      if (c < bestCost) { bestCost = c; best = int(i); }
    }
    return best;
  }

  // Damped Gauss-Newton on the pose's small world-side motion (rotation w, translation t), the
  // observations' points against their faces' planes.
  Eigen::Isometry3d registerPose(const FrameRecord& fr, const Eigen::Isometry3d& start,
                                 const std::vector<int>& faceOf) const {
    Eigen::Isometry3d T = start;
    for (int it = 0; it < o.registrationIterations; ++it) {
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      int used = 0;
      for (size_t k = 0; k < fr.obs.size(); ++k) {
        if (faceOf[k] < 0) continue;
        const Face& f = faces[faceOf[k]];
        const PointMoments M = fr.obs[k].m.transformed(T);
        const double w = obsWeight(fr.obs[k]);
        const Eigen::Vector3d& n = f.plane.normal;
        const double d = f.plane.offset;
        // A segment whose points lie far off its face's plane after the motion so far is a
        // wrong match (a robot facet next to a board), not drift: it sits this one out.
        const double ms = (n.dot(M.outer * n) - 2 * d * n.dot(M.sum) + M.weight * d * d) / M.weight;
        const double limit = std::max(o.matchDistance / 2, 4 * o.sigma(fr.obs[k].meanDepth));
        if (it > 0 && ms > limit * limit) continue;
        const Eigen::Matrix3d K = skew(n);
        A.topLeftCorner<3, 3>() += w * K * M.outer * K.transpose();
        const Eigen::Matrix3d cross = -w * K * M.sum * n.transpose();
        A.topRightCorner<3, 3>() += cross;
        A.bottomLeftCorner<3, 3>() += cross.transpose();
        A.bottomRightCorner<3, 3>() += w * M.weight * n * n.transpose();
        g.head<3>() += -w * K * (M.outer * n - d * M.sum);
        g.tail<3>() += w * n * (n.dot(M.sum) - M.weight * d);
        ++used;
      }
      if (used == 0) return T;
      // Levenberg damping: directions no matched plane constrains (a frame seeing one wall
      // and the floor cannot fix motion along their common line) stay where tracking put them.
      const double lambda = 1e-2 * A.diagonal().maxCoeff() + 1e-9;
      A.diagonal().array() += lambda;
      const Eigen::Matrix<double, 6, 1> delta = A.ldlt().solve(-g);
      Eigen::Vector3d w = delta.head<3>(), t = delta.tail<3>();
      const double wMax = o.maxStepDeg * M_PI / 180;
      if (w.norm() > wMax) w *= wMax / w.norm();
      if (t.norm() > o.maxStep) t *= o.maxStep / t.norm();
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      if (w.norm() > 0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      D.translation() = t;
      T = D * T;
      if (t.norm() < 1e-5 && w.norm() < 1e-6) break;
    }
    return T;
  }

  void addToFace(Face& f, const Observation& ob, const Eigen::Isometry3d& pose, uint32_t frame, double scale = 1) {
    f.m.add(ob.m.transformed(pose), scale * obsWeight(ob));
    const Eigen::Vector3d n0 = f.plane.normal;
    f.plane = Plane::fit(f.m);
    if (f.plane.normal.dot(n0) < 0) f.plane.flip();
    std::vector<Eigen::Vector3d> w;
    for (const auto& p : ob.outline) w.push_back(pose * p);
    f.area = unite(f.area, projectOutline(f.frame, w));
    f.frames.insert(frame);
  }

  Face newFace(const Observation& ob, const Eigen::Isometry3d& pose, uint32_t frame) {
    Face f;
    f.plane = ob.plane.transformed(pose);
    f.frame = PlaneFrame::of(f.plane, pose * ob.m.mean());
    addToFace(f, ob, pose, frame);
    return f;
  }

  void join(int into, int from) {
    Face& a = faces[into];
    Face& b = faces[from];
    a.m.add(b.m);
    const Eigen::Vector3d n0 = a.plane.normal;
    a.plane = Plane::fit(a.m);
    if (a.plane.normal.dot(n0) < 0) a.plane.flip();
    for (const auto& part : b.area) {
      std::vector<Eigen::Vector3d> ring = liftRing(b.frame, part);
      a.area = unite(a.area, projectOutline(a.frame, ring));
    }
    a.frames.insert(b.frames.begin(), b.frames.end());
    b.alive = false;
    for (auto& fr : frames)
      for (auto& ob : fr.obs)
        if (ob.face == from) ob.face = into;
    ++stats.joined;
  }

  // Every face re-fitted from its observations at the current poses, with one reweighting step
  // against the first fit.
  void rebuild() {
    std::vector<Face> next(faces.size());
    for (size_t i = 0; i < faces.size(); ++i) next[i].alive = faces[i].alive;
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < faces.size(); ++i) next[i].m = PointMoments{};
      for (const auto& fr : frames)
        for (const auto& ob : fr.obs) {
          if (ob.face < 0 || !faces[ob.face].alive) continue;
          double scale = 1;
          if (pass == 1) {
            const Plane& ref = next[ob.face].plane;
            const Plane wp = ob.plane.transformed(fr.pose);
            const double dist = ref.distance(fr.pose * ob.m.mean()) / (3 * o.sigma(ob.meanDepth));
            const double ang = angleDeg(wp.normal, ref.normal) / 2.0;
            scale = 1.0 / (1.0 + dist * dist + ang * ang);
          }
          next[ob.face].m.add(ob.m.transformed(fr.pose), scale * obsWeight(ob));
        }
      for (size_t i = 0; i < faces.size(); ++i) {
        if (!next[i].alive || next[i].m.weight <= 0) continue;
        next[i].plane = Plane::fit(next[i].m);
        if (next[i].plane.normal.dot(faces[i].plane.normal) < 0) next[i].plane.flip();
      }
    }
    for (size_t i = 0; i < faces.size(); ++i) {
      if (!next[i].alive) continue;
      next[i].frame = PlaneFrame::of(next[i].plane, faces[i].frame.origin);
    }
    for (size_t fi = 0; fi < frames.size(); ++fi)
      for (const auto& ob : frames[fi].obs) {
        if (ob.face < 0 || !next[ob.face].alive) continue;
        std::vector<Eigen::Vector3d> w;
        for (const auto& p : ob.outline) w.push_back(frames[fi].pose * p);
        next[ob.face].area = unite(next[ob.face].area, projectOutline(next[ob.face].frame, w));
        next[ob.face].frames.insert(uint32_t(fi));
      }
    faces = std::move(next);
  }

  // Faces that have come to lie on one plane, overlapping or touching, become one.
  void mergeCoplanar() {
    for (size_t i = 0; i < faces.size(); ++i) {
      if (!faces[i].alive) continue;
      for (size_t j = i + 1; j < faces.size(); ++j) {
        if (!faces[j].alive || !faces[i].alive) continue;
        const Face &a = faces[i], &b = faces[j];
        if (angleDeg(a.plane.normal, b.plane.normal) > o.matchAngleDeg / 2) continue;
        const Eigen::Vector3d cb = b.m.mean(), ca = a.m.mean();
        if (std::abs(a.plane.distance(cb)) > o.matchDistance / 2 || std::abs(b.plane.distance(ca)) > o.matchDistance / 2)
          continue;
        MultiPolygon2 bInA;
        for (const auto& part : b.area) bInA = unite(bInA, projectOutline(a.frame, liftRing(b.frame, part)));
        if (bg::distance(bInA, a.area) > 0.02) continue;
        join(int(i), int(j));
      }
    }
  }
};

BrepFusion::BrepFusion(const FusionOptions& o) : impl_(std::make_unique<Impl>()) { impl_->o = o; }
BrepFusion::~BrepFusion() = default;
BrepFusion::BrepFusion(BrepFusion&&) noexcept = default;
BrepFusion& BrepFusion::operator=(BrepFusion&&) noexcept = default;

void BrepFusion::addFrame(const Camera& tracked, const FramePlanes& planes) {
  Impl& I = *impl_;
  FrameRecord fr;
  fr.tracked = cameraToWorld(tracked);
  for (const auto& s : planes.segments) {
    if (s.outline.size() < 3) continue;
    Observation ob;
    ob.m = s.moments;
    ob.plane = s.plane;
    ob.outline = s.outline;
    ob.meanDepth = s.meanDepth;
    ob.pixels = s.pixels;
    fr.obs.push_back(std::move(ob));
  }
  const uint32_t index = uint32_t(I.frames.size());
  fr.pose = I.correction * fr.tracked;
  if (I.o.registerFrames && !I.faces.empty()) {
    for (int round = 0; round < 2; ++round) {
      // Registration trusts faces seen in two frames or more, and segments of some size:
      // small ones (a robot's facets, a board's edge) fit any nearby plane.
      std::vector<int> faceOf(fr.obs.size(), -1);
      for (size_t k = 0; k < fr.obs.size(); ++k) {
        if (fr.obs[k].pixels < I.o.minRegistrationPixels) continue;
        const int f = I.bestFace(fr.obs[k], fr.pose);
        if (f >= 0 && I.faces[f].frames.size() >= 2) faceOf[k] = f;
      }
      fr.pose = I.registerPose(fr, fr.pose, faceOf);
    }
    I.correction = fr.pose * fr.tracked.inverse();
  }
  I.frames.push_back(std::move(fr));
  FrameRecord& f = I.frames.back();
  for (auto& ob : f.obs) {
    std::vector<int> all;
    const int best = I.bestFace(ob, f.pose, &all);
    ++I.stats.segments;
    if (best < 0) {
      ob.face = int(I.faces.size());
      I.faces.push_back(I.newFace(ob, f.pose, index));
      ++I.stats.created;
      continue;
    }
    ++I.stats.matched;
    ob.face = best;
    I.addToFace(I.faces[best], ob, f.pose, index);
    for (int other : all)
      if (other != best && I.faces[other].alive) I.join(best, other);
  }
  const double corr = (f.pose.translation() - f.tracked.translation()).norm();
  ++I.stats.frames;
  I.stats.meanCorrection += (corr - I.stats.meanCorrection) / I.stats.frames;
  I.stats.maxCorrection = std::max(I.stats.maxCorrection, corr);
}

void BrepFusion::refine(int rounds) {
  Impl& I = *impl_;
  for (int r = 0; r < rounds; ++r) {
    if (I.o.registerFrames)
      for (auto& fr : I.frames) {
        std::vector<int> faceOf;
        for (const auto& ob : fr.obs)
          faceOf.push_back(ob.face >= 0 && I.faces[ob.face].alive && I.faces[ob.face].frames.size() >= I.o.minFrames &&
                                   ob.pixels >= I.o.minRegistrationPixels
                               ? ob.face
                               : -1);
        fr.pose = I.registerPose(fr, fr.pose, faceOf);
      }
    I.rebuild();
    I.mergeCoplanar();
  }
}

CapturedBrep BrepFusion::model() const {
  const Impl& I = *impl_;
  CapturedBrep out;
  for (const Face& f : I.faces) {
    if (!f.alive || f.frames.size() < I.o.minFrames) continue;
    double rms = 0;
    Plane::fit(f.m, &rms);
    for (const Polygon2& part : f.area) {
      Polygon2 simple;
      bg::simplify(part, simple, I.o.simplify);
      bg::correct(simple);
      simple.inners().clear();  // a hole is something in front of the face, not a hole in it
      const double a = bg::area(simple);
      if (a < I.o.minArea) continue;
      CapturedFace cf;
      cf.normal = f.plane.normal;
      cf.offset = f.plane.offset;
      cf.outline = liftRing(f.frame, simple);
      cf.area = a;
      cf.frames = uint32_t(f.frames.size());
      cf.weight = f.m.weight;
      cf.planeSigma = rms;
      out.faces.push_back(std::move(cf));
    }
  }
  return out;
}

size_t BrepFusion::frames() const { return impl_->frames.size(); }
size_t BrepFusion::liveFaces() const {
  size_t n = 0;
  for (const auto& f : impl_->faces) n += f.alive;
  return n;
}
Eigen::Isometry3d BrepFusion::pose(size_t f) const { return impl_->frames.at(f).pose; }
const FusionStats& BrepFusion::stats() const { return impl_->stats; }

}  // namespace hg

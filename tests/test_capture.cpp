// The offline B-Rep capture's own steps: per-frame plane extraction, fusion with registration,
// alignment to the cell, export, and the conservativeness of the copy the online part loads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "engine/error.h"
#include "host/capture/brep_alignment.h"
#include "host/capture/brep_capture.h"
#include "host/capture/brep_export.h"
#include "host/capture/brep_fusion.h"
#include "host/capture/plane_extraction.h"
#include "host/occlusion/static_occlusion.h"
#include "host/synth/depth_sensor_model.h"
#include "host/synth/scene.h"

#include <opencv2/imgcodecs.hpp>

namespace hg {
namespace {

namespace fs = std::filesystem;

// A floor (z = 0) and one box, ray cast exactly: the test's own renderer, so the extraction is
// checked against geometry it does not share code with.
struct BoxScene {
  Eigen::Vector3d lo{-0.3, -0.2, 0.0}, hi{0.3, 0.2, 0.5};

  std::vector<float> depth(const Camera& cam) const {
    std::vector<float> out(size_t(cam.width) * cam.height, 0);
    const Eigen::Vector3d o = cam.center();
    const Eigen::Vector3d zAxis = cam.R.row(2).transpose();
    for (uint32_t v = 0; v < cam.height; ++v)
      for (uint32_t u = 0; u < cam.width; ++u) {
        const Eigen::Vector3d d = cam.rayDirection(u, v);
        double t = d.z() < -1e-9 ? -o.z() / d.z() : 1e30;
        double t0 = 0, t1 = 1e30;  // slab test
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          if (std::abs(d(a)) < 1e-12) {
            if (o(a) < lo(a) || o(a) > hi(a)) hit = false;
            continue;
          }
          double ta = (lo(a) - o(a)) / d(a), tb = (hi(a) - o(a)) / d(a);
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          if (t0 > t1) hit = false;
        }
        if (hit && t0 > 0) t = std::min(t, t0);
        if (t < 1e29) out[size_t(v) * cam.width + u] = float(t * d.dot(zAxis));
      }
    return out;
  }
};

Camera viewFrom(const Eigen::Vector3d& eye, uint32_t w = 320, uint32_t h = 240) {
  return Camera::lookAt(eye, {0, 0, 0.25}, {0, 0, 1}, w, h, 58);
}

// The segment whose world normal is nearest n (camera c), or nullptr.
const PlaneSegment* segmentFacing(const FramePlanes& fp, const Camera& c, const Eigen::Vector3d& n, double maxDeg = 5) {
  const PlaneSegment* best = nullptr;
  double bestDeg = maxDeg;
  for (const auto& s : fp.segments) {
    const Eigen::Vector3d wn = c.R.transpose() * s.plane.normal;
    const double a = angleDeg(wn, n);
    if (a < bestDeg) { bestDeg = a; best = &s; }
  }
  return best;
}

// A sensor with next to no noise: the thresholds that scale with it are tight.
PlaneExtractionOptions exactSensor() {
  PlaneExtractionOptions o;
  o.noiseAt1m = 2e-4;
  o.noiseFloor = 3e-4;
  return o;
}

TEST(PlaneExtraction, FindsTheFloorAndTheBoxFacesExactly) {
  const BoxScene scene;
  const Camera cam = viewFrom({1.6, -1.2, 1.4}, 640, 480);
  const PlaneExtractor ex(cam, exactSensor());
  const FramePlanes fp = ex.extract(scene.depth(cam));
  const Eigen::Isometry3d toWorld = cameraToWorld(cam);
  struct Want { Eigen::Vector3d n; double offset; };
  for (const Want& w : {Want{{0, 0, 1}, 0.0}, Want{{0, 0, 1}, 0.5}, Want{{1, 0, 0}, 0.3}, Want{{0, -1, 0}, 0.2}}) {
    const PlaneSegment* s = nullptr;
    for (const auto& seg : fp.segments) {
      const Plane p = seg.plane.transformed(toWorld);
      if (angleDeg(p.normal, w.n) < 0.5 && std::abs(p.offset - w.offset) < 0.005) s = &seg;
    }
    ASSERT_NE(s, nullptr) << "no segment on n=" << w.n.transpose() << " d=" << w.offset;
    EXPECT_LT(s->rms, 1e-3);
  }
  // The box top's polygon: within five pixel footprints (4 mm each here) of the truth: contours
  // run through the boundary pixels' centres, are simplified at 1.5 pixels, and at the crease
  // with a side face the pixels within the noise of both planes may go either way.
  const PlaneSegment* top = nullptr;
  for (const auto& seg : fp.segments)
    if (std::abs(seg.plane.transformed(toWorld).offset - 0.5) < 0.005) top = &seg;
  ASSERT_NE(top, nullptr);
  double area = outlineArea(top->outline, top->plane.normal);
  EXPECT_NEAR(area, 0.6 * 0.4, 0.015);
  for (const auto& v : top->outline) {
    const Eigen::Vector3d p = toWorld * v;
    EXPECT_NEAR(p.z(), 0.5, 2e-3);
    EXPECT_LT(std::abs(p.x()), 0.3 + 0.02);
    EXPECT_LT(std::abs(p.y()), 0.2 + 0.02);
  }
  // Every labelled pixel belongs to a kept segment.
  for (int32_t l : fp.labels) EXPECT_LT(l, int32_t(fp.segments.size()));
}

TEST(PlaneExtraction, FillsSmallHolesButNotAcrossDepthEdges) {
  const BoxScene scene;
  const Camera cam = viewFrom({1.6, -1.2, 1.4});
  std::vector<float> d = scene.depth(cam);
  std::mt19937 rng(3);
  std::vector<float> holed = d;
  for (auto& z : holed)
    if (rng() % 50 == 0) z = 0;  // 2 % missing at random
  const PlaneExtractor ex(cam);
  const FramePlanes clean = ex.extract(d), filled = ex.extract(holed);
  EXPECT_GT(filled.filledPixels, 0u);
  EXPECT_EQ(clean.segments.size(), filled.segments.size());
  // A hole of 3 pixels across the box's silhouette: filled from its own surface (the column's
  // neighbours) or not at all, never with depths between the box and the floor.
  std::vector<float> edge = d;
  uint32_t row = cam.height / 2, cut = 0;
  for (uint32_t u = 1; u < cam.width; ++u) {
    const float a = edge[row * cam.width + u - 1], b = edge[row * cam.width + u];
    if (a > 0 && b > 0 && std::abs(a - b) > 0.2f) { cut = u; break; }
  }
  ASSERT_GT(cut, 2u);
  for (uint32_t u = cut - 1; u <= cut + 1; ++u) edge[row * cam.width + u] = 0;
  const FramePlanes e = ex.extract(edge);
  for (uint32_t u = cut - 1; u <= cut + 1; ++u) {
    const int32_t got = e.labels[row * cam.width + u], want = clean.labels[row * cam.width + u];
    if (got < 0) continue;
    ASSERT_GE(want, 0);
    EXPECT_LT(angleDeg(e.segments[got].plane.normal, clean.segments[want].plane.normal), 1.0) << u;
    EXPECT_LT(std::abs(e.segments[got].plane.offset - clean.segments[want].plane.offset), 0.005) << u;
  }
}

TEST(PlaneExtraction, HoldsUnderTheSensorNoiseModel) {
  const BoxScene scene;
  const Camera cam = viewFrom({1.6, -1.2, 1.4}, 640, 480);
  const std::vector<float> noisy = applyDepthNoise(cam, scene.depth(cam), DepthNoiseModel{}, 7);
  const FramePlanes fp = PlaneExtractor(cam).extract(noisy);
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0)})
    EXPECT_NE(segmentFacing(fp, cam, n, 1.5), nullptr) << n.transpose();
}

TEST(PlaneExtraction, RefusesAWrongSizedImage) {
  const Camera cam = viewFrom({1.6, -1.2, 1.4});
  const PlaneExtractor ex(cam);
  EXPECT_THROW(ex.extract(std::vector<float>(100, 1.0f)), InputError);
}

// Frames of the box scene from an arc of poses; the tracker's poses drift along x and z, which
// the box's +x side and top (seen in every frame) pin down. (Drift along y would be unobservable
// in the frames that see no y-facing side: registration cannot, and must not, invent it.)
struct Sweep {
  std::vector<Camera> truth, tracked;
  std::vector<FramePlanes> planes;
};

Sweep circleSweep(int frames, double drift) {
  Sweep s;
  const BoxScene scene;
  for (int i = 0; i < frames; ++i) {
    const double a = -0.6 + 1.2 * i / std::max(1, frames - 1);
    const Camera c = viewFrom({1.9 * std::cos(a), 1.9 * std::sin(a), 1.3});
    s.truth.push_back(c);
    Camera t = c;
    // world -> camera of a camera displaced by `drift * i / frames` along +y.
    t.t = c.t - c.R * Eigen::Vector3d(drift * i / frames, 0, 0.5 * drift * i / frames);
    s.tracked.push_back(t);
    s.planes.push_back(PlaneExtractor(c, exactSensor()).extract(scene.depth(c)));
  }
  return s;
}

double worstPlaneError(const CapturedBrep& b, double* offsetErr) {
  double worstDeg = 0;
  *offsetErr = 0;
  for (const auto& f : b.faces) {
    // The nearest true plane of the box scene.
    struct P { Eigen::Vector3d n; double d; };
    double bestDeg = 1e9, bestOff = 1e9, bestCost = 1e9;
    for (const P& p : {P{{0, 0, 1}, 0}, P{{0, 0, 1}, 0.5}, P{{1, 0, 0}, 0.3}, P{{-1, 0, 0}, 0.3}, P{{0, 1, 0}, 0.2},
                       P{{0, -1, 0}, 0.2}}) {
      const double a = angleDeg(f.normal, p.n), off = std::abs(f.offset - p.d);
      if (a + 100 * off < bestCost) { bestCost = a + 100 * off; bestDeg = a; bestOff = off; }
    }
    worstDeg = std::max(worstDeg, bestDeg);
    *offsetErr = std::max(*offsetErr, bestOff);
  }
  return worstDeg;
}

TEST(BrepFusion, MergesFramesIntoOneFacePerPlane) {
  const Sweep s = circleSweep(8, 0.0);
  BrepFusion fusion;
  for (size_t i = 0; i < s.truth.size(); ++i) fusion.addFrame(s.truth[i], s.planes[i]);
  fusion.refine(2);
  const CapturedBrep b = fusion.model();
  // Floor, box top, and the box sides the arc sees (+x, and -y / +y at its ends).
  EXPECT_GE(b.faces.size(), 3u);
  EXPECT_LE(b.faces.size(), 5u);
  double off = 0;
  EXPECT_LT(worstPlaneError(b, &off), 0.2);
  EXPECT_LT(off, 0.002);
  for (const auto& f : b.faces) EXPECT_GE(f.frames, 3u);
}

TEST(BrepFusion, RegistrationTakesOutTrackingDrift) {
  const Sweep s = circleSweep(12, 0.06);
  FusionOptions exact;
  exact.noiseAt1m = 2e-4;
  exact.noiseFloor = 3e-4;
  FusionOptions noRegistration = exact;
  noRegistration.registerFrames = false;
  BrepFusion plain(noRegistration);
  BrepFusion registered(exact);
  for (size_t i = 0; i < s.truth.size(); ++i) {
    plain.addFrame(s.tracked[i], s.planes[i]);
    registered.addFrame(s.tracked[i], s.planes[i]);
  }
  registered.refine(3);
  double errPlain = 0, errReg = 0;
  for (size_t i = 0; i < s.truth.size(); ++i) {
    errPlain = std::max(errPlain, (plain.pose(i).translation() - s.truth[i].center()).norm());
    // The model may sit anywhere as a whole: compare relative to frame 0.
    const Eigen::Isometry3d rel = registered.pose(0) * cameraToWorld(s.truth[0]).inverse();
    errReg = std::max(errReg, ((rel.inverse() * registered.pose(i)).translation() - s.truth[i].center()).norm());
  }
  EXPECT_GT(errPlain, 0.05);
  EXPECT_LT(errReg, 0.01);
}

TEST(BrepFusion, DropsFacesSeenInTooFewFrames) {
  const Sweep s = circleSweep(2, 0.0);
  BrepFusion fusion;
  for (size_t i = 0; i < s.truth.size(); ++i) fusion.addFrame(s.truth[i], s.planes[i]);
  EXPECT_TRUE(fusion.model().faces.empty());
}

CapturedFace rectFace(const Eigen::Vector3d& n, const Eigen::Vector3d& centre, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  CapturedFace f;
  f.normal = n.normalized();
  f.offset = f.normal.dot(centre);
  f.outline = {centre - a - b, centre + a - b, centre + a + b, centre - a + b};
  if ((f.outline[1] - f.outline[0]).cross(f.outline[2] - f.outline[1]).dot(f.normal) < 0)
    std::reverse(f.outline.begin(), f.outline.end());
  f.area = 4 * a.norm() * b.norm();
  f.frames = 10;
  return f;
}

TEST(BrepAlignment, FindsTheCellFrameAndTheRobotsFaces) {
  const Scene scene = defaultScene();
  const Box3& cell = scene.cell;
  const std::vector<double> q = scene.jointsAt(0);
  CapturedBrep world;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  world.faces.push_back(rectFace(Z, {0, 0, 0}, 1.9 * X, 1.9 * Y));                // floor
  world.faces.push_back(rectFace(X, {-2, 0.5, 1.0}, 1.2 * Y, 0.9 * Z));           // walls, facing in
  world.faces.push_back(rectFace(-X, {2, -0.3, 1.0}, 1.5 * Y, 0.9 * Z));
  world.faces.push_back(rectFace(Y, {0.2, -2, 1.0}, 1.4 * X, 0.9 * Z));
  world.faces.push_back(rectFace(Z, {0.4, -0.9, 0.76}, 0.6 * X, 0.3 * Y));        // the table top
  // Faces on the arm, as if captured: its largest triangles away from the base's axis (the base
  // is round: it cannot tell the four yaws apart, the arm can).
  const TriangleMesh arm = scene.robot.worldMesh(q, true);
  std::vector<std::pair<double, size_t>> big;
  for (size_t i = 0; i < arm.triangles.size(); ++i) {
    const auto& t = arm.triangles[i];
    const Eigen::Vector3d a = arm.vertices[t[0]].cast<double>(), b = arm.vertices[t[1]].cast<double>(),
                          c = arm.vertices[t[2]].cast<double>();
    if (((a + b + c) / 3).head<2>().norm() < 0.3) continue;
    big.push_back({0.5 * (b - a).cross(c - a).norm(), i});
  }
  std::sort(big.rbegin(), big.rend());
  for (size_t k = 0; k < 12 && k < big.size(); ++k) {
    const auto& t = arm.triangles[big[k].second];
    CapturedFace f;
    f.outline = {arm.vertices[t[0]].cast<double>(), arm.vertices[t[1]].cast<double>(), arm.vertices[t[2]].cast<double>()};
    f.normal = (f.outline[1] - f.outline[0]).cross(f.outline[2] - f.outline[0]).normalized();
    f.offset = f.normal.dot(f.outline[0]);
    f.area = big[k].first;
    f.frames = 5;
    world.faces.push_back(f);
  }
  // The same model as a tracker saw it: turned by 127 degrees and moved.
  Eigen::Isometry3d toTracker = Eigen::Isometry3d::Identity();
  toTracker.linear() = Eigen::AngleAxisd(127 * M_PI / 180, Z).toRotationMatrix();
  toTracker.translation() = Eigen::Vector3d(0.7, -1.1, -1.35);
  CapturedBrep seen = world;
  transformBrep(seen, toTracker);
  const AlignmentResult r = alignToCell(seen, cell, &scene.robot, q);
  EXPECT_TRUE(r.floorFound);
  const Eigen::Isometry3d err = r.trackerToWorld * toTracker;
  EXPECT_LT(err.translation().norm(), 1e-6) << err.matrix();
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 1e-6);
  EXPECT_EQ(r.floorFaces, 1u);
  EXPECT_EQ(r.wallFaces, 3u);
  EXPECT_EQ(r.robotFaces, 12u);
  uint32_t obstacles = 0;
  for (const auto& f : seen.faces) obstacles += f.role == FaceRole::Obstacle;
  EXPECT_EQ(obstacles, 1u);
}

TEST(BrepExport, ConservativeCopyCoversTheFaceAndRoundTrips) {
  CapturedBrep b;
  b.errorBound = 0.02;
  b.faces.push_back(rectFace({0, 0, 1}, {0, 0, 0.7}, {0.5, 0, 0}, {0, 0.3, 0}));
  CapturedFace floor = rectFace({0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  floor.role = FaceRole::Floor;
  b.faces.push_back(floor);
  const auto meshes = conservativeObstacles(b);
  ASSERT_EQ(meshes.size(), 1u);  // the floor is not an obstacle
  ASSERT_EQ(meshes[0].faces.size(), 6u);  // the top's prism down to the floor
  double zmin = 1e9, zmax = -1e9, xmax = 0;
  for (const auto& v : meshes[0].vertices) {
    zmin = std::min(zmin, v.z());
    zmax = std::max(zmax, v.z());
    xmax = std::max(xmax, v.x());
  }
  EXPECT_NEAR(zmin, -0.02, 1e-9);
  EXPECT_NEAR(zmax, 0.72, 1e-9);
  EXPECT_NEAR(xmax, 0.52, 1e-6);
  // A vertical face alone (a shelf's side panel seen from one side) still becomes a slab.
  CapturedBrep panel;
  panel.errorBound = 0.02;
  panel.faces.push_back(rectFace({0, -1, 0}, {1.5, 0.4, 0.8}, {0.2, 0, 0}, {0, 0, 0.8}));
  const auto slab = conservativeObstacles(panel);
  ASSERT_EQ(slab.size(), 1u);
  double ylo = 1e9, yhi = -1e9;
  for (const auto& v : slab[0].vertices) {
    ylo = std::min(ylo, v.y());
    yhi = std::max(yhi, v.y());
  }
  EXPECT_NEAR(ylo, 0.38, 1e-6);
  EXPECT_NEAR(yhi, 0.42, 1e-6);
  const fs::path dir = fs::temp_directory_path() / "hg_test_capture_export";
  fs::create_directories(dir);
  writeBrepSceneJson((dir / "b.json").string(), b);
  writeBrepObj((dir / "b.obj").string(), b);
  const auto back = readStaticBreps((dir / "b.json").string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].vertices.size(), meshes[0].vertices.size());
  const auto obj = readStaticBreps((dir / "b.obj").string());
  ASSERT_EQ(obj.size(), 1u);
  EXPECT_EQ(obj[0].faces.size(), 1u);  // the OBJ: the face as captured
  std::ofstream((dir / "bad.json").string()) << "{\"static_obstacles\": [{\"vertices\": [[0,0,0]], \"faces\": [[0, 1, 2]]}]}";
  EXPECT_THROW(readStaticBreps((dir / "bad.json").string()), InputError);
  std::ofstream((dir / "empty.json").string()) << "{\"nothing\": 1}";
  EXPECT_THROW(readStaticBreps((dir / "empty.json").string()), InputError);
  EXPECT_THROW(readStaticBreps((dir / "missing.json").string()), InputError);
  fs::remove_all(dir);
}

// The safety property behind --static-breps: a capture off by less than its error bound still
// marks everything the true obstacle hides; with no bound it would not.
TEST(BrepExport, GrownCopyKeepsStaticOcclusionConservative) {
  const Scene scene = defaultScene();
  std::vector<Camera> cams;
  for (size_t c = 0; c < scene.cameras.size(); c += 2) cams.push_back(scene.cameras[c].resized(480, 270));
  const PolygonMesh truthBox = makeBox("crate", {-1.6, -1.6, 0.0}, {-1.0, -1.0, 0.5});
  // The capture: the crate's five visible faces, each shrunk by up to 30 mm and its plane 20 mm
  // inside the true one. (The cameras are sharp enough, 480 x 270, for the occlusion raster's
  // own one-pixel margin, nor the octree's leaves at depth 9 (8 mm), to cover that.)
  CapturedBrep b;
  for (const auto& face : truthBox.faces) {
    CapturedFace f;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (uint32_t v : face) c += truthBox.vertices[v];
    c /= double(face.size());
    f.normal = (truthBox.vertices[face[1]] - truthBox.vertices[face[0]])
                   .cross(truthBox.vertices[face[2]] - truthBox.vertices[face[1]])
                   .normalized();
    if (f.normal.z() < -0.5) continue;  // on the floor: never seen
    for (uint32_t v : face) {
      const Eigen::Vector3d p = truthBox.vertices[v];
      f.outline.push_back(p + (c - p).normalized() * 0.03 - 0.02 * f.normal);
    }
    f.offset = f.normal.dot(f.outline[0]);
    f.area = outlineArea(f.outline, f.normal);
    b.faces.push_back(f);
  }
  auto hiddenClear = [&](double bound) {
    b.errorBound = bound;
    const StaticOcclusion so = StaticOcclusion::build(cams, conservativeObstacles(b), scene.cell, 9, 2);
    return checkStaticOcclusion(so, cams, {truthBox}, 100000, 1).hiddenUnmarked;
  };
  EXPECT_EQ(hiddenClear(0.04), 0u);
  EXPECT_GT(hiddenClear(0.0), 0u);  // the check can fail: without the bound the gap shows
}

// A recording in the TUM RGB-D layout (16-bit depth / 5000, groundtruth.txt, associations.txt)
// through the whole capture: what a real sensor's files take.
TEST(BrepCapture, RunsOnATumRecording) {
  const BoxScene scene;
  const fs::path dir = fs::temp_directory_path() / "hg_test_capture_tum";
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  std::ofstream gt(dir / "groundtruth.txt"), assoc(dir / "associations.txt");
  gt << "# timestamp tx ty tz qx qy qz qw\n";
  char line[256];
  const int frames = 10;
  Camera intr;
  for (int i = 0; i < frames; ++i) {
    const double a = -0.6 + 1.2 * i / (frames - 1);
    const Camera c = viewFrom({1.9 * std::cos(a), 1.9 * std::sin(a), 1.3});
    intr = c;
    const std::vector<float> d = scene.depth(c);
    cv::Mat png(int(c.height), int(c.width), CV_16U);
    for (uint32_t k = 0; k < d.size(); ++k) png.at<uint16_t>(int(k / c.width), int(k % c.width)) = uint16_t(std::lround(d[k] * 5000));
    const double t = 1.0 + i / 30.0;
    std::snprintf(line, sizeof line, "depth/%.6f.png", t);
    cv::imwrite((dir / line).string(), png);
    const Eigen::Isometry3d T = cameraToWorld(c);
    const Eigen::Quaterniond q(T.linear());
    std::snprintf(line, sizeof line, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t, T.translation().x(),
                  T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
    gt << line;
    std::snprintf(line, sizeof line, "%.6f rgb/%.6f.png %.6f depth/%.6f.png\n", t, t, t, t);
    assoc << line;
  }
  gt.close();
  assoc.close();
  const DepthSweep sweep = readTumSequence(dir.string(), &intr);
  ASSERT_EQ(sweep.size(), size_t(frames));
  CaptureOptions o;
  o.extraction = exactSensor();
  o.alignment.automatic = false;
  o.alignment.initial = Eigen::Isometry3d::Identity();
  const CaptureResult r = captureBrep(sweep, Box3{{-2, -2, 0}, {2, 2, 2.5}}, nullptr, {}, o);
  EXPECT_EQ(r.frames, uint32_t(frames));
  double off = 0;
  ASSERT_GE(r.brep.faces.size(), 3u);
  EXPECT_LT(worstPlaneError(r.brep, &off), 0.3);
  EXPECT_LT(off, 0.003);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hg

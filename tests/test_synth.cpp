// The synthetic workcell: kinematics, analytic capsule geometry, scene parsing, and the
// renderer's ground truth checked against the analytic definitions it must agree with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "engine/error.h"
#include "host/dataset/dataset.h"
#include "host/robot/robot.h"
#include "host/synth/capsule.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "host/synth/textures.h"
#include "host/synth/synth_writer.h"
#include "test_support.h"

namespace hg {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d flange(const RobotModel& r, const std::vector<double>& q) {
  return r.frames(q).back().translation();
}

// ---------------------------------------------------------------- kinematics

TEST(Robot, DefaultArmHandComputedPoses) {
  const RobotModel r = defaultArm();
  ASSERT_EQ(r.dof(), 6u);
  // Straight up: shoulder 0.55 + upper arm 0.625 + forearm 0.625 + flange 0.11.
  EXPECT_TRUE(flange(r, {0, 0, 0, 0, 0, 0}).isApprox(Eigen::Vector3d(0, 0, 1.91), 1e-12));
  // Shoulder at 90 degrees: the whole arm horizontal along +x at shoulder height.
  EXPECT_TRUE(flange(r, {0, 90 * kDeg, 0, 0, 0, 0}).isApprox(Eigen::Vector3d(1.36, 0, 0.55), 1e-12));
  // Base turned 90 degrees too: along +y.
  const Eigen::Vector3d p = flange(r, {90 * kDeg, 90 * kDeg, 0, 0, 0, 0});
  EXPECT_NEAR((p - Eigen::Vector3d(0, 1.36, 0.55)).norm(), 0, 1e-12);
  // Elbow at 90: upper arm up to (0, 0, 1.175), forearm and flange along +x from there.
  EXPECT_NEAR((flange(r, {0, 0, 90 * kDeg, 0, 0, 0}) - Eigen::Vector3d(0.735, 0, 1.175)).norm(), 0, 1e-12);
  // Wrist bend of 90 with the elbow at 90: the flange points down from the wrist centre.
  EXPECT_NEAR((flange(r, {0, 0, 90 * kDeg, 0, 90 * kDeg, 0}) - Eigen::Vector3d(0.625, 0, 1.065)).norm(), 0, 1e-12);
}

TEST(Robot, BasePoseMovesEverything) {
  RobotModel r = defaultArm();
  r.base = Eigen::Translation3d(1, 2, 0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR((flange(r, {0, 90 * kDeg, 0, 0, 0, 0}) - Eigen::Vector3d(1, 3.36, 0.55)).norm(), 0, 1e-12);
  EXPECT_THROW(r.frames({0, 0}), InputError);
}

TEST(Robot, LinkMeshesFollowTheJoints) {
  const RobotModel r = defaultArm();
  // Every vertex of the posed arm lies within the link radius of the kinematic chain: the
  // meshes are attached to the right frames.
  for (const auto& q : {std::vector<double>{0, 0, 0, 0, 0, 0}, std::vector<double>{0.3, 0.8, 1.2, -0.5, 0.9, 2.0}}) {
    const auto f = r.frames(q);
    const TriangleMesh m = r.worldMesh(q, false);
    ASSERT_GT(m.size(), 100u);
    for (const auto& v : m.vertices) {
      double best = 1e9;
      for (size_t i = 0; i + 1 < f.size(); ++i) {
        const Eigen::Vector3d a = f[i].translation(), b = f[i + 1].translation();
        // Links follow the DH "L": along z_i by d, then along x by a.
        const Eigen::Vector3d elbow = a + f[i].rotation().col(2) * r.joints[i].d;
        best = std::min({best, pointSegmentDistance(v.cast<double>(), a, elbow),
                         pointSegmentDistance(v.cast<double>(), elbow, b)});
      }
      EXPECT_LT(best, 0.2) << "vertex " << v.transpose();
    }
  }
}

TEST(Robot, TrajectorySmoothstepBetweenKeys) {
  JointTrajectory t;
  t.keys = {{0.0, {0.0, 1.0}}, {2.0, {1.0, -1.0}}};
  EXPECT_EQ(t.at(-1), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(t.at(5), (std::vector<double>{1.0, -1.0}));
  EXPECT_NEAR(t.at(1.0)[0], 0.5, 1e-15);
  EXPECT_NEAR(t.at(0.5)[0], 0.15625, 1e-15);  // smoothstep(0.25)
}

// ---------------------------------------------------------------- capsules

TEST(Capsule, SegmentBoxDistanceMatchesDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    const Box3 box{lo, lo + Eigen::Vector3d(0.1 + std::abs(u(rng)), 0.1 + std::abs(u(rng)), 0.1 + std::abs(u(rng)))};
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    double sampled = 1e9;
    for (int i = 0; i <= 20000; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (i / 20000.0);
      sampled = std::min(sampled, (p - p.cwiseMax(box.lo).cwiseMin(box.hi)).norm());
    }
    const double exact = segmentBoxDistance(a, b, box);
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_NEAR(exact, sampled, 1e-3 * (b - a).norm());
  }
}

TEST(Capsule, RayIntersectionMatchesMarching) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Capsule c{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.1 + 0.3 * std::abs(u(rng))};
    const Eigen::Vector3d o(3 * u(rng), 3 * u(rng), 3 + u(rng));
    const Eigen::Vector3d d = (Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0) - o).normalized();
    const double t = intersectCapsule(c, o, d, 0, 100);
    // March along the ray: the first sample inside the capsule brackets the entry.
    double marched = -1;
    for (int i = 0; i < 100000; ++i) {
      const double s = i * 1e-4;
      if (pointSegmentDistance(o + s * d, c.a, c.b) <= c.radius) {
        marched = s;
        break;
      }
    }
    if (marched < 0) {
      EXPECT_LT(t, 0);
    } else {
      ++hits;
      ASSERT_GE(t, 0);
      EXPECT_NEAR(t, marched, 1.1e-4);
    }
  }
  EXPECT_GT(hits, 50);
}

TEST(Capsule, GroundTruthOccupancyMatchesPerVoxelTest) {
  const std::vector<Capsule> caps = {{{0.1, 0.2, 0.1}, {0.7, 0.6, 0.9}, 0.12}, {{0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}, 0.2}};
  const Box3 bounds{{0, 0, 0}, {1, 1, 1}};
  for (uint32_t n : {1u, 7u, 32u}) {
    const OccupancyGrid g = groundTruthOccupancy(caps, bounds, n);
    uint64_t count = 0;
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const Box3 v = g.voxel(x, y, z);
          bool expect = false;
          for (const auto& c : caps) expect |= segmentBoxDistance(c.a, c.b, v) <= c.radius;
          ASSERT_EQ(g.occupied(x, y, z), expect) << n << ": " << x << "," << y << "," << z;
          count += expect;
        }
    EXPECT_EQ(g.count(), count);
    EXPECT_GT(count, 0u);
  }
}

TEST(Capsule, ClassifyBox) {
  const std::vector<Capsule> caps = {{{0, 0, 0}, {1, 0, 0}, 0.5}};
  EXPECT_EQ(classifyBox({{0.4, -0.1, -0.1}, {0.6, 0.1, 0.1}}, caps), Coverage::Inside);
  EXPECT_EQ(classifyBox({{0.4, 0.4, -0.1}, {0.6, 0.6, 0.1}}, caps), Coverage::Partial);
  EXPECT_EQ(classifyBox({{0.4, 0.6, 0.6}, {0.6, 0.7, 0.7}}, caps), Coverage::Outside);
}

// ---------------------------------------------------------------- scene

TEST(Scene, DefaultSceneMatchesThePaper) {
  const Scene s = defaultScene();
  EXPECT_EQ(s.cameras.size(), 8u);
  EXPECT_EQ(s.cameras[0].width, 1920u);
  EXPECT_EQ(s.cameras[0].height, 1080u);
  EXPECT_GE(s.staticFaceCount(), 40u);
  EXPECT_LE(s.staticFaceCount(), 60u);
  EXPECT_EQ(s.people.size(), 1u);
  EXPECT_EQ(s.robot.dof(), 6u);
  // Every camera looks into the cell: its look-at point projects inside the image.
  for (const auto& c : s.cameras) {
    Eigen::Vector2d px;
    ASSERT_TRUE(c.project(Eigen::Vector3d(0, -0.2, 0.7), px));
    EXPECT_TRUE(c.inImage(px)) << c.name;
  }
  // The worker is outside at the start (background learning) and inside later.
  auto inside = [&](uint32_t f) {
    for (const auto& c : s.capsulesAt(f))
      if ((c.a.array() > s.cell.lo.array()).all() && (c.a.array() < s.cell.hi.array()).all()) return true;
    return false;
  };
  EXPECT_FALSE(inside(0));
  EXPECT_TRUE(inside(80));
}

void expectSceneError(const std::string& text, const std::string& fragment) {
  try {
    parseScene(nlohmann::json::parse(text), ".", "test.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.json"), std::string::npos) << e.what();
  }
}

TEST(Scene, RejectsBadDescriptions) {
  const std::string cams = R"("cameras": {"ring": {"count": 2, "width": 64, "height": 48}})";
  const std::string robot = R"("robot": {"trajectory": [{"t": 0, "q_deg": [0,0,90,0,90,0]}]})";
  expectSceneError("[]", "JSON object");
  expectSceneError("{" + cams + "}", "missing robot");
  expectSceneError("{" + robot + "}", "missing cameras");
  expectSceneError(R"({"robot": {"trajectory": [{"t": 0, "q_deg": [0,0]}]}, )" + cams + "}", "$.robot.trajectory[0].q_deg");
  expectSceneError(R"({"robot": {"trajectory": [{"t": 0, "q_deg": [0,0,900,0,0,0]}]}, )" + cams + "}", "limits");
  expectSceneError("{" + robot + ", " + cams + R"(, "floor": {"texture": "marble"}})", "unknown texture");
  expectSceneError("{" + robot + ", " + cams + R"(, "static_obstacles": [{"boxes": [{"min": [0,0,0], "max": [0,1,1]}]}]})",
                   "$.static_obstacles[0].boxes[0]");
  expectSceneError("{" + robot + ", " + cams + R"(, "static_obstacles": [{"obj": "/nonexistent.obj"}]})", "nonexistent.obj");
  expectSceneError("{" + robot + ", " + cams + R"(, "people": [{"path": [{"t": 1, "pos": [0,0]}, {"t": 0, "pos": [1,1]}]}]})",
                   "times must increase");
  expectSceneError("{" + robot + R"(, "cameras": {"ring": {"count": 2, "hfov_deg": 200}}})", "field of view");
  expectSceneError("{" + robot + ", " + cams + R"(, "lighting": {"lamp_off": [[2, 1]]}})", "$.lighting.lamp_off[0]");
  expectSceneError("{" + robot + ", " + cams + R"(, "lighting": {"lamp_off": [3]}})", "$.lighting.lamp_off[0]");
  expectSceneError("{" + robot + ", " + cams + R"(, "lighting": {"lamp_off": 3}})", "$.lighting.lamp_off");
  expectSceneError("{" + robot + ", " + cams + R"(, "walls": {"sway": 3}})", "$.walls.sway");
  expectSceneError("{" + robot + ", " + cams + R"(, "walls": {"sway": {"amplitude": -1}}})", "$.walls.sway.amplitude");
  expectSceneError("{" + robot + ", " + cams + R"(, "walls": {"sway": {"amplitude": 2}}})", "$.walls.sway.amplitude");
  expectSceneError("{" + robot + ", " + cams + R"(, "walls": {"sway": {"period_s": 0}}})", "$.walls.sway.period_s");
}

TEST(Textures, SwayMovesTheTextureAlongTheSurfacePeriodically) {
  const Sway sway{0.04f, 2.0f, 0.0f};
  const Eigen::Vector3f p(1.0f, 2.0f, 1.2f), wallNormal(0, -1, 0), floorNormal(0, 0, 1);
  for (double t : {0.0, 0.3, 0.5, 1.1, 1.5}) {
    const Eigen::Vector3f q = swayed(sway, p, wallNormal, t);
    EXPECT_NEAR(q.y(), p.y(), 1e-6);  // stays in the wall's plane
    EXPECT_NEAR(q.z(), p.z(), 1e-6);  // horizontal
    EXPECT_NEAR(q.x() - p.x(), 0.04 * std::sin(2 * M_PI * t / 2.0), 1e-5);
    EXPECT_NEAR((swayed(sway, p, wallNormal, t + 2.0) - q).norm(), 0, 1e-5);  // the period
    EXPECT_NEAR(swayed(sway, p, floorNormal, t).z(), p.z(), 1e-6);
  }
  EXPECT_EQ(swayed(Sway{}, p, wallNormal, 0.5), p);
  // A wavelength puts neighbouring stretches out of phase (a ripple, not a rigid shift).
  const Sway ripple{0.04f, 2.0f, 1.0f};
  const Eigen::Vector3f a = swayed(ripple, p, wallNormal, 0.0) - p;
  const Eigen::Vector3f b = swayed(ripple, p + Eigen::Vector3f(0.5f, 0, 0), wallNormal, 0.0) - p - Eigen::Vector3f(0.5f, 0, 0);
  EXPECT_NEAR((a + b).norm(), 0, 1e-5);
  // Foliage is a high-contrast texture: its albedo spans more than a factor of three.
  SurfaceStyle leaves{{0.5f, 0.6f, 0.4f}, Texture::Foliage, 0.1f, {}};
  float lo = 1e9f, hi = 0;
  for (int i = 0; i < 400; ++i) {
    const float g = albedo(leaves, Eigen::Vector3f(0.013f * float(i), 0, 0.7f), wallNormal, 5).y();
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_GT(hi, 3 * lo);
}

TEST(Scene, ObstaclesFromObj) {
  test::TempDir dir;
  {
    std::ofstream obj(dir.path() / "wedge.obj");
    obj << "# a wedge\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream bad(dir.path() / "bad.obj");
    bad << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  }
  const std::string base = R"({"robot": {"trajectory": [{"t": 0, "q_deg": [0,0,90,0,90,0]}]},
    "cameras": {"ring": {"count": 1, "width": 32, "height": 24}}, "static_obstacles": [{"obj": ")";
  const Scene s = parseScene(nlohmann::json::parse(base + "wedge.obj\"}]}"), dir.path().string(), "t.json");
  ASSERT_EQ(s.statics.size(), 1u);
  EXPECT_EQ(s.statics[0].mesh.faces.size(), 4u);
  try {
    parseScene(nlohmann::json::parse(base + "bad.obj\"}]}"), dir.path().string(), "t.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.obj:3"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- rendering

class Render : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(defaultScene());
    scene_->setImageSize(192, 108);
    renderer_ = new WorkcellRenderer(*scene_, 2);
    renderer_->setFrame(kFrame);
    for (uint32_t c = 0; c < scene_->cameras.size(); ++c) images_.push_back(renderer_->render(c));
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete scene_;
    images_.clear();
  }
  static constexpr uint32_t kFrame = 80;  // the worker reaches over the table
  static Scene* scene_;
  static WorkcellRenderer* renderer_;
  static std::vector<CameraImage> images_;
};
Scene* Render::scene_ = nullptr;
WorkcellRenderer* Render::renderer_ = nullptr;
std::vector<CameraImage> Render::images_;

TEST_F(Render, EverySilhouettePixelRayHitsAPerson) {
  const auto caps = scene_->capsulesAt(kFrame);
  uint64_t pixels = 0;
  for (uint32_t c = 0; c < scene_->cameras.size(); ++c) {
    const Camera& cam = scene_->cameras[c];
    for (uint32_t y = 0; y < cam.height; ++y)
      for (uint32_t x = 0; x < cam.width; ++x) {
        if (!images_[c].person[size_t(y) * cam.width + x]) continue;
        ++pixels;
        const Eigen::Vector3d d = cam.rayDirection(x, y);
        bool hit = false;
        for (const auto& cap : caps) hit |= intersectCapsule(cap, cam.center(), d, 0, 100) >= 0;
        ASSERT_TRUE(hit) << cam.name << " pixel " << x << "," << y;
      }
  }
  EXPECT_GT(pixels, 500u);  // the worker is in view of the rig
}

TEST_F(Render, OccupiedVoxelsProjectIntoEverySilhouetteThatSeesThem) {
  const auto caps = scene_->capsulesAt(kFrame);
  const OccupancyGrid g = groundTruthOccupancy(caps, scene_->cell, 64);
  ASSERT_GT(g.count(), 100u);
  uint64_t checks = 0, occludedSkips = 0;
  for (uint32_t z = 0; z < g.n; ++z)
    for (uint32_t y = 0; y < g.n; ++y)
      for (uint32_t x = 0; x < g.n; ++x) {
        if (!g.occupied(x, y, z)) continue;
        const Box3 v = g.voxel(x, y, z);
        const Eigen::Vector3d p = 0.5 * (v.lo + v.hi);
        for (uint32_t c = 0; c < scene_->cameras.size(); ++c) {
          const Camera& cam = scene_->cameras[c];
          Eigen::Vector2d px;
          if (!cam.project(p, px) || !cam.inImage(px)) continue;
          // The pixel centre's ray passes within this distance of p; only points that deep
          // inside a capsule are sure to be seen through their pixel's centre.
          const double margin = cam.toCamera(p).z() * 0.75 / cam.fx;
          bool deep = false;
          for (const auto& cap : caps) deep |= pointSegmentDistance(p, cap.a, cap.b) <= cap.radius - margin;
          if (!deep) continue;
          const size_t i = size_t(std::lround(px.y())) * cam.width + size_t(std::lround(px.x()));
          if (images_[c].robot[i] || images_[c].statics[i]) {
            ++occludedSkips;  // robot or static obstacle on the ray: this camera abstains
            continue;
          }
          ++checks;
          ASSERT_EQ(images_[c].person[i], 255) << cam.name << " voxel " << x << "," << y << "," << z;
        }
      }
  EXPECT_GT(checks, 200u);
  EXPECT_GT(occludedSkips, 0u);  // the table hides the worker's legs from some cameras
}

TEST_F(Render, MasksAndDepthAreConsistent) {
  for (const auto& img : images_) {
    uint64_t robot = 0, statics = 0;
    for (size_t i = 0; i < img.person.size(); ++i) {
      robot += img.robot[i] != 0;
      statics += img.statics[i] != 0;
      EXPECT_GT(img.depthMm[i], 0u);  // the surroundings close every ray
    }
    EXPECT_GT(robot, 0u);
    EXPECT_GT(statics, 0u);
  }
}

TEST_F(Render, DepthOfAFlatFloorSeenFromAbove) {
  // Straight down from 2 m onto an empty stretch of floor: every pixel is 2000 mm deep.
  const Camera cam = Camera::lookAt({-1.6, 1.6, 2.0}, {-1.6, 1.6, 0.0}, {0, 1, 0}, 40, 30, 20);
  const auto depth = renderer_->renderDepth(cam);
  for (uint16_t d : depth) ASSERT_NEAR(d, 2000, 1);
}

TEST_F(Render, DeterministicWhateverTheThreadCount) {
  WorkcellRenderer one(*scene_, 1);
  one.setFrame(kFrame);
  for (uint32_t c : {0u, 5u}) {
    const CameraImage a = one.render(c);
    EXPECT_EQ(a.rgb.rgb, images_[c].rgb.rgb);
    EXPECT_EQ(a.person, images_[c].person);
    EXPECT_EQ(a.depthMm, images_[c].depthMm);
  }
  // Noise and drift do change from frame to frame.
  one.setFrame(kFrame + 1);
  EXPECT_NE(one.render(0).rgb.rgb, images_[0].rgb.rgb);
}

TEST_F(Render, LampSwitchedOffLeavesAmbientLightAndTheSameGeometry) {
  Scene dark = *scene_;
  dark.light.offIntervals = {{scene_->time(kFrame) - 0.5, scene_->time(kFrame) + 0.5}};
  ASSERT_FALSE(dark.light.lampOn(scene_->time(kFrame)));
  ASSERT_TRUE(dark.light.lampOn(scene_->time(kFrame) + 0.5));  // [from, to)
  WorkcellRenderer r(dark, 2);
  r.setFrame(kFrame);
  const CameraImage off = r.render(0);
  const CameraImage& on = images_[0];
  EXPECT_EQ(off.person, on.person);
  EXPECT_EQ(off.depthMm, on.depthMm);
  // Every pixel is at most as bright as with the lamp on (up to the sensor's noise), and the
  // lamp-lit ones, most of the view, lose much of their light.
  size_t darker = 0;
  const size_t n = off.rgb.rgb.size();
  for (size_t i = 0; i < n; ++i) {
    EXPECT_LE(int(off.rgb.rgb[i]), int(on.rgb.rgb[i]) + 12) << "byte " << i;
    if (int(off.rgb.rgb[i]) * 2 < int(on.rgb.rgb[i])) ++darker;
  }
  EXPECT_GT(darker, n / 4);
}

TEST_F(Render, SwayingWallsMoveTheirTextureNotTheirGeometry) {
  Scene still = *scene_, swaying = *scene_;
  still.walls.texture = swaying.walls.texture = Texture::Foliage;
  still.walls.scale = swaying.walls.scale = 0.1f;
  swaying.walls.sway = Sway{0.05f, 2.0f, 0.8f};
  WorkcellRenderer a(still, 2), b(swaying, 2);
  a.setFrame(kFrame);
  b.setFrame(kFrame);
  const CameraImage ia = a.render(0), ib = b.render(0);
  EXPECT_EQ(ia.person, ib.person);
  EXPECT_EQ(ia.depthMm, ib.depthMm);
  EXPECT_EQ(ia.statics, ib.statics);
  size_t moved = 0;
  for (size_t i = 0; i < ia.rgb.rgb.size(); ++i) moved += std::abs(int(ia.rgb.rgb[i]) - int(ib.rgb.rgb[i])) > 30;
  EXPECT_GT(moved, ia.rgb.rgb.size() / 50);
}

// ---------------------------------------------------------------- dataset output

std::vector<char> fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SynthDataset, WritesAValidDatasetDeterministically) {
  test::TempDir dir;
  Scene s = defaultScene();
  s.frames = 3;
  s.setImageSize(48, 27);
  const nlohmann::json original = nlohmann::json::parse(defaultSceneJson());
  for (const char* sub : {"a", "b"}) {
    SynthOptions opt;
    opt.outDir = (dir.path() / sub).string();
    opt.threads = sub[0] == 'a' ? 1 : 2;
    const SynthStats st = writeDataset(s, original, opt);
    EXPECT_EQ(st.frames, 3u);
    EXPECT_GT(st.rays, 48u * 27 * 8 * 3);
  }
  const Dataset ds = openDataset((dir.path() / "a").string());
  EXPECT_EQ(ds.cameras.size(), 8u);
  EXPECT_EQ(ds.frameCount, 3u);
  EXPECT_TRUE(ds.hasGroundTruth);
  ASSERT_EQ(ds.joints.size(), 3u);
  EXPECT_EQ(ds.joints[2].q.size(), 6u);
  // Same seed, same bytes, whatever the thread count.
  size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), dir.path() / "a");
    ASSERT_EQ(fileBytes(e.path()), fileBytes(dir.path() / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 8u * 3 * 5);
  // The dataset's scene.json reloads on its own and gives the same cameras.
  const Scene back = parseScene(ds.scene, ds.dir, "scene.json");
  ASSERT_EQ(back.cameras.size(), s.cameras.size());
  EXPECT_EQ(back.cameras[3].R, s.cameras[3].R);
  EXPECT_EQ(back.staticFaceCount(), s.staticFaceCount());
}

TEST(SynthDataset, DepthSweepLooksAtTheObstacles) {
  Scene s = defaultScene();
  WorkcellRenderer r(s, 2);
  const auto path = depthSweepPath(s, 6);
  ASSERT_EQ(path.size(), 6u);
  for (const auto& cam : path) {
    const auto depth = r.renderDepth(cam);
    uint64_t valid = 0;
    for (uint16_t d : depth) valid += d > 0 && d < 6000;
    EXPECT_GT(valid, depth.size() * 9 / 10) << cam.name;
  }
}

}  // namespace
}  // namespace hg

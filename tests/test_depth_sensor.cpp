// The hand-held depth sensor of the offline capture: its noise and tracking-error models against
// their stated figures, and the sweep and TUM RGB-D readers on folders written here.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "host/synth/depth_sensor_model.h"
#include "host/capture/sweep_reader.h"
#include "host/synth/synth_writer.h"
#include "test_support.h"

namespace hg {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

// A camera at the world origin looking along +z (58 degrees wide, like the sweep's).
Camera frontCamera(uint32_t w, uint32_t h) {
  Camera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.5 * w / std::tan(29 * kDeg);
  c.cx = 0.5 * (w - 1.0);
  c.cy = 0.5 * (h - 1.0);
  return c;
}

Eigen::Vector3d ray(const Camera& c, int x, int y) { return {(x - c.cx) / c.fx, (y - c.cy) / c.fy, 1.0}; }

// The plane n . p = d seen by c: depth along z, 0 where it is behind, parallel or beyond `range`.
std::vector<float> planeDepth(const Camera& c, const Eigen::Vector3d& n, double d, double range = 8) {
  std::vector<float> z(size_t(c.width) * c.height, 0);
  for (uint32_t y = 0; y < c.height; ++y)
    for (uint32_t x = 0; x < c.width; ++x) {
      const double v = d / n.dot(ray(c, x, y));
      if (v > 0 && v < range) z[size_t(y) * c.width + x] = float(v);
    }
  return z;
}

TEST(DepthNoise, FlatWallAtTwoMetres) {
  const Camera cam = frontCamera(320, 240);
  const std::vector<float> clean(size_t(320) * 240, 2.0f);
  const auto noisy = applyDepthNoise(cam, clean, DepthNoiseModel{}, 7);
  ASSERT_EQ(noisy.size(), clean.size());
  double sum = 0, sum2 = 0;
  size_t valid = 0;
  for (float z : noisy) {
    if (z == 0) continue;
    ++valid;
    sum += z - 2.0;
    sum2 += (z - 2.0) * (z - 2.0);
    EXPECT_NEAR(z * 1000.0, std::round(z * 1000.0), 1e-3) << "not quantised to 1 mm: " << z;
  }
  const double missing = 1.0 - double(valid) / clean.size();
  EXPECT_NEAR(missing, 0.02, 0.005);  // random drop only: no edges, no grazing angles
  const double mean = sum / valid, sigma = std::sqrt(sum2 / valid - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.0005);
  EXPECT_NEAR(sigma, 0.0015 * 4, 0.2 * 0.006);  // k z^2 at 2 m
}

TEST(DepthNoise, DepthStepLosesItsEdgeAndGrowsFlyingPixels) {
  const uint32_t w = 160, h = 120;
  const Camera cam = frontCamera(w, h);
  std::vector<float> clean(size_t(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) clean[size_t(y) * w + x] = x < w / 2 ? 1.0f : 2.0f;
  const auto noisy = applyDepthNoise(cam, clean, DepthNoiseModel{}, 3);
  size_t flying = 0, farValid = 0, far = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const float z = noisy[size_t(y) * w + x];
      // The jump lies between columns 79 and 80: within 2 px of it, columns 78..81, nothing.
      if (x >= w / 2 - 2 && x <= w / 2 + 1) {
        EXPECT_EQ(z, 0.0f) << x << "," << y;
      }
      if (z > 1.1f && z < 1.9f) {
        ++flying;
        EXPECT_TRUE(x == w / 2 - 3 || x == w / 2 + 2) << "flying pixel away from the band's rim at " << x;
      }
      if (x < w / 2 - 10 || x > w / 2 + 10) ++far, farValid += z > 0;
    }
  EXPECT_GT(flying, 20u);  // ~30 % of the 240 rim pixels, 80 % of those clearly between
  EXPECT_GT(double(farValid) / far, 0.95);

  DepthNoiseModel noFlying;
  noFlying.flyingPixels = false;
  for (float z : applyDepthNoise(cam, clean, noFlying, 3)) EXPECT_FALSE(z > 1.1f && z < 1.9f);
}

TEST(DepthNoise, GrazingIncidenceIsMissing) {
  const Camera cam = frontCamera(320, 240);
  // A wall turned 60 degrees about the image's vertical: incidence from ~30 to past 85 degrees.
  const Eigen::Vector3d n(std::sin(60 * kDeg), 0, std::cos(60 * kDeg));
  const auto clean = planeDepth(cam, n, 2 * n.z());
  DepthNoiseModel incidenceOnly = DepthNoiseModel::perfect();
  incidenceOnly.maxIncidenceDeg = 75;
  const auto onlyIncidence = applyDepthNoise(cam, clean, incidenceOnly, 1);
  const auto defaults = applyDepthNoise(cam, clean, DepthNoiseModel{}, 1);
  size_t steep = 0, shallow = 0, shallowKept = 0;
  for (uint32_t y = 2; y + 2 < cam.height; ++y)
    for (uint32_t x = 3; x + 3 < cam.width; ++x) {
      bool inside = true;  // keep off the far end, where the range cut makes a depth edge
      for (int dx = -3; dx <= 3; ++dx) inside &= clean[size_t(y) * cam.width + x + dx] > 0;
      if (!inside) continue;
      const size_t p = size_t(y) * cam.width + x;
      const Eigen::Vector3d r = ray(cam, x, y);
      const double incidence = std::acos(std::abs(n.dot(r)) / r.norm()) / kDeg;
      if (incidence > 76) {
        ++steep;
        EXPECT_EQ(onlyIncidence[p], 0.0f) << x << "," << y << " at " << incidence << " degrees";
        EXPECT_EQ(defaults[p], 0.0f) << x << "," << y << " at " << incidence << " degrees";
      } else if (incidence < 74) {
        ++shallow;
        EXPECT_EQ(onlyIncidence[p], clean[p]) << x << "," << y << " at " << incidence << " degrees";
        shallowKept += defaults[p] > 0;
      }
    }
  EXPECT_GT(steep, 1000u);
  EXPECT_GT(shallow, 10000u);
  EXPECT_GT(double(shallowKept) / shallow, 0.95);
}

TEST(DepthNoise, PerfectIsTheIdentityAndSeedsRepeat) {
  const Camera cam = frontCamera(160, 120);
  const Eigen::Vector3d n = Eigen::Vector3d(0.6, -0.3, 0.75).normalized();
  auto clean = planeDepth(cam, n, 1.5 * n.z());
  for (size_t i = 0; i < clean.size(); i += 7) clean[i] *= 0.5f;  // edges everywhere
  EXPECT_EQ(applyDepthNoise(cam, clean, DepthNoiseModel::perfect(), 99), clean);
  const auto a = applyDepthNoise(cam, clean, DepthNoiseModel{}, 5);
  EXPECT_EQ(a, applyDepthNoise(cam, clean, DepthNoiseModel{}, 5));
  EXPECT_NE(a, applyDepthNoise(cam, clean, DepthNoiseModel{}, 6));
  EXPECT_THROW(applyDepthNoise(cam, std::vector<float>(10, 1.0f), DepthNoiseModel{}, 5), InputError);
}

// 100 poses along a straight 10 m walk, looking ahead.
std::vector<Camera> straightWalk() {
  std::vector<Camera> path;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d eye(10.0 * i / 99, 0, 1.4);
    path.push_back(Camera::lookAt(eye, eye + Eigen::Vector3d(1, 0, -0.2), {0, 0, 1}, 64, 48, 58));
  }
  return path;
}

// World-side attitude error of a reported pose: reported camera-to-world times the true one's inverse.
Eigen::Matrix3d attitudeError(const Camera& reported, const Camera& truth) {
  return reported.R.transpose() * truth.R;
}

TEST(TrackingError, DriftGrowsWithDistanceMostlyInYaw) {
  const auto path = straightWalk();
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const auto tracked = applyTrackingError(path, TrackingErrorModel{}, seed);
    ASSERT_EQ(tracked.size(), path.size());
    const double end = (tracked[99].center() - path[99].center()).norm();
    const double mid = (tracked[49].center() - path[49].center()).norm();
    EXPECT_GT(end, 0.03) << seed;
    EXPECT_LT(end, 0.20) << seed;
    EXPECT_NEAR(mid / end, 0.5, 0.15) << "not growing linearly, seed " << seed;
    const Eigen::Matrix3d e = attitudeError(tracked[99], path[99]);
    const double yaw = std::atan2(e(1, 0), e(0, 0)) / kDeg;
    const double tilt = std::acos(std::clamp((e * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)) / kDeg;
    EXPECT_GT(std::abs(yaw), 2.5) << seed;
    EXPECT_LT(std::abs(yaw), 7.5) << seed;
    EXPECT_LT(tilt, 1.5) << seed;
    EXPECT_EQ(tracked[0].width, path[0].width);
    EXPECT_EQ(tracked[0].fx, path[0].fx);
  }
  EXPECT_EQ(applyTrackingError(path, TrackingErrorModel{}, 4)[70].t, applyTrackingError(path, TrackingErrorModel{}, 4)[70].t);
}

TEST(TrackingError, PerfectAndJitterOnly) {
  const auto path = straightWalk();
  const auto same = applyTrackingError(path, TrackingErrorModel::perfect(), 1);
  for (size_t i = 0; i < path.size(); ++i) {
    EXPECT_EQ(same[i].R, path[i].R);
    EXPECT_EQ(same[i].t, path[i].t);
  }
  TrackingErrorModel jitter = TrackingErrorModel::perfect();
  jitter.jitter = 0.002;
  jitter.jitterDeg = 0.1;
  const auto tracked = applyTrackingError(path, jitter, 11);
  double sum2 = 0, diff2 = 0, angle2 = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector3d e = tracked[i].center() - path[i].center();
    sum2 += e.squaredNorm();
    if (i > 0) diff2 += (e - (tracked[i - 1].center() - path[i - 1].center())).squaredNorm();
    const double a = Eigen::AngleAxisd(attitudeError(tracked[i], path[i])).angle() / kDeg;
    angle2 += a * a;
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3 * 100)), 0.002, 0.0004);                   // per axis, per frame
  EXPECT_NEAR(std::sqrt(diff2 / (3 * 99)), 0.002 * std::sqrt(2.0), 0.0006);  // frame to frame
  EXPECT_NEAR(std::sqrt(angle2 / 100), 0.1 * std::sqrt(3.0), 0.04);
}

TEST(TrackingError, TrackerFrameIsGravityAlignedAtTheFirstPose) {
  const Camera first = Camera::lookAt({1, 2, 1.5}, {2, 3, 0.5}, {0, 0, 1}, 64, 48, 58);
  const Eigen::Isometry3d t = trackerFrame(first);
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(1, 2, 1.5), 1e-12));
  EXPECT_TRUE(t.linear().col(2).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(t.linear().col(0).isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-12));
  const Camera local = expressInFrame(first, t);
  EXPECT_LT(local.center().norm(), 1e-12);
  const Eigen::Vector3d view = local.R.row(2).transpose();  // in tracker coordinates
  EXPECT_NEAR(view.y(), 0, 1e-12);
  EXPECT_GT(view.x(), 0);
  EXPECT_LT(view.z(), 0);  // still looking down
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

void writeDepthPng(const fs::path& p, int w, int h, uint16_t value) {
  cv::Mat m(h, w, CV_16UC1, cv::Scalar(value));
  m.at<uint16_t>(0, 0) = 0;
  ASSERT_TRUE(cv::imwrite(p.string(), m));
}

class TumSequence : public testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir.path() / "depth");
    writeDepthPng(dir.path() / "depth/1.000000.png", 8, 6, 5000);
    writeDepthPng(dir.path() / "depth/1.100000.png", 8, 6, 10000);
    writeDepthPng(dir.path() / "depth/5.000000.png", 8, 6, 2500);
    const std::string q90 = "0 0 0.70710678118654757 0.70710678118654757";
    writeText(dir.path() / "groundtruth.txt",
              "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
              "0.95 0 0 0 0 0 0 1\n1.05 1 0 0 " + q90 + "\n1.15 1 1 0 " + q90 + "\n");
    // rgb first, then depth first: both orders occur.
    writeText(dir.path() / "associations.txt",
              "1.000000 rgb/1.000000.png 1.000000 depth/1.000000.png\n"
              "1.100000 depth/1.100000.png 1.100010 rgb/1.100010.png\n"
              "5.000000 rgb/5.000000.png 5.000000 depth/5.000000.png\n");
    small = frontCamera(8, 6);
  }
  void checkTwoFrames(const DepthSweep& s) {
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s.skipped, 1u);  // t = 5 lies past the ground truth
    EXPECT_TRUE(s.worldFrame);
    EXPECT_TRUE(s.truth.empty());
    EXPECT_DOUBLE_EQ(s.depthScale, 1.0 / 5000);
    // Halfway between the first two samples: half a metre along x, turned 45 degrees about z.
    EXPECT_TRUE(s.cameras[0].center().isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-9));
    const Eigen::Matrix3d r45 = Eigen::AngleAxisd(45 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_TRUE(s.cameras[0].R.isApprox(r45.transpose(), 1e-9));
    EXPECT_TRUE(s.cameras[1].center().isApprox(Eigen::Vector3d(1, 0.5, 0), 1e-9));
    // Turned 90 degrees about world z, the image's x axis points along world y.
    EXPECT_TRUE(s.cameras[1].toCamera(Eigen::Vector3d(1, 1.5, 0)).isApprox(Eigen::Vector3d::UnitX(), 1e-9));
    EXPECT_EQ(s.cameras[0].width, 8u);
    const auto d0 = s.depth(0), d1 = s.depth(1);
    ASSERT_EQ(d0.size(), 48u);
    EXPECT_EQ(d0[0], 0.0f);
    EXPECT_FLOAT_EQ(d0[1], 1.0f);
    EXPECT_FLOAT_EQ(d1[47], 2.0f);
  }
  test::TempDir dir;
  Camera small;
};

TEST_F(TumSequence, InterpolatesPosesAndScalesDepth) {
  checkTwoFrames(readTumSequence(dir.path().string(), &small));
  // TUM's default intrinsics are 640x480, which these images are not.
  const DepthSweep byDefault = readTumSequence(dir.path().string());
  EXPECT_EQ(byDefault.cameras[0].fx, 525.0);
  try {
    byDefault.depth(0);
    FAIL() << "an 8x6 image passed as 640x480";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1.000000.png"), std::string::npos) << e.what();
  }
}

TEST_F(TumSequence, FallsBackToTheDepthList) {
  fs::remove(dir.path() / "associations.txt");
  writeText(dir.path() / "depth.txt",
            "# depth maps\n1.000000 depth/1.000000.png\n1.100000 depth/1.100000.png\n5.000000 depth/5.000000.png\n");
  checkTwoFrames(readTumSequence(dir.path().string(), &small));
}

TEST_F(TumSequence, ErrorsNameTheFileAndLine) {
  auto message = [&](const std::string& d) {
    try {
      readTumSequence(d, &small);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::ofstream(dir.path() / "groundtruth.txt", std::ios::app) << "1.25 1 1 0 0 0 0.7\n";
  EXPECT_NE(message(dir.path().string()).find("groundtruth.txt:6"), std::string::npos) << message(dir.path().string());
  writeText(dir.path() / "groundtruth.txt", "10 0 0 0 0 0 0 1\n");
  EXPECT_NE(message(dir.path().string()).find("none of the 3"), std::string::npos) << message(dir.path().string());
  const std::string missing = (dir.path() / "no-such-sequence").string();
  EXPECT_NE(message(missing).find(missing), std::string::npos) << message(missing);
  fs::remove(dir.path() / "depth/1.100000.png");
  writeText(dir.path() / "groundtruth.txt", "0.95 0 0 0 0 0 0 1\n");
  EXPECT_NE(message(dir.path().string()).find("associations.txt:2"), std::string::npos) << message(dir.path().string());
}

TEST(SweepFolder, RoundTripsTheWritersSweep) {
  test::TempDir dir;
  const Scene scene = defaultScene();
  WorkcellRenderer renderer(scene, 2);
  renderer.setFrame(0);
  const auto path = depthSweepPath(scene, 3, 64, 48);
  SynthOptions opt;
  SweepOptions noisy;
  noisy.seed = 5;
  writeDepthSweep(renderer, path, dir.path().string(), opt, noisy);

  const DepthSweep s = readSweepFolder(dir.path().string());  // the dataset folder holding sweep/
  ASSERT_EQ(s.size(), 3u);
  ASSERT_EQ(s.truth.size(), 3u);
  EXPECT_FALSE(s.worldFrame);
  EXPECT_DOUBLE_EQ(s.depthScale, 0.001);
  ASSERT_TRUE(s.trackerToWorld.has_value());
  EXPECT_TRUE(s.trackerToWorld->matrix().isApprox(trackerFrame(path[0]).matrix(), 1e-12));
  EXPECT_LT(s.cameras[0].center().norm(), 0.015);  // the tracker starts at its origin, up to jitter
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(s.truth[i].R.isApprox(path[i].R, 1e-12));
    EXPECT_TRUE(s.truth[i].t.isApprox(path[i].t, 1e-12));
    const Camera world = expressInFrame(s.cameras[i], s.trackerToWorld->inverse());
    EXPECT_LT((world.center() - path[i].center()).norm(), 0.1) << i;
    EXPECT_GT(Eigen::Quaterniond(world.R).angularDistance(Eigen::Quaterniond(path[i].R)), 0.0) << i;
    EXPECT_LT(Eigen::Quaterniond(world.R).angularDistance(Eigen::Quaterniond(path[i].R)), 5 * kDeg) << i;
    const auto d = s.depth(i);
    ASSERT_EQ(d.size(), 64u * 48);
    size_t valid = 0;
    for (float z : d) valid += z > 0.2f && z < 8.0f;
    EXPECT_GT(valid, d.size() / 4) << i;
  }

  // The reference run, in the world frame, replaces it whole.
  SweepOptions perfect = SweepOptions::perfect();
  perfect.worldFrame = true;
  writeDepthSweep(renderer, path, dir.path().string(), opt, perfect);
  const DepthSweep p = readSweepFolder((dir.path() / "sweep").string());
  ASSERT_EQ(p.size(), 3u);
  EXPECT_TRUE(p.worldFrame);
  ASSERT_TRUE(p.trackerToWorld.has_value());
  EXPECT_TRUE(p.trackerToWorld->matrix().isIdentity(0));
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(p.cameras[i].R.isApprox(path[i].R, 1e-12));
    EXPECT_TRUE(p.cameras[i].t.isApprox(path[i].t, 1e-12));
    const auto mm = renderer.renderDepth(path[i]);
    EXPECT_EQ(p.depth(i), depthToMetres(mm.data(), mm.size(), 0.001)) << i;
  }

  // The older layout: cameras/ and depth/ only, world poses.
  fs::remove(dir.path() / "sweep/sweep.json");
  fs::remove_all(dir.path() / "sweep/truth");
  const DepthSweep old = readSweepFolder((dir.path() / "sweep").string());
  EXPECT_TRUE(old.worldFrame);
  EXPECT_FALSE(old.trackerToWorld.has_value());
  EXPECT_TRUE(old.truth.empty());
  EXPECT_EQ(old.size(), 3u);
}

TEST(SweepFolder, BadInputIsNamed) {
  test::TempDir dir;
  const Scene scene = defaultScene();
  WorkcellRenderer renderer(scene, 2);
  writeDepthSweep(renderer, depthSweepPath(scene, 3, 32, 24), dir.path().string(), SynthOptions{},
                  SweepOptions::perfect());
  const fs::path sweep = dir.path() / "sweep";
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const DepthSweep s = readSweepFolder(sweep.string());
  ASSERT_TRUE(cv::imwrite((sweep / "depth/000001.png").string(), cv::Mat(24, 32, CV_8UC1, cv::Scalar(9))));
  EXPECT_NE(message([&] { s.depth(1); }).find("000001.png: 8-bit"), std::string::npos) << message([&] { s.depth(1); });
  ASSERT_TRUE(cv::imwrite((sweep / "depth/000001.png").string(), cv::Mat(20, 32, CV_16UC1, cv::Scalar(9))));
  EXPECT_NE(message([&] { s.depth(1); }).find("32x20, expected 32x24"), std::string::npos) << message([&] { s.depth(1); });
  fs::remove(sweep / "depth/000001.png");
  EXPECT_NE(message([&] { s.depth(1); }).find("000001.png: missing"), std::string::npos);
  EXPECT_NE(message([&] { readSweepFolder(sweep.string()); }).find("states 3 frames"), std::string::npos);
  fs::remove(sweep / "cameras/000002.yml");
  EXPECT_NE(message([&] { readSweepFolder(sweep.string()); }).find("cameras/000002.yml"), std::string::npos);
  EXPECT_NE(message([&] { readSweepFolder((dir.path() / "nothing").string()); }).find("no such folder"),
            std::string::npos);
}

}  // namespace
}  // namespace hg

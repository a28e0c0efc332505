// The pinhole camera model against hand-computed projections, and its OpenCV YAML files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/camera.h"
#include "engine/error.h"
#include "host/io/camera_yaml.h"
#include "tests/test_support.h"

namespace hg {
namespace {

// Installed by scripts/install-deps.sh (opencv-doc): a real calibration users already know.
const char* const kOpenCvSample = "/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml";
// Its distortion: strong enough (k1 = -0.27, k3 = 0.24) to test the iterative inverse.
const std::array<double, 5> kSampleDist = {-2.6637260909660682e-01, -3.8588898922304653e-02,
                                           1.7831947042852964e-03, -2.8122100441115472e-04,
                                           2.3839153080878486e-01};

Camera simpleCamera() {
  Camera cam;
  cam.width = 100;
  cam.height = 80;
  cam.fx = cam.fy = 100;
  cam.cx = 50;
  cam.cy = 40;
  return cam;
}

Camera sampleCamera() {
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = cam.fy = 535.91573396163199;
  cam.cx = 342.28315473308373;
  cam.cy = 235.57082909788173;
  cam.dist = kSampleDist;
  cam.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  cam.t = {0.1, -0.2, 1.5};
  return cam;
}

TEST(Camera, ProjectsAtTheOrigin) {
  const Camera cam = simpleCamera();
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project({0.1, 0.2, 1}, px));
  EXPECT_NEAR(px.x(), 60, 1e-12);
  EXPECT_NEAR(px.y(), 60, 1e-12);
  px = {-7, -7};
  EXPECT_FALSE(cam.project({0.1, 0.2, -1}, px));
  EXPECT_EQ(px, Eigen::Vector2d(-7, -7));
}

TEST(Camera, ProjectsWithRotationAndTranslation) {
  Camera cam = simpleCamera();
  // 90 degrees about z: world x becomes camera y, world y becomes camera -x.
  cam.R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  cam.t = {0, 0, 2};
  // Camera coordinates (0.1, 0.2, 2): u = 100 * 0.05 + 50, v = 100 * 0.1 + 40.
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project({0.2, -0.1, 0}, px));
  EXPECT_NEAR(px.x(), 55, 1e-12);
  EXPECT_NEAR(px.y(), 50, 1e-12);
  EXPECT_TRUE(cam.center().isApprox(Eigen::Vector3d(0, 0, -2)));
}

void expectRayRoundTrip(const Camera& cam) {
  for (double v = 0; v < cam.height; v += 47.5)
    for (double u = 0; u < cam.width; u += 63.5) {
      const Eigen::Vector3d world = cam.center() + 2.5 * cam.rayDirection(u, v);
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.project(world, px)) << u << ", " << v;
      EXPECT_NEAR(px.x(), u, 1e-6) << u << ", " << v;
      EXPECT_NEAR(px.y(), v, 1e-6) << u << ", " << v;
    }
}

TEST(Camera, RayDirectionInvertsProjection) {
  Camera cam = sampleCamera();
  cam.dist = {};
  expectRayRoundTrip(cam);
}

TEST(Camera, RayDirectionInvertsProjectionWithDistortion) { expectRayRoundTrip(sampleCamera()); }

TEST(Camera, UndistortInvertsDistort) {
  const Camera cam = sampleCamera();
  for (double y = -0.45; y <= 0.45; y += 0.15)
    for (double x = -0.6; x <= 0.6; x += 0.15) {
      const Eigen::Vector2d xn(x, y);
      EXPECT_LT((cam.undistort(cam.distort(xn)) - xn).norm(), 1e-10) << x << ", " << y;
    }
}

TEST(Camera, LookAtPutsTheTargetAtThePrincipalPoint) {
  const Eigen::Vector3d target(0.2, -0.1, 0.8);
  const Camera cam = Camera::lookAt({2, 1.5, 2.2}, target, {0, 0, 1}, 640, 480, 70);
  Eigen::Vector2d px, above;
  ASSERT_TRUE(cam.project(target, px));
  EXPECT_NEAR(px.x(), 319.5, 1e-9);
  EXPECT_NEAR(px.y(), 239.5, 1e-9);
  // World up is image up (smaller v), and right of the view direction is image right.
  ASSERT_TRUE(cam.project(target + Eigen::Vector3d(0, 0, 0.1), above));
  EXPECT_LT(above.y(), px.y() - 1);
  const Eigen::Vector3d right =
      (target - cam.center()).cross(Eigen::Vector3d(0, 0, 1)).normalized();
  Eigen::Vector2d toTheRight;
  ASSERT_TRUE(cam.project(target + 0.1 * right, toTheRight));
  EXPECT_GT(toTheRight.x(), px.x() + 1);
  EXPECT_NEAR(cam.R.determinant(), 1, 1e-12);
}

TEST(Camera, ResizedKeepsRelativePositions) {
  Camera cam = Camera::lookAt({2, 1.5, 2.2}, {0, 0, 0.8}, {0, 0, 1}, 640, 480, 70);
  cam.dist = kSampleDist;
  const Camera half = cam.resized(320, 240);
  const Eigen::Vector3d point(0.3, 0.2, 1.1);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(cam.project(point, a));
  ASSERT_TRUE(half.project(point, b));
  // The image spans [-0.5, size - 0.5] in pixel coordinates.
  EXPECT_NEAR((a.x() + 0.5) / 640, (b.x() + 0.5) / 320, 1e-12);
  EXPECT_NEAR((a.y() + 0.5) / 480, (b.y() + 0.5) / 240, 1e-12);
}

class CameraYaml : public testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& body) {
    const std::string path = (tmp_.path() / name).string();
    std::ofstream(path) << body;
    return path;
  }
  std::string path(const std::string& name) const { return (tmp_.path() / name).string(); }
  void expectError(const std::string& file, const std::string& needle) {
    try {
      readCameraYaml(file);
      ADD_FAILURE() << "no InputError for " << file;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  }

 private:
  test::TempDir tmp_;
};

std::string matrix(const char* key, int rows, int cols, const char* data) {
  return std::string(key) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]\n";
}

const std::string kHeader = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
const std::string kIntrinsics =
    kHeader + matrix("camera_matrix", 3, 3, "500, 0, 320, 0, 510, 240, 0, 0, 1");
const std::string kValid = kIntrinsics + matrix("distortion_coefficients", 1, 4, "0.1, 0, 0, 0");

void expectSameCamera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.dist, b.dist);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.hasExtrinsics, b.hasExtrinsics);
}

TEST_F(CameraYaml, RoundTripIsExact) {
  Camera cam = sampleCamera();
  cam.name = "left: \"wrist\" camera";
  cam.fx = 1000.0 / 3;
  cam.fy = std::nextafter(cam.fx, 1e9);
  writeCameraYaml(path("a.yml"), cam);
  expectSameCamera(readCameraYaml(path("a.yml")), cam);

  cam.hasExtrinsics = false;
  cam.R.setIdentity();
  cam.t.setZero();
  writeCameraYaml(path("b.yml"), cam);
  expectSameCamera(readCameraYaml(path("b.yml")), cam);
}

TEST_F(CameraYaml, ReadsTheOpenCvSample) {
  if (!std::filesystem::exists(kOpenCvSample))
    FAIL() << kOpenCvSample << " is missing; scripts/install-deps.sh installs it (opencv-doc)";
  const Camera cam = readCameraYaml(kOpenCvSample);
  EXPECT_EQ(cam.name, "left_intrinsics");
  EXPECT_EQ(cam.width, 640u);
  EXPECT_EQ(cam.height, 480u);
  EXPECT_EQ(cam.fx, 535.91573396163199);
  EXPECT_EQ(cam.fy, 535.91573396163199);
  EXPECT_EQ(cam.cx, 342.28315473308373);
  EXPECT_EQ(cam.dist, kSampleDist);
  EXPECT_FALSE(cam.hasExtrinsics);
  EXPECT_EQ(cam.R, Eigen::Matrix3d::Identity());
  EXPECT_EQ(cam.t, Eigen::Vector3d::Zero());
}

TEST_F(CameraYaml, ReadsRvecAndTvec) {
  const Camera cam = readCameraYaml(
      write("cam_03.yml", kValid + matrix("rvec", 3, 1, "0, 0, 1.5707963267948966") +
                              matrix("tvec", 1, 3, "1, 2, 3") + "camera_name: \"north\"\n"));
  Eigen::Matrix3d expected;
  expected << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(cam.R.isApprox(expected, 1e-15)) << cam.R;
  EXPECT_EQ(cam.t, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(cam.hasExtrinsics);
  EXPECT_EQ(cam.name, "north");
  EXPECT_EQ(cam.fy, 510);
  EXPECT_EQ(cam.dist, (std::array<double, 5>{0.1, 0, 0, 0, 0}));
}

TEST_F(CameraYaml, ReadsStereoCalibrateNamesAndZeroExtraCoefficients) {
  const Camera cam = readCameraYaml(
      write("stereo.yml",
            kIntrinsics + matrix("distortion_coefficients", 8, 1, "0.1, 0.2, 0, 0, 0.3, 0, 0, 0") +
                matrix("R", 3, 3, "0, -1, 0, 1, 0, 0, 0, 0, 1") + matrix("T", 3, 1, "4, 5, 6")));
  EXPECT_EQ(cam.name, "stereo");
  EXPECT_EQ(cam.dist, (std::array<double, 5>{0.1, 0.2, 0, 0, 0.3}));
  EXPECT_EQ(cam.R(0, 1), -1);
  EXPECT_EQ(cam.t, Eigen::Vector3d(4, 5, 6));
}

TEST_F(CameraYaml, RejectsRationalModel) {
  expectError(write("rational.yml", kIntrinsics + matrix("distortion_coefficients", 8, 1,
                                                         "0.1, 0, 0, 0, 0, 0.5, 0, 0")),
              "k1 k2 p1 p2 k3 only");
}

TEST_F(CameraYaml, RejectsMissingFile) { expectError(path("nope.yml"), "no such file"); }

TEST_F(CameraYaml, RejectsMalformedYaml) {
  expectError(write("bad.yml", "%YAML:1.0\n---\nimage_width: [640\n"),
              "not a valid OpenCV FileStorage YAML file (line 3");
  expectError(write("text.yml", "just some words\n"), "not a valid OpenCV FileStorage");
  expectError(write("empty.yml", ""), "empty file");
}

// Issue 14: nesting that overflowed OpenCV's stack, and fuzzer findings inside OpenCV's parser.
TEST_F(CameraYaml, RefusesDeepNestingAndSurvivesParserFindings) {
  expectError(write("deep.yml", "%YAML:1.0\n---\nimage_width: " + std::string(50000, '[') + "\n"), "nested deeper than");
  // Brackets inside quotes and comments do not count.
  expectError(write("quoted.yml", "%YAML:1.0\n---\ncamera_name: \"" + std::string(100, '[') + "\" # " +
                                      std::string(100, '{') + "\n"),
              "missing required key 'image_width'");
  for (const auto& e : std::filesystem::directory_iterator(HG_FUZZ_REGRESSIONS "/camera_yaml")) {
    SCOPED_TRACE(e.path().string());
    EXPECT_THROW(readCameraYaml(e.path().string()), InputError);
  }
}

TEST_F(CameraYaml, RejectsMissingKey) {
  expectError(write("nowidth.yml", "%YAML:1.0\n---\nimage_height: 480\n"), "'image_width'");
  expectError(write("nodist.yml", kIntrinsics), "'distortion_coefficients'");
}

TEST_F(CameraYaml, RejectsWrongShapes) {
  expectError(write("k.yml", kHeader + matrix("camera_matrix", 2, 3, "500, 0, 320, 0, 510, 240")),
              "must be 3x3, found 2x3");
  expectError(
      write("d.yml", kIntrinsics + matrix("distortion_coefficients", 2, 3, "0, 0, 0, 0, 0, 0")),
      "found 2x3");
  expectError(
      write("t.yml", kValid + matrix("rvec", 3, 1, "0, 0, 0") + matrix("tvec", 2, 1, "0, 0")),
      "'tvec' must be 3x1");
  expectError(write("s.yml", kHeader + "camera_matrix: 5\n"), "!!opencv-matrix");
}

TEST_F(CameraYaml, RejectsImplausibleValues) {
  expectError(write("w.yml", "%YAML:1.0\n---\nimage_width: 0\nimage_height: 480\n"),
              "positive integer");
  expectError(
      write("f.yml", kHeader + matrix("camera_matrix", 3, 3, "-500, 0, 320, 0, 510, 240, 0, 0, 1")),
      "focal lengths");
  expectError(write("tonly.yml", kValid + matrix("tvec", 3, 1, "0, 0, 0")), "without a rotation");
}

TEST_F(CameraYaml, RejectsNonOrthonormalRotation) {
  expectError(write("scaled.yml",
                    kValid + matrix("rotation_matrix", 3, 3, "1.001, 0, 0, 0, 1, 0, 0, 0, 1") +
                        matrix("translation_vector", 3, 1, "0, 0, 0")),
              "not a rotation");
  expectError(
      write("mirror.yml", kValid + matrix("rotation_matrix", 3, 3, "-1, 0, 0, 0, 1, 0, 0, 0, 1") +
                              matrix("translation_vector", 3, 1, "0, 0, 0")),
      "not a rotation");
}

TEST_F(CameraYaml, WriteFailsInAMissingFolder) {
  Camera cam = simpleCamera();
  try {
    writeCameraYaml(path("no/such/dir/cam.yml"), cam);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/cam.yml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hg

// The dataset layout: a valid tiny dataset opens and reads back, and each way of breaking it
// is reported as an InputError naming the offending file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "engine/error.h"
#include "host/dataset/dataset.h"
#include "host/io/camera_yaml.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace hg {
namespace {

constexpr int kWidth = 16, kHeight = 12, kFrames = 3;

// A distinct BGR pixel per camera, frame and position, so a wrong file or channel order shows.
cv::Vec3b pixel(int cam, int frame, int x, int y) {
  return {uint8_t(10 * x + y), uint8_t(50 * cam + 3 * y), uint8_t(60 * frame + x)};
}

cv::Mat frameImage(int cam, int frame, int width = kWidth, int height = kHeight) {
  cv::Mat m(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) m.at<cv::Vec3b>(y, x) = pixel(cam, frame, x, y);
  return m;
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

class DatasetTest : public testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "cameras");
    fs::create_directories(dir_ / "robot");
    writeText(dir_ / "scene.json", "{}");
    for (int c = 0; c < 2; ++c) {
      const std::string name = "cam_0" + std::to_string(c);
      Camera cam =
          Camera::lookAt({2.0 * c - 1, -2, 1.5}, {0, 0, 0.5}, {0, 0, 1}, kWidth, kHeight, 60);
      writeCameraYaml((dir_ / "cameras" / (name + ".yml")).string(), cam);
      fs::create_directories(dir_ / "frames" / name);
      for (int f = 0; f < kFrames; ++f) cv::imwrite(framePath(c, f), frameImage(c, f));
    }
    writeText(joints(), "frame,time_s,q1,q2\n0,0,0.1,-0.2\n1,0.04,0.2,-0.3\n2,0.08,0.3,-0.4\n");
  }

  std::string framePath(int cam, int frame) const {
    return (dir_ / "frames" / ("cam_0" + std::to_string(cam)) /
            ("00000" + std::to_string(frame) + ".png"))
        .string();
  }
  fs::path joints() const { return dir_ / "robot" / "joints.csv"; }

  // Ground truth for every frame of every camera, as the synthetic writer produces it.
  void writeGroundTruth() {
    for (int c = 0; c < 2; ++c) {
      const fs::path folder = dir_ / "gt" / ("cam_0" + std::to_string(c));
      fs::create_directories(folder);
      for (int f = 0; f < kFrames; ++f) {
        const std::string stem = (folder / ("00000" + std::to_string(f))).string();
        cv::Mat mask(kHeight, kWidth, CV_8UC1, cv::Scalar(0));
        mask.at<uint8_t>(1, 2) = 255;
        for (const char* kind : {"person", "robot", "static"})
          cv::imwrite(stem + "_" + kind + ".png", mask);
        cv::imwrite(stem + "_depth.png", cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(1000 + f)));
      }
    }
    writeText(dir_ / "gt" / "capsules.csv", "frame,person,part,ax,ay,az,bx,by,bz,radius\n");
  }

  // A video for camera 1 instead of its frame folder; false when no MJPG writer is available.
  bool replaceWithVideo(int frames, int width, int height) {
    fs::remove_all(dir_ / "frames" / "cam_01");
    cv::VideoWriter writer((dir_ / "frames" / "cam_01.avi").string(),
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                           cv::Size(width, height));
    if (!writer.isOpened()) return false;
    // Flat colours per frame: they survive JPEG and tell the frames apart.
    for (int f = 0; f < frames; ++f)
      writer.write(cv::Mat(height, width, CV_8UC3, cv::Scalar(200 - 60 * f, 100, 40 + 60 * f)));
    return true;
  }

  void expectError(const std::string& needle, const std::string& needle2 = "") {
    try {
      openDataset(dir_.string());
      ADD_FAILURE() << "no InputError; expected one naming " << needle;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      EXPECT_NE(what.find(needle2), std::string::npos) << what;
    }
  }

  test::TempDir tmp_;
  fs::path dir_ = tmp_.path() / "ds";
};

TEST_F(DatasetTest, OpensAValidDataset) {
  const Dataset ds = openDataset(dir_.string());
  ASSERT_EQ(ds.cameras.size(), 2u);
  EXPECT_EQ(ds.frameCount, uint32_t(kFrames));
  EXPECT_TRUE(ds.scene.is_object());
  EXPECT_FALSE(ds.hasGroundTruth);
  EXPECT_EQ(ds.cameras[1].camera.name, "cam_01");
  EXPECT_EQ(ds.cameras[1].camera.width, uint32_t(kWidth));
  EXPECT_TRUE(ds.cameras[1].videoPath.empty());
  EXPECT_EQ(ds.framePath(1, 2), framePath(1, 2));
  ASSERT_EQ(ds.joints.size(), 3u);
  EXPECT_EQ(ds.joints[2].frame, 2u);
  EXPECT_EQ(ds.joints[2].time, 0.08);
  EXPECT_EQ(ds.joints[2].q, (std::vector<double>{0.3, -0.4}));

  const RgbImage image = readDatasetFrame(ds, 1, 2);
  ASSERT_EQ(image.width, uint32_t(kWidth));
  ASSERT_EQ(image.height, uint32_t(kHeight));
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const cv::Vec3b bgr = pixel(1, 2, x, y);
      const uint8_t* rgb = &image.rgb[(size_t(y) * kWidth + x) * 3];
      ASSERT_EQ(rgb[0], bgr[2]);
      ASSERT_EQ(rgb[1], bgr[1]);
      ASSERT_EQ(rgb[2], bgr[0]);
    }
  EXPECT_THROW(readDatasetFrame(ds, 1, kFrames), InputError);
}

TEST_F(DatasetTest, ReadsGreyFramesAsRgb) {
  cv::imwrite(framePath(0, 1), cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(77)));
  const RgbImage image = readDatasetFrame(openDataset(dir_.string()), 0, 1);
  EXPECT_EQ(image.rgb, std::vector<uint8_t>(size_t(kWidth) * kHeight * 3, 77));
}

TEST_F(DatasetTest, ReadsGroundTruth) {
  writeGroundTruth();
  const Dataset ds = openDataset(dir_.string());
  EXPECT_TRUE(ds.hasGroundTruth);
  const std::vector<uint8_t> mask = readGtMask(ds, 1, 2, "robot");
  ASSERT_EQ(mask.size(), size_t(kWidth) * kHeight);
  EXPECT_EQ(mask[1 * kWidth + 2], 255);
  EXPECT_EQ(mask[0], 0);
  EXPECT_EQ(readGtDepth(ds, 0, 2), std::vector<uint16_t>(size_t(kWidth) * kHeight, 1002));
}

TEST_F(DatasetTest, MissingFolder) {
  dir_ = tmp_.path() / "nope";
  expectError("nope", "no such folder");
}

TEST_F(DatasetTest, MissingScene) {
  fs::remove(dir_ / "scene.json");
  expectError("scene.json", "missing");
}

TEST_F(DatasetTest, MalformedScene) {
  writeText(dir_ / "scene.json", "{\"cameras\": [1, 2,\n");
  expectError("scene.json", "line 2");
}

TEST_F(DatasetTest, SceneNotAnObject) {
  writeText(dir_ / "scene.json", "[1, 2]");
  expectError("scene.json", "array");
}

TEST_F(DatasetTest, CameraNumberingGap) {
  fs::remove(dir_ / "cameras" / "cam_01.yml");
  expectError("cameras/cam_01.yml", "frames/cam_01");
}

TEST_F(DatasetTest, MalformedCameraFile) {
  writeText(dir_ / "cameras" / "cam_01.yml", "%YAML:1.0\n---\nimage_width: [16\n");
  expectError("cameras/cam_01.yml");
}

TEST_F(DatasetTest, CameraWithoutFrames) {
  fs::remove_all(dir_ / "frames" / "cam_01");
  expectError("frames/cam_01", "no frames");
}

TEST_F(DatasetTest, EmptyFrameFolder) {
  for (int f = 0; f < kFrames; ++f) fs::remove(framePath(1, f));
  expectError("frames/cam_01", "no frames");
}

TEST_F(DatasetTest, FrameCountMismatch) {
  fs::remove(framePath(1, 2));
  expectError("frames/cam_01", "cam_01 has 2 frames, cam_00 has 3");
}

TEST_F(DatasetTest, FrameNumberingGap) {
  fs::remove(framePath(0, 1));
  expectError("frames/cam_00/000001.png", "missing");
}

TEST_F(DatasetTest, FrameSizeMismatch) {
  cv::imwrite(framePath(1, 2), frameImage(1, 2, kWidth + 1, kHeight));
  expectError("frames/cam_01/000002.png", "17x12, but");
}

TEST_F(DatasetTest, MissingJoints) {
  fs::remove(joints());
  expectError("robot/joints.csv", "missing");
}

TEST_F(DatasetTest, JointsRowCountMismatch) {
  writeText(joints(), "frame,time_s,q1\n0,0,0.1\n1,0.04,0.2\n");
  expectError("robot/joints.csv", "2 rows, but the cameras have 3 frames");
}

TEST_F(DatasetTest, JointsNonNumeric) {
  writeText(joints(), "frame,time_s,q1\n0,0,0.1\n1,0.04,abc\n2,0.08,0.3\n");
  expectError("robot/joints.csv", "line 3: 'abc'");
}

TEST_F(DatasetTest, JointsMalformedLayout) {
  writeText(joints(), "frame,time,q1\n0,0,0.1\n1,0.04,0.2\n2,0.08,0.3\n");
  expectError("robot/joints.csv", "line 1");
  writeText(joints(), "frame,time_s,q1\n0,0,0.1\n1,0.04\n2,0.08,0.3\n");
  expectError("robot/joints.csv", "line 3: expected 3 columns, found 2");
  writeText(joints(), "frame,time_s,q1\n0,0,0.1\n2,0.04,0.2\n1,0.08,0.3\n");
  expectError("robot/joints.csv", "line 3: frame index 2 out of order");
}

TEST_F(DatasetTest, IncompleteGroundTruth) {
  writeGroundTruth();
  fs::remove(dir_ / "gt" / "cam_01" / "000002_depth.png");
  expectError("gt/cam_01/000002_depth.png", "missing");
  writeGroundTruth();
  fs::remove(dir_ / "gt" / "capsules.csv");
  expectError("gt/capsules.csv", "missing");
}

TEST_F(DatasetTest, VideoCamera) {
  if (!replaceWithVideo(kFrames, kWidth, kHeight)) GTEST_SKIP() << "no MJPG video writer";
  const Dataset ds = openDataset(dir_.string());
  EXPECT_EQ(ds.cameras[1].videoPath, (dir_ / "frames" / "cam_01.avi").string());
  EXPECT_TRUE(ds.framePath(1, 0).empty());
  EXPECT_EQ(ds.frameCount, uint32_t(kFrames));
  // Out of order on purpose: going back must reopen, not return the next frame.
  for (int f : {2, 0, 1, 2}) {
    const RgbImage image = readDatasetFrame(ds, 1, uint32_t(f));
    ASSERT_EQ(image.width, uint32_t(kWidth));
    EXPECT_NEAR(image.rgb[0], 40 + 60 * f, 12) << "frame " << f;
    EXPECT_NEAR(image.rgb[1], 100, 12) << "frame " << f;
    EXPECT_NEAR(image.rgb[2], 200 - 60 * f, 12) << "frame " << f;
  }
}

TEST_F(DatasetTest, VideoFrameCountMismatch) {
  if (!replaceWithVideo(kFrames + 1, kWidth, kHeight)) GTEST_SKIP() << "no MJPG video writer";
  expectError("frames/cam_01.avi", "cam_01 has 4 frames, cam_00 has 3");
}

TEST_F(DatasetTest, VideoSizeMismatch) {
  if (!replaceWithVideo(kFrames, 2 * kWidth, 2 * kHeight)) GTEST_SKIP() << "no MJPG video writer";
  expectError("frames/cam_01.avi", "32x24, but");
}

TEST_F(DatasetTest, VideoAndFolderForOneCamera) {
  if (!replaceWithVideo(kFrames, kWidth, kHeight)) GTEST_SKIP() << "no MJPG video writer";
  fs::create_directories(dir_ / "frames" / "cam_01");
  expectError("frames/cam_01", "keep one");
}

}  // namespace
}  // namespace hg

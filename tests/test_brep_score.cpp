// The B-Rep scorer: matching tolerances, coverage, errors and spurious faces on captures made from
// the default scene's own ground truth, and the visibility rule on a few cameras.
#include "host/capture/brep_score.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace hg {
namespace {

CapturedFace asCaptured(const GroundTruthFace& g) {
  CapturedFace c;
  c.normal = g.normal;
  c.offset = g.offset;
  c.outline = g.outline;
  c.area = g.area;
  c.frames = 5;
  c.role = FaceRole::Obstacle;
  return c;
}

CapturedBrep perfectCapture(const std::vector<GroundTruthFace>& gt) {
  CapturedBrep b;
  for (const auto& g : gt) b.faces.push_back(asCaptured(g));
  return b;
}

Eigen::Vector3d centroidOf(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& q : p) c += q;
  return c / double(p.size());  // the faces used here are rectangles
}

// The face of `obstacle` with outward normal along `normal` at plane offset `offset`, the largest
// if several.
size_t findFace(const std::vector<GroundTruthFace>& gt, const std::string& obstacle,
                const Eigen::Vector3d& normal, double offset) {
  size_t best = gt.size();
  for (size_t i = 0; i < gt.size(); ++i)
    if (gt[i].obstacle == obstacle && gt[i].normal.dot(normal) > 0.999 &&
        std::abs(gt[i].offset - offset) < 1e-6 && (best == gt.size() || gt[i].area > gt[best].area))
      best = i;
  EXPECT_LT(best, gt.size()) << obstacle;
  return best;
}

class BrepScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    gt = groundTruthFaces(defaultScene());
    for (auto& g : gt) g.required = true;  // no visibility here: every face counts
    crateTop = findFace(gt, "crate", Eigen::Vector3d::UnitZ(), 0.5);
    tableTop = findFace(gt, "table", Eigen::Vector3d::UnitZ(), 0.76);
  }
  std::vector<GroundTruthFace> gt;
  size_t crateTop = 0, tableTop = 0;
};

TEST_F(BrepScoreTest, GroundTruthOfTheDefaultScene) {
  ASSERT_EQ(gt.size(), 48u);  // 8 boxes
  EXPECT_NEAR(gt[crateTop].area, 0.36, 1e-12);
  EXPECT_NEAR(gt[tableTop].area, 0.72, 1e-12);
  for (const auto& g : gt) {
    EXPECT_NEAR(g.normal.norm(), 1, 1e-12);
    for (const auto& p : g.outline) EXPECT_NEAR(g.normal.dot(p), g.offset, 1e-12);
  }
}

TEST_F(BrepScoreTest, PerfectCaptureIsFoundExactly) {
  CapturedBrep b = perfectCapture(gt);
  CapturedFace floor;
  floor.role = FaceRole::Floor;
  floor.outline = {{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}};
  b.faces.push_back(floor);
  const BrepScore s = scoreBrep(b, gt);
  ASSERT_EQ(s.faces.size(), gt.size());
  EXPECT_EQ(s.groundTruthFaces, 48u);
  EXPECT_EQ(s.required, 48u);
  EXPECT_EQ(s.requiredFound, 48u);
  EXPECT_EQ(s.spurious, 0u);
  EXPECT_EQ(s.capturedObstacleFaces, 48u);
  EXPECT_EQ(s.capturedOtherFaces, 1u);
  for (size_t i = 0; i < gt.size(); ++i) {
    const FaceScore& f = s.faces[i];
    EXPECT_EQ(f.gt, i);
    EXPECT_TRUE(f.found) << i;
    // Its own capture, even where another face's plane a few cm behind covers it as fully.
    EXPECT_EQ(f.matched, int(i)) << i;
    EXPECT_NEAR(f.coverage, 1, 1e-9) << i;
    EXPECT_NEAR(f.normalErrorDeg, 0, 1e-6) << i;
    EXPECT_NEAR(f.offsetErrorMm, 0, 1e-9) << i;
    EXPECT_NEAR(f.hausdorffMm, 0, 1e-9) << i;
  }
  EXPECT_NEAR(s.maxNormalErrorDeg, 0, 1e-6);
  EXPECT_NEAR(s.maxOffsetErrorMm, 0, 1e-9);
  EXPECT_NEAR(s.medianHausdorffMm, 0, 1e-9);
}

TEST_F(BrepScoreTest, TiltedAndShiftedPlaneShowsItsErrors) {
  CapturedBrep b = perfectCapture(gt);
  CapturedFace& c = b.faces[tableTop];
  const Eigen::Vector3d centre = centroidOf(c.outline);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  c.normal = R * c.normal;
  const Eigen::Vector3d shift = 0.003 * c.normal;
  double expectedH = 0;
  for (auto& p : c.outline) {
    const Eigen::Vector3d q = centre + R * (p - centre) + shift;
    expectedH = std::max(expectedH, (q - p).norm());  // the corners move furthest
    p = q;
  }
  c.offset = c.normal.dot(centre + shift);
  const BrepScore s = scoreBrep(b, gt);
  const FaceScore& f = s.faces[tableTop];
  EXPECT_TRUE(f.found);
  EXPECT_EQ(f.matched, int(tableTop));
  EXPECT_NEAR(f.normalErrorDeg, 2, 1e-6);
  EXPECT_NEAR(f.offsetErrorMm, 3, 1e-6);
  EXPECT_NEAR(f.coverage, std::cos(2 * M_PI / 180), 1e-6);  // foreshortened along x
  // The 1.2 m top tips 0.6 m * sin 2° = 21 mm at its ends, plus the shift.
  EXPECT_NEAR(f.hausdorffMm, 1000 * expectedH, 1.0);
  EXPECT_GT(f.hausdorffMm, 20);
  EXPECT_NEAR(s.maxNormalErrorDeg, 2, 1e-6);
  EXPECT_NEAR(s.maxOffsetErrorMm, 3, 1e-6);
  EXPECT_EQ(s.spurious, 0u);
}

TEST_F(BrepScoreTest, ShrunkFaceCoversHalf) {
  CapturedBrep b = perfectCapture(gt);
  CapturedFace& c = b.faces[crateTop];
  const Eigen::Vector3d centre = centroidOf(c.outline);
  for (auto& p : c.outline) p = centre + std::sqrt(0.5) * (p - centre);
  const BrepScore s = scoreBrep(b, gt);
  EXPECT_NEAR(s.faces[crateTop].coverage, 0.5, 1e-9);
  EXPECT_TRUE(s.faces[crateTop].found);  // 0.5 >= minCoverage 0.3
  // The corners moved in by (1 - sqrt(0.5)) * 0.3 m along each axis: the true corners are that
  // times sqrt(2) from the shrunk outline.
  EXPECT_NEAR(s.faces[crateTop].hausdorffMm, 1000 * (1 - std::sqrt(0.5)) * 0.3 * std::sqrt(2.0), 1e-6);
  ScoreOptions strict;
  strict.minCoverage = 0.6;
  EXPECT_FALSE(scoreBrep(b, gt, strict).faces[crateTop].found);
}

TEST_F(BrepScoreTest, FlippedOrDistantFaceIsSpurious) {
  for (int variant = 0; variant < 2; ++variant) {
    CapturedBrep b = perfectCapture(gt);
    CapturedFace& c = b.faces[crateTop];
    if (variant == 0) {  // the other side of the plane
      c.normal = -c.normal;
      c.offset = -c.offset;
      std::reverse(c.outline.begin(), c.outline.end());
    } else {  // 20 cm above
      for (auto& p : c.outline) p += 0.2 * c.normal;
      c.offset += 0.2;
    }
    const BrepScore s = scoreBrep(b, gt);
    EXPECT_EQ(s.spurious, 1u) << variant;
    EXPECT_FALSE(s.faces[crateTop].found) << variant;
    EXPECT_EQ(s.faces[crateTop].matches, 0u) << variant;
    EXPECT_EQ(s.faces[crateTop].matched, -1) << variant;
    EXPECT_TRUE(std::isnan(s.faces[crateTop].hausdorffMm)) << variant;
    EXPECT_EQ(s.requiredFound, 47u) << variant;
  }
}

TEST_F(BrepScoreTest, SplitFaceIsCoveredByBothHalves) {
  CapturedBrep b = perfectCapture(gt);
  const CapturedFace whole = b.faces[crateTop];
  // Crate top: x, y in [-1.6, -1.0] at z = 0.5; halves at x = -1.3, counter-clockwise from +z.
  CapturedFace left = whole, right = whole;
  left.outline = {{-1.6, -1.6, 0.5}, {-1.3, -1.6, 0.5}, {-1.3, -1.0, 0.5}, {-1.6, -1.0, 0.5}};
  right.outline = {{-1.3, -1.6, 0.5}, {-1.0, -1.6, 0.5}, {-1.0, -1.0, 0.5}, {-1.3, -1.0, 0.5}};
  b.faces[crateTop] = left;
  b.faces.push_back(right);
  const BrepScore s = scoreBrep(b, gt);
  const FaceScore& f = s.faces[crateTop];
  EXPECT_TRUE(f.found);
  EXPECT_EQ(f.matches, 2u);
  EXPECT_NEAR(f.coverage, 1, 1e-9);
  EXPECT_EQ(s.spurious, 0u);
  // The half shares its outer edges with the whole; the cut lies 0.3 m from the far edge.
  EXPECT_NEAR(f.hausdorffMm, 300, 1e-6);
}

TEST_F(BrepScoreTest, NonConvexAndSelfIntersectingOutlines) {
  CapturedBrep b = perfectCapture(gt);
  // An L: the crate top less its (+x, +y) quarter.
  b.faces[crateTop].outline = {{-1.6, -1.6, 0.5}, {-1.0, -1.6, 0.5}, {-1.0, -1.3, 0.5},
                               {-1.3, -1.3, 0.5}, {-1.3, -1.0, 0.5}, {-1.6, -1.0, 0.5}};
  EXPECT_NEAR(scoreBrep(b, gt).faces[crateTop].coverage, 0.75, 1e-9);
  // Clockwise: corrected, same result.
  std::reverse(b.faces[crateTop].outline.begin(), b.faces[crateTop].outline.end());
  EXPECT_NEAR(scoreBrep(b, gt).faces[crateTop].coverage, 0.75, 1e-9);
  // A bow tie (corners out of order) is invalid: its convex hull, the whole top, stands in.
  b.faces[crateTop].outline = {{-1.6, -1.6, 0.5}, {-1.0, -1.0, 0.5}, {-1.0, -1.6, 0.5}, {-1.6, -1.0, 0.5}};
  const BrepScore s = scoreBrep(b, gt);
  EXPECT_TRUE(s.faces[crateTop].found);
  EXPECT_NEAR(s.faces[crateTop].coverage, 1, 1e-9);
  // Degenerate outlines never match and count as spurious.
  b.faces[crateTop].outline = {{-1.6, -1.6, 0.5}, {-1.0, -1.0, 0.5}};
  EXPECT_EQ(scoreBrep(b, gt).spurious, 1u);
}

TEST_F(BrepScoreTest, JsonAndTable) {
  CapturedBrep b = perfectCapture(gt);
  b.faces.erase(b.faces.begin() + long(crateTop));
  const BrepScore s = scoreBrep(b, gt);
  const nlohmann::json j = s.toJson(gt);
  ASSERT_TRUE(j.contains("faces"));
  ASSERT_EQ(j["faces"].size(), gt.size());
  const auto& row = j["faces"][crateTop];
  EXPECT_EQ(row["obstacle"], "crate");
  EXPECT_EQ(row["index"], gt[crateTop].index);
  EXPECT_EQ(row["found"], false);
  EXPECT_EQ(row["matches"], 0);
  EXPECT_TRUE(row["hausdorff_mm"].is_null());
  EXPECT_EQ(j["faces"][tableTop]["found"], true);
  EXPECT_DOUBLE_EQ(j["faces"][tableTop]["coverage"].get<double>(), 1.0);
  EXPECT_EQ(j["summary"]["required_found"], 47);
  EXPECT_EQ(j["summary"]["ground_truth_faces"], 48);
  const std::string t = s.table(gt);
  EXPECT_NE(t.find("| face |"), std::string::npos);
  EXPECT_NE(t.find("crate#" + std::to_string(gt[crateTop].index) + " +z"), std::string::npos);
  EXPECT_NE(t.find("**no**"), std::string::npos);
  EXPECT_NE(t.find("Required faces found: 47 / 48"), std::string::npos);
}

TEST(BrepVisibility, TableTopSeenFromAboveItsUndersideNot) {
  const Scene scene = defaultScene();
  std::vector<GroundTruthFace> gt = groundTruthFaces(scene);
  const size_t top = findFace(gt, "table", Eigen::Vector3d::UnitZ(), 0.76);
  const size_t bottom = findFace(gt, "table", -Eigen::Vector3d::UnitZ(), -0.71);
  WorkcellRenderer renderer(scene);
  renderer.setFrame(0);
  const Eigen::Vector3d target(0.4, -0.9, 0.76);
  std::vector<Camera> cams;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d eye = target + Eigen::Vector3d(k & 1 ? 0.3 : -0.3, k & 2 ? 0.2 : -0.2, 1.5);
    cams.push_back(Camera::lookAt(eye, target, Eigen::Vector3d::UnitY(), 640, 480, 90));
  }
  markVisibility(gt, renderer, cams);
  EXPECT_EQ(gt[top].framesSeen, 4u);
  EXPECT_TRUE(gt[top].required);
  EXPECT_EQ(gt[bottom].framesSeen, 0u);
  EXPECT_FALSE(gt[bottom].required);
  for (const auto& g : gt) {
    // Faces on the floor face away from every camera; the legs' tops lie under the 5 cm board.
    if (std::abs(g.offset) < 1e-9 && g.normal.z() < -0.999) {
      EXPECT_EQ(g.framesSeen, 0u) << g.obstacle << g.index;
    }
    if (g.obstacle == "table" && g.normal.z() > 0.999 && std::abs(g.offset - 0.71) < 1e-9) {
      EXPECT_EQ(g.framesSeen, 0u) << "leg top " << g.index;
    }
  }
  // Fewer frames than minFrames: seen, not required.
  std::vector<Camera> two(cams.begin(), cams.begin() + 2);
  markVisibility(gt, renderer, two);
  EXPECT_EQ(gt[top].framesSeen, 2u);
  EXPECT_FALSE(gt[top].required);
}

}  // namespace
}  // namespace hg

#pragma once
// Per-frame planar segments of one depth image (paper 000 §2.1, after Sand & Henrich 2016; the
// cell-wise growing follows CAPE, Proença & Gao, IROS 2018):
//   1. the points organised on the sensor's pixel grid through its intrinsics;
//   2. holes of a few pixels filled by interpolating the row's or column's neighbours when both
//      sides agree (never across a depth edge);
//   3. a tessellation into square cells; a cell is planar when enough of its pixels are valid,
//      no neighbouring pair jumps in depth, and its points' RMS distance from their plane stays
//      within the sensor's noise at that depth;
//   4. region growing over planar cells from the flattest seed, with the region's running plane;
//   5. boundary pixels (non-planar cells next to a segment) joined to the nearest segment plane
//      they lie on, so segment borders are pixel-accurate, not cell-sized;
//   6. each segment's outer contour, back-projected onto its plane and simplified into a
//      polygon (Douglas-Peucker at a pixel-footprint tolerance).
// Everything is in the camera frame (x right, y down, z forward); normals face the sensor.
#include <cstdint>
#include <vector>

#include "engine/camera.h"
#include "host/capture/plane_geometry.h"

namespace hg {

struct PlaneExtractionOptions {
  uint32_t cellSize = 10;            // pixels per cell side (64 x 48 cells at 640 x 480)
  double minValidFraction = 0.6;     // of a cell's pixels, for it to be tested at all
  // The sensor's depth noise sigma(z) = noiseAt1m * z^2 + noiseFloor (metres), which the
  // planarity, growing and pixel tests scale with.
  double noiseAt1m = 0.0015, noiseFloor = 0.001;
  double planarSigmas = 2.5;         // cell RMS limit, in sigma(z)
  double growAngleDeg = 12;          // a cell joins a region whose normal is within this
  double growSigmas = 4;             // ... and whose plane its centre lies within this many sigma
  double pixelSigmas = 3;            // boundary pixels join a plane within this many sigma
  uint32_t minSegmentCells = 4;      // smaller regions are dropped
  uint32_t holeGap = 3;              // longest hole (pixels) filled along a row or column
  double simplifyPixels = 1.5;       // polygon tolerance, in pixel footprints at the face's depth
  double maxDepth = 6.0;             // metres; farther returns are too noisy to use

  double sigma(double z) const { return noiseAt1m * z * z + noiseFloor; }
};

struct PlaneSegment {
  Plane plane;                              // camera frame, normal towards the sensor
  PointMoments moments;                     // its pixels' points, unweighted, camera frame
  std::vector<Eigen::Vector3d> outline;     // camera frame, on the plane, CCW seen from the sensor
  uint32_t pixels = 0, cells = 0;
  double meanDepth = 0;                     // metres
  double rms = 0;                           // points about the plane, metres
};

struct FramePlanes {
  std::vector<PlaneSegment> segments;
  std::vector<int32_t> labels;              // per pixel: segment index, -1 none (kept for previews)
  uint32_t filledPixels = 0, planarCells = 0, cells = 0;
};

// Step 2 alone, in place (for peers that need the same input): returns the pixels filled.
uint32_t fillDepthHoles(std::vector<float>& depth, uint32_t width, uint32_t height, const PlaneExtractionOptions& o = {});

class PlaneExtractor {
 public:
  PlaneExtractor(const Camera& intrinsics, const PlaneExtractionOptions& o = {});
  // depth: metres along z per pixel (0 = missing), width * height of the intrinsics. Throws
  // InputError for a wrong size.
  FramePlanes extract(const std::vector<float>& depth) const;
  const Camera& camera() const { return cam_; }
  const PlaneExtractionOptions& options() const { return opt_; }

 private:
  Camera cam_;
  PlaneExtractionOptions opt_;
  std::vector<float> rayX_, rayY_;  // undistorted normalized coordinates of each pixel centre
};

}  // namespace hg

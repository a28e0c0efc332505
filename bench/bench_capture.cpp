// The offline B-Rep capture (issue 20) on the default cell's sweep at 640x480 with the sensor
// model on: per-frame plane extraction by hullgraph beside OpenCV's organised plane finder
// (opencv_contrib rgbd's RgbdPlane, with and without its normals: what a user with OpenCV
// already installed would pick; PCL's OrganizedMultiPlaneSegmentation is the other peer, see
// bench/README.md; built with -DHG_WITH_PCL=ON after scripts/install-peers.sh), a memory copy of
// the depth image as the baseline, and one frame's fusion.
// Each extraction also reports its accuracy on the same frames as counters: segments per
// frame, the share of valid pixels put on a plane, and the pixel-weighted mean and the worst
// angle between a segment's plane and the true plane it lies on (from the frame's true pose).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <opencv2/rgbd.hpp>
#include <vector>

#ifdef HG_HAVE_PCL
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#endif

#include "host/capture/brep_fusion.h"
#include "host/capture/plane_extraction.h"
#include "host/synth/depth_sensor_model.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "host/synth/synth_writer.h"

namespace hg {
namespace {

constexpr uint32_t kSweepFrames = 120, kUsed = 12;

struct CaptureBench {
  Scene scene = defaultScene();
  std::vector<Camera> truth, tracked;
  std::vector<std::vector<float>> depth;
  std::vector<Plane> truePlanes;  // the obstacles' faces, the floor and the four walls
  CaptureBench() {
    WorkcellRenderer r(scene);
    r.setFrame(0);
    const std::vector<Camera> path = depthSweepPath(scene, kSweepFrames, 640, 480);
    const std::vector<Camera> trackedPath = applyTrackingError(path, TrackingErrorModel{}, 5);
    for (uint32_t k = 0; k < kUsed; ++k) {
      const uint32_t i = k * (kSweepFrames / kUsed);
      const std::vector<uint16_t> mm = r.renderDepth(path[i]);
      depth.push_back(applyDepthNoise(path[i], depthToMetres(mm.data(), mm.size(), 0.001), DepthNoiseModel{}, 11 + i));
      truth.push_back(path[i]);
      tracked.push_back(trackedPath[i]);
    }
    for (const auto& o : scene.statics)
      for (const auto& f : o.mesh.faces) {
        const Eigen::Vector3d a = o.mesh.vertices[f[0]], b = o.mesh.vertices[f[1]], c = o.mesh.vertices[f[2]];
        Plane p;
        p.normal = (b - a).cross(c - b).normalized();
        p.offset = p.normal.dot(a);
        truePlanes.push_back(p);
      }
    truePlanes.push_back({{0, 0, 1}, scene.cell.lo.z()});
    truePlanes.push_back({{1, 0, 0}, scene.cell.lo.x()});
    truePlanes.push_back({{-1, 0, 0}, -scene.cell.hi.x()});
    truePlanes.push_back({{0, 1, 0}, scene.cell.lo.y()});
    truePlanes.push_back({{0, -1, 0}, -scene.cell.hi.y()});
  }
  // Angle (degrees) to the nearest true plane within 5 cm, or -1 (a segment on the robot, or
  // a wrong one).
  double planeError(const Plane& cameraPlane, const Camera& cam) const {
    const Plane w = cameraPlane.transformed(Eigen::Isometry3d(cameraToWorld(cam)));
    double best = -1;
    for (const Plane& t : truePlanes) {
      const double a = angleDeg(w.normal, t.normal);
      // The offset compared where the segment is: its plane's point nearest the origin moved
      // onto the true plane would be far for large planes; use the angle and plane distance.
      if (a < 10 && std::abs(w.offset - t.offset) < 0.05 && (best < 0 || a < best)) best = a;
    }
    return best;
  }
};

const CaptureBench& bench() {
  static const CaptureBench b;
  return b;
}

// a x + b y + c z + d = 0 as a plane whose normal faces the sensor (the camera's origin).
std::optional<Plane> planeFromCoefficients(double a, double b, double c, double d) {
  Plane p;
  p.normal = Eigen::Vector3d(a, b, c);
  const double n = p.normal.norm();
  if (!(n > 0)) return std::nullopt;
  p.normal /= n;
  p.offset = -d / n;
  if (p.offset > 0) p.flip();
  return p;
}

struct Accuracy {
  double segments = 0, covered = 0, meanDeg = 0, medianDeg = 0, worstDeg = 0, unmatched = 0;
  void report(benchmark::State& state) const {
    state.counters["segments"] = segments;
    state.counters["pixels_on_planes"] = covered;
    state.counters["mean_err_deg"] = meanDeg;
    state.counters["median_err_deg"] = medianDeg;
    state.counters["worst_err_deg"] = worstDeg;
    state.counters["unmatched"] = unmatched;
  }
};

// Per frame: segments as (plane in the camera frame, pixel count).
template <typename PerFrame>
Accuracy score(const PerFrame& perFrame) {
  const CaptureBench& b = bench();
  Accuracy acc;
  double weighted = 0, weight = 0;
  std::vector<std::pair<double, size_t>> errors;  // (degrees, pixels) of every matched segment
  for (size_t f = 0; f < b.depth.size(); ++f) {
    size_t valid = 0, labelled = 0;
    for (float z : b.depth[f]) valid += z > 0;
    for (const auto& [plane, pixels] : perFrame(f)) {
      acc.segments += 1;
      labelled += pixels;
      const double e = b.planeError(plane, b.truth[f]);
      if (e < 0) {
        acc.unmatched += 1;
        continue;
      }
      weighted += e * pixels;
      weight += pixels;
      errors.push_back({e, pixels});
      acc.worstDeg = std::max(acc.worstDeg, e);
    }
    acc.covered += double(labelled) / double(std::max<size_t>(1, valid));
  }
  acc.segments /= b.depth.size();
  acc.unmatched /= b.depth.size();
  acc.covered /= b.depth.size();
  acc.meanDeg = weight > 0 ? weighted / weight : 0;
  std::sort(errors.begin(), errors.end());
  double run = 0;
  for (const auto& [e, px] : errors) {
    run += px;
    if (run >= weight / 2) {
      acc.medianDeg = e;
      break;
    }
  }
  return acc;
}

void BM_CaptureDepthCopy(benchmark::State& state) {
  const CaptureBench& b = bench();
  std::vector<float> out(b.depth[0].size());
  size_t f = 0;
  for (auto _ : state) {
    std::memcpy(out.data(), b.depth[f].data(), out.size() * sizeof(float));
    benchmark::DoNotOptimize(out.data());
    f = (f + 1) % b.depth.size();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(out.size() * sizeof(float)));
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CaptureDepthCopy)->Unit(benchmark::kMicrosecond);

void BM_CapturePlanesHullgraph(benchmark::State& state) {
  const CaptureBench& b = bench();
  const PlaneExtractor ex(b.truth[0]);
  size_t f = 0;
  for (auto _ : state) {
    FramePlanes fp = ex.extract(b.depth[f]);
    benchmark::DoNotOptimize(fp.segments.data());
    f = (f + 1) % b.depth.size();
  }
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  score([&](size_t i) {
    std::vector<std::pair<Plane, size_t>> out;
    for (const auto& s : ex.extract(b.depth[i]).segments) out.push_back({s.plane, s.pixels});
    return out;
  }).report(state);
}
BENCHMARK(BM_CapturePlanesHullgraph)->Unit(benchmark::kMillisecond);

// OpenCV's RgbdPlane: arg 0 without its normal check (the fast variant), 1 with FALS normals.
void BM_CapturePlanesOpenCvRgbd(benchmark::State& state) {
  const CaptureBench& b = bench();
  const bool normals = state.range(0) != 0;
  const Camera& c = b.truth[0];
  const cv::Mat K = (cv::Mat_<float>(3, 3) << float(c.fx), 0, float(c.cx), 0, float(c.fy), float(c.cy), 0, 0, 1);
  // Its sensor error model a z^2 is the same noise law; block and size as its defaults.
  cv::rgbd::RgbdPlane planes(cv::rgbd::RgbdPlane::RGBD_PLANE_METHOD_DEFAULT, 40, 40 * 40, 0.01, 0.0015, 0, 0);
  const cv::rgbd::RgbdNormals normalFinder(int(c.height), int(c.width), CV_32F, K, 5,
                                           cv::rgbd::RgbdNormals::RGBD_NORMALS_METHOD_FALS);
  auto run = [&](size_t i, cv::Mat& mask, std::vector<cv::Vec4f>& coeffs) {
    cv::Mat depth(int(c.height), int(c.width), CV_32F, const_cast<float*>(b.depth[i].data()));
    cv::Mat d = depth.clone();
    d.setTo(std::numeric_limits<float>::quiet_NaN(), depth == 0);
    cv::Mat points;
    cv::rgbd::depthTo3d(d, K, points);
    if (normals) {
      cv::Mat n;
      normalFinder(points, n);
      planes(points, n, mask, coeffs);
    } else {
      planes(points, mask, coeffs);
    }
  };
  size_t f = 0;
  cv::Mat mask;
  std::vector<cv::Vec4f> coeffs;
  for (auto _ : state) {
    run(f, mask, coeffs);
    benchmark::DoNotOptimize(coeffs.data());
    f = (f + 1) % b.depth.size();
  }
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  score([&](size_t i) {
    run(i, mask, coeffs);
    std::vector<size_t> count(coeffs.size(), 0);
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x) {
        const uint8_t l = mask.at<uint8_t>(y, x);
        if (l < coeffs.size()) ++count[l];
      }
    std::vector<std::pair<Plane, size_t>> out;
    for (size_t k = 0; k < coeffs.size(); ++k) {
      if (const auto p = planeFromCoefficients(coeffs[k][0], coeffs[k][1], coeffs[k][2], coeffs[k][3]))
        out.push_back({*p, count[k]});
    }
    return out;
  }).report(state);
}
BENCHMARK(BM_CapturePlanesOpenCvRgbd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

#ifdef HG_HAVE_PCL
// PCL's organised multi-plane segmentation as its tutorial sets it up: integral-image normals
// (covariance matrix, 2 cm depth-change factor, smoothing 20), then planes of at least 1000
// inliers within 3 degrees and 2 cm, refined (curvature limit raised to 0.1: its default 0.001
// takes no point of this sensor). Timed whole: normals are its input. Arg 0: the sensor's depth
// as it comes (2 % random holes leave most windows of its integral-image normals invalid and it
// finds no plane); arg 1: the holes filled first by hullgraph's own filler (not timed).
void BM_CapturePlanesPcl(benchmark::State& state) {
  const CaptureBench& b = bench();
  const Camera& c = b.truth[0];
  std::vector<std::vector<float>> input = b.depth;
  if (state.range(0))
    for (auto& d : input) fillDepthHoles(d, c.width, c.height);
  auto run = [&](size_t i, std::vector<pcl::ModelCoefficients>& coeffs, std::vector<pcl::PointIndices>& inliers) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->width = c.width;
    cloud->height = c.height;
    cloud->is_dense = false;
    cloud->points.resize(size_t(c.width) * c.height);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (uint32_t v = 0; v < c.height; ++v)
      for (uint32_t u = 0; u < c.width; ++u) {
        const size_t k = size_t(v) * c.width + u;
        const float z = input[i][k];
        pcl::PointXYZ& p = cloud->points[k];
        if (z > 0) {
          p.x = float((u - c.cx) / c.fx) * z;
          p.y = float((v - c.cy) / c.fy) * z;
          p.z = z;
        } else {
          p.x = p.y = p.z = nan;
        }
      }
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(20.0f);
    ne.setInputCloud(cloud);
    ne.compute(*normals);
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers(1000);
    mps.setAngularThreshold(3.0 * M_PI / 180);
    mps.setDistanceThreshold(0.02);
    // Its default curvature limit (0.001) takes no point of a sensor this noisy.
    mps.setMaximumCurvature(0.1);
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>, Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>> regions;
    pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
    std::vector<pcl::PointIndices> labelIndices, boundaryIndices;
    coeffs.clear();
    inliers.clear();
    mps.segmentAndRefine(regions, coeffs, inliers, labels, labelIndices, boundaryIndices);
  };
  std::vector<pcl::ModelCoefficients> coeffs;
  std::vector<pcl::PointIndices> inliers;
  size_t f = 0;
  for (auto _ : state) {
    run(f, coeffs, inliers);
    benchmark::DoNotOptimize(coeffs.data());
    f = (f + 1) % b.depth.size();
  }
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  score([&](size_t i) {
    run(i, coeffs, inliers);
    std::vector<std::pair<Plane, size_t>> out;
    for (size_t k = 0; k < coeffs.size() && k < inliers.size(); ++k) {
      if (coeffs[k].values.size() < 4) continue;
      const auto& v = coeffs[k].values;
      if (const auto p = planeFromCoefficients(v[0], v[1], v[2], v[3])) out.push_back({*p, inliers[k].indices.size()});
    }
    return out;
  }).report(state);
}
BENCHMARK(BM_CapturePlanesPcl)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

// One frame's fusion into a model built from the frames before it (registration included).
void BM_CaptureFuseFrame(benchmark::State& state) {
  const CaptureBench& b = bench();
  const PlaneExtractor ex(b.truth[0]);
  std::vector<FramePlanes> planes;
  for (const auto& d : b.depth) planes.push_back(ex.extract(d));
  for (auto _ : state) {
    state.PauseTiming();
    BrepFusion fusion;
    for (size_t i = 0; i + 1 < planes.size(); ++i) fusion.addFrame(b.tracked[i], planes[i]);
    state.ResumeTiming();
    fusion.addFrame(b.tracked.back(), planes.back());
    benchmark::DoNotOptimize(fusion.liveFaces());
  }
}
BENCHMARK(BM_CaptureFuseFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hg

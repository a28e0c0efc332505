#include "host/synth/depth_sensor_model.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "engine/error.h"

namespace hg {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
// Salts of the derived generators, so the drift, the jitter and the rows never share a stream.
constexpr uint64_t kRowSalt = 0x6465707468726f77ull;     // "depthrow"
constexpr uint64_t kDriftSalt = 0x7472616b64726966ull;   // "trakdrif"
constexpr uint64_t kJitterSalt = 0x7472616b6a697474ull;  // "trakjitt"

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Our own conversions: the standard fixes mt19937_64's output but not its distributions'.
struct Random {
  std::mt19937_64 g;
  explicit Random(uint64_t seed) : g(seed) {}
  double uniform() { return double(g() >> 11) * 0x1.0p-53; }  // [0, 1)
  double symmetric() { return 2 * uniform() - 1; }            // [-1, 1)
  // Box-Muller with both draws always taken, so the stream advances the same way every time.
  double gaussian() {
    const double u1 = 1.0 - uniform();  // (0, 1]: the log stays finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * M_PI * u2);
  }
};

bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0; }

void checkModel(const DepthNoiseModel& m) {
  if (!finiteNonNegative(m.sigmaPerSquareMetre) || !finiteNonNegative(m.quantisation) || m.edgeDropPixels < 0 ||
      m.edgeDropPixels > 64 || !std::isfinite(m.maxIncidenceDeg) || m.maxIncidenceDeg <= 0 ||
      !(m.randomDropFraction >= 0 && m.randomDropFraction <= 1))
    throw InputError("depth noise model: values must be finite and non-negative, edge_drop_pixels at most 64, "
                     "max_incidence_deg positive and random_drop_fraction in [0, 1]");
}

void checkModel(const TrackingErrorModel& m) {
  if (!finiteNonNegative(m.driftPerMetre) || !finiteNonNegative(m.driftDegPerMetre) || !finiteNonNegative(m.jitter) ||
      !finiteNonNegative(m.jitterDeg))
    throw InputError("tracking error model: values must be finite and non-negative");
}

// Square (Chebyshev) dilation by r, separable: rows, then columns. r < 0: nothing set.
std::vector<uint8_t> dilate(const std::vector<uint8_t>& mask, int w, int h, int r) {
  std::vector<uint8_t> out(mask.size(), 0);
  if (r < 0) return out;
  if (r == 0) return mask;
  std::vector<uint8_t> rows(mask.size(), 0);
  for (int y = 0; y < h; ++y) {
    int last = -(1 << 30);  // column of the latest set pixel up to x
    for (int x = 0; x < w + r; ++x) {
      if (x < w && mask[size_t(y) * w + x]) last = x;
      const int c = x - r;
      if (c >= 0 && c < w && last >= c - r) rows[size_t(y) * w + c] = 1;
    }
  }
  for (int x = 0; x < w; ++x) {
    int last = -(1 << 30);
    for (int y = 0; y < h + r; ++y) {
      if (y < h && rows[size_t(y) * w + x]) last = y;
      const int c = y - r;
      if (c >= 0 && c < h && last >= c - r) out[size_t(c) * w + x] = 1;
    }
  }
  return out;
}

bool isJump(float a, float b) {
  if (a <= 0 || b <= 0) return (a > 0) != (b > 0);
  return std::abs(a - b) > std::max(kEdgeRelativeJump * std::min(a, b), kEdgeAbsoluteJump);
}

// integral_0^s cos(a + k x) dx and integral_0^s sin(a + k x) dx.
double integralCos(double a, double k, double s) {
  return std::abs(k) < 1e-12 ? s * std::cos(a) : (std::sin(a + k * s) - std::sin(a)) / k;
}
double integralSin(double a, double k, double s) {
  return std::abs(k) < 1e-12 ? s * std::sin(a) : (std::cos(a) - std::cos(a + k * s)) / k;
}

Eigen::Matrix3d rotationFromVector(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

uint64_t mixSeed(uint64_t seed, uint64_t salt) { return splitmix64(seed ^ splitmix64(salt)); }

DepthNoiseModel DepthNoiseModel::perfect() {
  DepthNoiseModel m;
  m.sigmaPerSquareMetre = 0;
  m.quantisation = 0;
  m.edgeDropPixels = 0;
  m.maxIncidenceDeg = 90;
  m.randomDropFraction = 0;
  m.flyingPixels = false;
  return m;
}

TrackingErrorModel TrackingErrorModel::perfect() { return {0, 0, 0, 0}; }

std::vector<float> applyDepthNoise(const Camera& cam, const std::vector<float>& depthIn, const DepthNoiseModel& m,
                                   uint64_t seed) {
  checkModel(m);
  const int w = int(cam.width), h = int(cam.height);
  const size_t n = size_t(w) * h;
  if (depthIn.size() != n)
    throw InputError("depth image of " + std::to_string(depthIn.size()) + " pixels for a " + std::to_string(w) + "x" +
                     std::to_string(h) + " camera");
  std::vector<float> depth(n);
  for (size_t i = 0; i < n; ++i) depth[i] = std::isfinite(depthIn[i]) && depthIn[i] > 0 ? depthIn[i] : 0.0f;
  auto at = [&](int x, int y) { return depth[size_t(y) * w + x]; };

  // Edge pixels (both sides of every jump) and the two depths of each one's largest jump.
  std::vector<uint8_t> edge(n, 0);
  std::vector<float> nearSide(n, 0), farSide(n, 0), jumpSize(n, -1);
  auto mark = [&](size_t p, size_t q) {
    const float a = depth[p], b = depth[q];
    const float size = a > 0 && b > 0 ? std::abs(a - b) : 0;
    for (size_t k : {p, q}) {
      edge[k] = 1;
      if (size > jumpSize[k]) {
        jumpSize[k] = size;
        // 0 for a jump to no return: nothing to mix a flying pixel with.
        nearSide[k] = a > 0 && b > 0 ? std::min(a, b) : 0;
        farSide[k] = a > 0 && b > 0 ? std::max(a, b) : 0;
      }
    }
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      if (x + 1 < w && isJump(depth[p], depth[p + 1])) mark(p, p + 1);
      if (y + 1 < h && isJump(depth[p], depth[p + w])) mark(p, p + w);
    }
  const int band = m.edgeDropPixels;
  const std::vector<uint8_t> dropped = dilate(edge, w, h, band - 1);
  std::vector<uint8_t> rim;
  if (m.flyingPixels) {
    rim = dilate(edge, w, h, band);
    for (size_t i = 0; i < n; ++i) rim[i] &= uint8_t(!dropped[i]);
  }

  // The clean surface's points in camera coordinates, for the normals.
  const bool distorted = cam.hasDistortion();
  auto point = [&](int x, int y) -> Eigen::Vector3d {
    Eigen::Vector2d xn((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy);
    if (distorted) xn = cam.undistort(xn);
    return Eigen::Vector3d(xn.x(), xn.y(), 1.0) * double(at(x, y));
  };
  auto continuous = [&](int x0, int y0, int x1, int y1) {
    if (x1 < 0 || y1 < 0 || x1 >= w || y1 >= h) return false;
    return at(x1, y1) > 0 && !isJump(at(x0, y0), at(x1, y1));
  };
  // A one-sided difference where the other side is missing or across an edge; none: no normal.
  auto difference = [&](int x, int y, int dx, int dy, Eigen::Vector3d& d) {
    const bool plus = continuous(x, y, x + dx, y + dy), minus = continuous(x, y, x - dx, y - dy);
    if (!plus && !minus) return false;
    d = (plus ? point(x + dx, y + dy) : point(x, y)) - (minus ? point(x - dx, y - dy) : point(x, y));
    return true;
  };
  const bool testIncidence = m.maxIncidenceDeg < 90;
  const double cosMax = std::cos(m.maxIncidenceDeg * kDegToRad);
  auto grazing = [&](int x, int y) {
    Eigen::Vector3d dh, dv;
    if (!difference(x, y, 1, 0, dh) || !difference(x, y, 0, 1, dv)) return false;
    const Eigen::Vector3d normal = dh.cross(dv), p = point(x, y);
    const double len = normal.norm() * p.norm();
    return len > 0 && std::abs(normal.dot(p)) < cosMax * len;
  };
  // The edge pixel nearest to a rim pixel: whose jump the flying pixel straddles.
  auto nearestEdge = [&](int x, int y) {
    size_t best = n;
    int bestD = 1 << 30;
    for (int yy = std::max(0, y - band); yy <= std::min(h - 1, y + band); ++yy)
      for (int xx = std::max(0, x - band); xx <= std::min(w - 1, x + band); ++xx) {
        const size_t q = size_t(yy) * w + xx;
        const int d = (xx - x) * (xx - x) + (yy - y) * (yy - y);
        if (edge[q] && d < bestD) bestD = d, best = q;
      }
    return best;
  };

  std::vector<float> out(n, 0);
  for (int y = 0; y < h; ++y) {
    Random rng(mixSeed(seed, kRowSalt + uint64_t(y)));
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      // Every pixel takes the same draws, so switching one effect off leaves the others' alone.
      const double uDrop = rng.uniform(), uFly = rng.uniform(), uMix = rng.uniform(), g = rng.gaussian();
      double z = depth[p];
      if (z <= 0 || dropped[p] || uDrop < m.randomDropFraction) continue;
      if (testIncidence && grazing(x, y)) continue;
      if (m.flyingPixels && rim[p] && uFly < kFlyingPixelFraction) {
        const size_t e = nearestEdge(x, y);
        if (e < n && farSide[e] > 0) z = nearSide[e] + uMix * (farSide[e] - nearSide[e]);
      }
      if (m.sigmaPerSquareMetre > 0) z += m.sigmaPerSquareMetre * z * z * g;
      if (m.quantisation > 0) z = std::round(z / m.quantisation) * m.quantisation;
      out[p] = z > 0 ? float(z) : 0.0f;
    }
  }
  return out;
}

std::vector<Camera> applyTrackingError(const std::vector<Camera>& truePath, const TrackingErrorModel& m,
                                       uint64_t seed) {
  checkModel(m);
  // Exactly the input: recomputing t from a rotated centre would change the last bits.
  if (m.driftPerMetre == 0 && m.driftDegPerMetre == 0 && m.jitter == 0 && m.jitterDeg == 0) return truePath;
  Random shape(mixSeed(seed, kDriftSalt));
  const double azimuth0 = 2 * M_PI * shape.uniform(), azimuthRate = 0.1 * shape.symmetric();
  const double elevation = 20 * kDegToRad * shape.symmetric();
  const double yawSign = shape.uniform() < 0.5 ? -1 : 1;
  const double yawPhase = 0.3 * shape.symmetric(), yawRate = 0.05 * shape.symmetric();
  const double tiltSign = shape.uniform() < 0.5 ? -1 : 1;
  const double tiltPhase = 0.3 * shape.symmetric(), tiltRate = 0.05 * shape.symmetric();
  const double tiltAxisAngle = 2 * M_PI * shape.uniform();
  const Eigen::Vector3d tiltAxis(std::cos(tiltAxisAngle), std::sin(tiltAxisAngle), 0);
  const double driftRad = m.driftDegPerMetre * kDegToRad;

  std::vector<Camera> out;
  out.reserve(truePath.size());
  double s = 0;
  for (size_t i = 0; i < truePath.size(); ++i) {
    const Camera& truth = truePath[i];
    if (i > 0) s += (truth.center() - truePath[i - 1].center()).norm();
    const Eigen::Vector3d drift =
        m.driftPerMetre * Eigen::Vector3d(std::cos(elevation) * integralCos(azimuth0, azimuthRate, s),
                                          std::cos(elevation) * integralSin(azimuth0, azimuthRate, s),
                                          std::sin(elevation) * s);
    const double yaw = yawSign * driftRad * integralCos(yawPhase, yawRate, s);
    const double tilt = tiltSign * kTiltDriftShare * driftRad * integralCos(tiltPhase, tiltRate, s);
    const Eigen::Matrix3d attitude =
        (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, tiltAxis)).toRotationMatrix();

    Random jitter(mixSeed(seed, kJitterSalt + i));
    Eigen::Vector3d dp, dr;
    for (int k = 0; k < 3; ++k) dp[k] = m.jitter * jitter.gaussian();
    for (int k = 0; k < 3; ++k) dr[k] = m.jitterDeg * kDegToRad * jitter.gaussian();

    const Eigen::Vector3d centre = truth.center() + drift + dp;
    const Eigen::Matrix3d camToWorld = rotationFromVector(dr) * attitude * truth.R.transpose();
    Camera c = truth;
    c.R = camToWorld.transpose();
    c.t = -c.R * centre;
    out.push_back(c);
  }
  return out;
}

Eigen::Isometry3d trackerFrame(const Camera& first) {
  Eigen::Vector3d x = first.R.row(2).transpose();  // the viewing direction in the world
  x.z() = 0;
  if (x.norm() < 1e-6) {
    x = -first.R.row(1).transpose();  // the image's up direction
    x.z() = 0;
  }
  if (x.norm() < 1e-12) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = z.cross(x);
  t.linear().col(2) = z;
  t.translation() = first.center();
  return t;
}

Camera expressInFrame(const Camera& cam, const Eigen::Isometry3d& frameToWorld) {
  Camera c = cam;
  c.R = cam.R * frameToWorld.linear();
  c.t = cam.R * frameToWorld.translation() + cam.t;
  return c;
}

std::vector<float> depthToMetres(const uint16_t* units, size_t count, double metresPerUnit) {
  std::vector<float> out(count);
  for (size_t i = 0; i < count; ++i) out[i] = float(units[i] * metresPerUnit);
  return out;
}

std::vector<uint16_t> depthToUnits(const std::vector<float>& metres, double metresPerUnit) {
  std::vector<uint16_t> out(metres.size(), 0);
  for (size_t i = 0; i < metres.size(); ++i)
    if (std::isfinite(metres[i]) && metres[i] > 0)
      out[i] = uint16_t(std::clamp(std::lround(metres[i] / metresPerUnit), 0L, 65535L));
  return out;
}

nlohmann::json toJson(const DepthNoiseModel& m) {
  return {{"sigma_per_square_metre", m.sigmaPerSquareMetre},
          {"quantisation", m.quantisation},
          {"edge_drop_pixels", m.edgeDropPixels},
          {"max_incidence_deg", m.maxIncidenceDeg},
          {"random_drop_fraction", m.randomDropFraction},
          {"flying_pixels", m.flyingPixels}};
}

nlohmann::json toJson(const TrackingErrorModel& m) {
  return {{"drift_per_metre", m.driftPerMetre},
          {"drift_deg_per_metre", m.driftDegPerMetre},
          {"jitter", m.jitter},
          {"jitter_deg", m.jitterDeg}};
}

}  // namespace hg

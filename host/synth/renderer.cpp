#include "host/synth/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "engine/error.h"
#include "host/common/embree_util.h"
#include "host/common/parallel_tiles.h"
#include "host/synth/textures.h"

namespace hg {

namespace {

constexpr uint32_t kTileW = 64, kTileH = 16;
constexpr float kEps = 1e-4f;

struct GeomInfo {
  SurfaceClass cls = SurfaceClass::Background;
  SurfaceStyle style;
};

// Walls of the cell as boxes just outside its bounds, with the door openings cut out.
std::vector<PolygonMesh> wallBoxes(const Scene& s) {
  const double t = 0.1;
  const Eigen::Vector3d lo = s.cell.lo, hi = s.cell.hi;
  std::vector<PolygonMesh> out;
  struct Wall {
    const char* id;
    int along;          // axis the wall runs along
    double from, to;    // extent along it
    Eigen::Vector2d across;  // [min, max] on the perpendicular axis
  };
  const Wall walls[] = {
      {"-x", 1, lo.y() - t, hi.y() + t, {lo.x() - t, lo.x()}},
      {"+x", 1, lo.y() - t, hi.y() + t, {hi.x(), hi.x() + t}},
      {"-y", 0, lo.x(), hi.x(), {lo.y() - t, lo.y()}},
      {"+y", 0, lo.x(), hi.x(), {hi.y(), hi.y() + t}},
  };
  for (const Wall& w : walls) {
    std::vector<const Door*> doors;
    for (const Door& d : s.doors)
      if (d.wall == w.id) doors.push_back(&d);
    std::sort(doors.begin(), doors.end(), [](const Door* a, const Door* b) { return a->from < b->from; });
    auto box = [&](double a0, double a1, double z0, double z1) {
      if (a1 <= a0 || z1 <= z0) return;
      Eigen::Vector3d bl, bh;
      const int across = 1 - w.along;
      bl[w.along] = a0;
      bh[w.along] = a1;
      bl[across] = w.across[0];
      bh[across] = w.across[1];
      bl.z() = z0;
      bh.z() = z1;
      out.push_back(makeBox(std::string("wall") + w.id, bl, bh));
    };
    double pos = w.from;
    for (const Door* d : doors) {
      const double d0 = std::clamp(d->from, w.from, w.to), d1 = std::clamp(d->to, w.from, w.to);
      box(pos, d0, lo.z(), hi.z());
      box(d0, d1, lo.z() + d->height, hi.z());
      pos = std::max(pos, d1);
    }
    box(pos, w.to, lo.z(), hi.z());
  }
  return out;
}

}  // namespace

struct WorkcellRenderer::Impl {
  const Scene& scene;
  int threads;
  RTCDevice device = nullptr;
  RTCScene all = nullptr, robotOnly = nullptr, staticOnly = nullptr;
  std::vector<GeomInfo> info;  // by geometry id in `all`
  // The robot's world vertices, shared by its geometries in `all` and `robotOnly`.
  RTCGeometry robotGeoms[2] = {nullptr, nullptr};
  size_t robotVertexCount = 0;
  RTCGeometry peopleGeom = nullptr;
  std::vector<BodyCapsule> people;
  uint32_t frame = std::numeric_limits<uint32_t>::max();
  mutable std::atomic<uint64_t> rays{0};

  Impl(const Scene& s, int t) : scene(s), threads(defaultThreads(t)) {
    device = newEmbreeDevice();
    all = rtcNewScene(device);
    robotOnly = rtcNewScene(device);
    staticOnly = rtcNewScene(device);
    for (RTCScene sc : {all, robotOnly, staticOnly}) rtcSetSceneBuildQuality(sc, RTC_BUILD_QUALITY_HIGH);

    const Eigen::Vector3d lo = s.cell.lo, hi = s.cell.hi, ext = hi - lo;
    SurfaceStyle backdrop{{0.22f, 0.22f, 0.24f}, Texture::Flat, 1.0f, {}};
    addMesh(all, makeBox("floor", {lo.x() - 0.1, lo.y() - 0.1, lo.z() - 0.05}, {hi.x() + 0.1, hi.y() + 0.1, lo.z()}).triangulate(),
            {SurfaceClass::Background, s.floor});
    for (const auto& w : wallBoxes(s)) addMesh(all, w.triangulate(), {SurfaceClass::Background, s.walls});
    // Far surroundings: what a camera sees through a door or above the walls. Its floor lies a
    // hair below the cell floor so the two never fight.
    const Eigen::Vector3d farLo(lo.x() - 1.5 * ext.x(), lo.y() - 1.5 * ext.y(), lo.z() - 0.002);
    addMesh(all, makeBox("surroundings", farLo, hi + 1.5 * ext).triangulate(),
            {SurfaceClass::Background, backdrop});
    for (const auto& o : s.statics) {
      const TriangleMesh m = o.mesh.triangulate();
      addMesh(all, m, {SurfaceClass::Static, o.style});
      addMesh(staticOnly, m, {SurfaceClass::Static, o.style});
    }
    const TriangleMesh robot = s.robot.worldMesh(s.jointsAt(0));
    robotVertexCount = robot.vertices.size();
    robotGeoms[0] = addMesh(all, robot, {SurfaceClass::Robot, {s.robot.color, Texture::Flat, 1.0f, {}}}, true);
    robotGeoms[1] = addMesh(robotOnly, robot, {SurfaceClass::Robot, {}}, true);
    people = s.peopleAt(0);
    if (!people.empty()) {
      peopleGeom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(peopleGeom, unsigned(people.size()));
      rtcSetGeometryUserData(peopleGeom, this);
      rtcSetGeometryBoundsFunction(peopleGeom, &capsuleBounds, nullptr);
      rtcSetGeometryIntersectFunction(peopleGeom, &capsuleIntersect);
      rtcSetGeometryOccludedFunction(peopleGeom, &capsuleOccluded);
      rtcCommitGeometry(peopleGeom);
      const unsigned id = rtcAttachGeometry(all, peopleGeom);
      setInfo(id, {SurfaceClass::Person, {}});
    }
    rtcCommitScene(staticOnly);
    setFrame(0);
  }

  ~Impl() {
    for (RTCGeometry g : robotGeoms)
      if (g) rtcReleaseGeometry(g);
    if (peopleGeom) rtcReleaseGeometry(peopleGeom);
    for (RTCScene sc : {all, robotOnly, staticOnly})
      if (sc) rtcReleaseScene(sc);
    if (device) rtcReleaseDevice(device);
  }

  void setInfo(unsigned id, const GeomInfo& gi) {
    if (info.size() <= id) info.resize(id + 1);
    info[id] = gi;
  }

  RTCGeometry addMesh(RTCScene sc, const TriangleMesh& m, const GeomInfo& gi, bool keep = false) {
    RTCGeometry g = newTriangleGeometry(device, m);
    const unsigned id = rtcAttachGeometry(sc, g);
    if (sc == all) setInfo(id, gi);
    if (!keep) rtcReleaseGeometry(g);
    return keep ? g : nullptr;
  }

  void setFrame(uint32_t f) {
    if (f == frame) return;
    pose(scene.time(f), scene.jointsAt(f));
    frame = f;
  }

  void pose(double t, const std::vector<double>& q) {
    frame = UINT32_MAX;
    const TriangleMesh robot = scene.robot.worldMesh(q);
    if (robot.vertices.size() != robotVertexCount) throw DeviceError("robot mesh changed topology");
    for (RTCGeometry g : robotGeoms) updateTriangleVertices(g, robot);
    if (peopleGeom) {
      people = scene.peopleAtTime(t);
      rtcCommitGeometry(peopleGeom);
    }
    rtcCommitScene(all);
    rtcCommitScene(robotOnly);
  }

  static void capsuleBounds(const RTCBoundsFunctionArguments* args) {
    const auto* self = static_cast<const Impl*>(args->geometryUserPtr);
    const Capsule& c = self->people[args->primID].capsule;
    RTCBounds* b = args->bounds_o;
    const Eigen::Vector3d lo = c.a.cwiseMin(c.b).array() - c.radius, hi = c.a.cwiseMax(c.b).array() + c.radius;
    b->lower_x = float(lo.x()); b->lower_y = float(lo.y()); b->lower_z = float(lo.z());
    b->upper_x = float(hi.x()); b->upper_y = float(hi.y()); b->upper_z = float(hi.z());
  }

  // Ray parameter of the capsule entry in Embree's (possibly unnormalized) ray units, or < 0.
  static double capsuleHit(const Impl* self, unsigned prim, const RTCRay& ray) {
    const Eigen::Vector3d o(ray.org_x, ray.org_y, ray.org_z), d(ray.dir_x, ray.dir_y, ray.dir_z);
    const double len = d.norm();
    if (len == 0) return -1;
    const double t = intersectCapsule(self->people[prim].capsule, o, d / len, ray.tnear * len, ray.tfar * len);
    return t < 0 ? -1 : t / len;
  }

  static void capsuleIntersect(const RTCIntersectFunctionNArguments* args) {
    if (args->N != 1 || !args->valid[0]) return;
    const auto* self = static_cast<const Impl*>(args->geometryUserPtr);
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
    const double t = capsuleHit(self, args->primID, rh->ray);
    if (t < 0) return;
    rh->ray.tfar = float(t);
    const Capsule& c = self->people[args->primID].capsule;
    const Eigen::Vector3d p = Eigen::Vector3d(rh->ray.org_x, rh->ray.org_y, rh->ray.org_z) +
                              t * Eigen::Vector3d(rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z);
    const Eigen::Vector3d ab = c.b - c.a;
    const double s = ab.squaredNorm() > 0 ? std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector3d n = p - (c.a + s * ab);
    rh->hit.Ng_x = float(n.x());
    rh->hit.Ng_y = float(n.y());
    rh->hit.Ng_z = float(n.z());
    rh->hit.u = rh->hit.v = 0;
    rh->hit.primID = args->primID;
    rh->hit.geomID = args->geomID;
    rh->hit.instID[0] = args->context->instID[0];
  }

  static void capsuleOccluded(const RTCOccludedFunctionNArguments* args) {
    if (args->N != 1 || !args->valid[0]) return;
    const auto* self = static_cast<const Impl*>(args->geometryUserPtr);
    auto* ray = reinterpret_cast<RTCRay*>(args->ray);
    if (capsuleHit(self, args->primID, *ray) >= 0) ray->tfar = -std::numeric_limits<float>::infinity();
  }

  // Runs fn(x0, y0, x1, y1, rayCount&) over tiles of the image on `threads` threads.
  template <class Fn>
  void forTiles(uint32_t w, uint32_t h, Fn&& fn) const {
    parallelTiles(0, 0, w, h, kTileW, kTileH, threads, &rays, fn);
  }

};

WorkcellRenderer::WorkcellRenderer(const Scene& scene, int threads)
    : impl_(std::make_unique<Impl>(scene, threads)) {}
WorkcellRenderer::~WorkcellRenderer() = default;
void WorkcellRenderer::setFrame(uint32_t frame) { impl_->setFrame(frame); }
void WorkcellRenderer::setState(double time, const std::vector<double>& q) { impl_->pose(time, q); }
uint32_t WorkcellRenderer::frame() const { return impl_->frame; }
uint64_t WorkcellRenderer::raysCast() const { return impl_->rays.load(); }

CameraImage WorkcellRenderer::render(uint32_t index) const {
  const Impl& I = *impl_;
  const Scene& s = I.scene;
  if (index >= s.cameras.size()) throw InputError("camera index " + std::to_string(index) + " out of range");
  const Camera& cam = s.cameras[index];
  const uint32_t W = cam.width, H = cam.height;
  CameraImage out;
  out.rgb = RgbImage(W, H);
  out.person.assign(size_t(W) * H, 0);
  out.robot.assign(size_t(W) * H, 0);
  out.statics.assign(size_t(W) * H, 0);
  out.depthMm.assign(size_t(W) * H, 0);

  // Slow drifts: the lamp's brightness, the ambient light's warmth, and each camera's
  // per-channel gain (auto white balance wandering), all smooth in time.
  const double t = s.time(I.frame);
  const double lampGain = s.light.lampOn(t) ? s.light.intensity * (1 + s.light.drift * std::sin(2 * M_PI * t / s.light.driftPeriod)) : 0.0;
  const double warm = 0.5 * s.light.drift * std::sin(2 * M_PI * t / (1.7 * s.light.driftPeriod) + 1.0);
  const Eigen::Vector3f ambient = float(s.light.ambient) * Eigen::Vector3f(float(1 + warm), 1.0f, float(1 - warm));
  const Eigen::Vector3f lamp = float(lampGain) * Eigen::Vector3f(1.0f, 0.97f, 0.92f);
  Eigen::Vector3f gain;
  for (int ch = 0; ch < 3; ++ch) {
    const double phase = 2 * M_PI * double(mix64(s.seed ^ (uint64_t(index) << 8) ^ uint64_t(ch)) >> 11) / double(1ull << 53);
    gain[ch] = float(1 + s.sensor.colorDrift * std::sin(2 * M_PI * t / s.sensor.driftPeriod + phase));
  }
  const Eigen::Vector3f centre = cam.center().cast<float>();
  const Eigen::Vector3f zAxis = cam.R.row(2).transpose().cast<float>();
  const Eigen::Vector3f lightPos = s.light.position.cast<float>();
  const float sigma = float(s.sensor.noiseSigma);
  const uint64_t noiseSeed = mix64(s.seed * 0x9e37ull + index) ^ (uint64_t(I.frame) << 32);
  constexpr float inf = std::numeric_limits<float>::infinity();

  I.forTiles(W, H, [&](uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, uint64_t& nrays) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = x0; x < x1; ++x) {
        const size_t i = size_t(y) * W + x;
        const Eigen::Vector3f dir = cam.rayDirection(x, y).cast<float>();
        RTCRayHit rh = makeRayHit(centre, dir, 0.0f, std::numeric_limits<float>::infinity());
        rtcIntersect1(I.all, &ctx, &rh);
        ++nrays;
        Eigen::Vector3f color = Eigen::Vector3f::Zero();
        SurfaceClass cls = SurfaceClass::Background;
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
          const GeomInfo& gi = I.info[rh.hit.geomID];
          cls = gi.cls;
          const Eigen::Vector3f p = centre + rh.ray.tfar * dir;
          Eigen::Vector3f n = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
          if (n.dot(dir) > 0) n = -n;
          const double depth = 1000.0 * rh.ray.tfar * dir.dot(zAxis);
          out.depthMm[i] = uint16_t(std::clamp(std::lround(depth), 1L, 65535L));
          Eigen::Vector3f base;
          if (cls == SurfaceClass::Person) base = I.people[rh.hit.primID].color;
          else base = albedo(gi.style, p, n, s.seed + rh.hit.geomID * 131, t);
          const Eigen::Vector3f toLight = lightPos - p;
          const float dist = toLight.norm();
          const Eigen::Vector3f l = toLight / dist;
          float direct = std::max(0.0f, n.dot(l));
          if (direct > 0) {
            ++nrays;
            if (rayOccluded(I.all, p + kEps * n, l, kEps, dist - 2 * kEps)) direct = 0;
          }
          const float falloff = 1.0f / (1.0f + 0.08f * dist * dist);
          color = base.cwiseProduct(ambient + lamp * (direct * falloff * 1.6f));
        }
        // The floor, walls and surroundings enclose everything else, so when they are the first
        // hit nothing lies further along the ray; otherwise only the stretch beyond the first
        // hit needs testing for the robot and the static obstacles.
        if (cls == SurfaceClass::Person) out.person[i] = 255;
        if (cls == SurfaceClass::Robot) out.robot[i] = 255;
        if (cls == SurfaceClass::Static) out.statics[i] = 255;
        if (cls == SurfaceClass::Person || cls == SurfaceClass::Static) {
          ++nrays;
          if (rayOccluded(I.robotOnly, centre, dir, rh.ray.tfar, inf)) out.robot[i] = 255;
        }
        if (cls == SurfaceClass::Person || cls == SurfaceClass::Robot) {
          ++nrays;
          if (rayOccluded(I.staticOnly, centre, dir, rh.ray.tfar, inf)) out.statics[i] = 255;
        }
        // Sensor noise: an Irwin-Hall sum of four uniforms per channel (near-Gaussian, unit
        // variance after scaling), from a hash of seed, camera, frame and pixel.
        const uint64_t h0 = mix64(noiseSeed ^ (uint64_t(i) * 0x2545f4914f6cdd1dull));
        const uint64_t h1 = mix64(h0 ^ 0x632be59bd9b4e019ull);
        uint8_t* px = &out.rgb.rgb[i * 3];
        for (int ch = 0; ch < 3; ++ch) {
          const uint64_t bits = (ch == 0 ? h0 : ch == 1 ? (h0 >> 40) | (h1 << 24) : h1 >> 16);
          float u = 0;
          for (int k = 0; k < 4; ++k) u += float((bits >> (10 * k)) & 1023) * (1.0f / 1024.0f);
          const float noise = (u - 2.0f) * 1.7320508f * sigma;
          const float v = std::clamp(255.0f * color[ch] * gain[ch] + noise, 0.0f, 255.0f);
          px[ch] = uint8_t(v + 0.5f);  // v >= 0, so truncation after +0.5 rounds
        }
      }
  });
  return out;
}

std::vector<uint16_t> WorkcellRenderer::renderDepth(const Camera& cam) const {
  const Impl& I = *impl_;
  std::vector<uint16_t> depth(size_t(cam.width) * cam.height, 0);
  const Eigen::Vector3f centre = cam.center().cast<float>();
  const Eigen::Vector3f zAxis = cam.R.row(2).transpose().cast<float>();
  I.forTiles(cam.width, cam.height, [&](uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, uint64_t& nrays) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = x0; x < x1; ++x) {
        const Eigen::Vector3f dir = cam.rayDirection(x, y).cast<float>();
        RTCRayHit rh = makeRayHit(centre, dir, 0.0f, std::numeric_limits<float>::infinity());
        rtcIntersect1(I.all, &ctx, &rh);
        ++nrays;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        const double d = 1000.0 * rh.ray.tfar * dir.dot(zAxis);
        depth[size_t(y) * cam.width + x] = uint16_t(std::clamp(std::lround(d), 1L, 65535L));
      }
  });
  return depth;
}

}  // namespace hg

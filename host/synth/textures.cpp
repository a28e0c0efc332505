#include "host/synth/textures.h"

#include <cmath>

namespace hg {

namespace {

float latticeValue(int x, int y, int z, uint64_t seed) {
  const uint64_t h = mix64(seed ^ (uint64_t(uint32_t(x)) * 0x8da6b343ull) ^
                           (uint64_t(uint32_t(y)) * 0xd8163841ull << 1) ^
                           (uint64_t(uint32_t(z)) * 0xcb1ab31full << 2));
  return float(h >> 40) * (1.0f / 16777216.0f);
}

float smooth(float t) { return t * t * (3 - 2 * t); }

}  // namespace

float valueNoise(const Eigen::Vector3f& p, uint64_t seed) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int x = int(fx), y = int(fy), z = int(fz);
  const float tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  float c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const float a = latticeValue(x, y + dy, z + dz, seed), b = latticeValue(x + 1, y + dy, z + dz, seed);
      c[dz][dy] = a + tx * (b - a);
    }
  const float c0 = c[0][0] + ty * (c[0][1] - c[0][0]), c1 = c[1][0] + ty * (c[1][1] - c[1][0]);
  return c0 + tz * (c1 - c0);
}

float fbm(const Eigen::Vector3f& p, uint64_t seed) {
  return 0.5f * valueNoise(p, seed) + 0.3f * valueNoise(2.03f * p, seed + 1) +
         0.2f * valueNoise(4.01f * p, seed + 2);
}

Eigen::Vector3f swayed(const Sway& sway, const Eigen::Vector3f& p, const Eigen::Vector3f& n, double t) {
  if (sway.amplitude <= 0) return p;
  // The horizontal direction in the surface: along x on a floor or table top, else across the
  // normal's horizontal part.
  Eigen::Vector3f along(1, 0, 0);
  if (std::abs(n.z()) <= 0.5f) along = Eigen::Vector3f(-n.y(), n.x(), 0).normalized();
  double phase = t / sway.period;
  if (sway.wavelength > 0) phase += double(along.dot(p)) / sway.wavelength;
  return p + float(sway.amplitude * std::sin(2 * M_PI * phase)) * along;
}

Eigen::Vector3f albedo(const SurfaceStyle& style, const Eigen::Vector3f& world,
                       const Eigen::Vector3f& n, uint64_t seed, double t) {
  const Eigen::Vector3f p = swayed(style.sway, world, n, t);
  const float s = style.scale;
  switch (style.texture) {
    case Texture::Flat:
      return style.color * (0.96f + 0.08f * valueNoise(p * (8 / s), seed));
    case Texture::Tiles: {
      // Square tiles on the plane the normal faces, each a slightly different shade, grout
      // lines between them, and fine mottling.
      const bool horizontal = std::abs(n.z()) > 0.5f;
      const float u = (horizontal || std::abs(n.y()) > std::abs(n.x()) ? p.x() : p.y()) / s;
      const float v = (horizontal ? p.y() : p.z()) / s;
      const float fu = u - std::floor(u), fv = v - std::floor(v);
      if (fu < 0.025f || fu > 0.975f || fv < 0.025f || fv > 0.975f) return style.color * 0.55f;
      const uint64_t tile = mix64(seed ^ (uint64_t(uint32_t(int(std::floor(u)))) << 32) ^
                                  uint32_t(int(std::floor(v))));
      const float shade = 0.88f + 0.24f * float(tile >> 40) * (1.0f / 16777216.0f);
      return style.color * shade * (0.94f + 0.12f * fbm(p * (6 / s), seed + 7));
    }
    case Texture::Plaster: {
      // Mottled plaster with a dark skirting board and a coloured band: the background has
      // structure at several scales, as real walls do.
      if (p.z() < 0.12f) return Eigen::Vector3f(0.30f, 0.28f, 0.26f) * (0.9f + 0.2f * valueNoise(p * 20, seed));
      if (p.z() > 1.15f && p.z() < 1.25f) return Eigen::Vector3f(0.55f, 0.28f, 0.22f);
      const float panel = 0.97f + 0.06f * float(int(std::floor((p.x() + p.y()) / 1.0f)) & 1);
      return style.color * panel * (0.86f + 0.28f * fbm(p / s, seed + 3));
    }
    case Texture::Wood: {
      const float grain = std::sin((p.x() + 0.7f * p.y() + 0.3f * p.z()) * 60 / s * 0.1f +
                                   8 * valueNoise(p * (3 / s), seed + 5));
      return style.color * (0.85f + 0.12f * grain + 0.06f * valueNoise(p * 30, seed + 6));
    }
    case Texture::Foliage: {
      // Leaves and the gaps between them: noise thresholded into bright and deep-shadowed
      // patches with soft edges a few millimetres wide, contrast at every scale the noise has.
      const float v = fbm(p * (1 / s), seed + 9);
      const float edge = std::clamp((v - 0.5f) * 12 + 0.5f, 0.0f, 1.0f);
      const float leaf = 0.25f + 0.9f * edge;
      return style.color * leaf * (0.9f + 0.2f * valueNoise(p * (5 / s), seed + 10));
    }
  }
  return style.color;
}

}  // namespace hg

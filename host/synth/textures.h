#pragma once
// Procedural surface textures and the counter-based random numbers behind them and the sensor
// noise: every value is a pure function of (seed, position or pixel), so images are identical
// whatever the tile order or thread count.
#include <Eigen/Core>
#include <cstdint>

#include "host/synth/scene.h"

namespace hg {

inline uint64_t mix64(uint64_t x) {  // splitmix64 finalizer
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Smooth value noise in [0, 1] on an integer lattice, and a three-octave sum of it.
float valueNoise(const Eigen::Vector3f& p, uint64_t seed);
float fbm(const Eigen::Vector3f& p, uint64_t seed);

// Albedo of a surface of the given style at world point p (normal n picks the texture plane) at
// time t seconds (only a swaying style depends on it).
Eigen::Vector3f albedo(const SurfaceStyle& style, const Eigen::Vector3f& p,
                       const Eigen::Vector3f& n, uint64_t seed, double t = 0);
// Where the texture of a swaying style is looked up for world point p at time t.
Eigen::Vector3f swayed(const Sway& sway, const Eigen::Vector3f& p, const Eigen::Vector3f& n, double t);

}  // namespace hg

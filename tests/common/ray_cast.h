// Pieces of the ray-cast test scenes (textured boxes and walls seen by a pinhole camera).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

namespace dymslam::test {

// Smooth value noise on a 2 cm lattice (trilinear), 0..255.
inline double valueNoise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const Eigen::Vector3d q = p / 0.02;
  const Eigen::Vector3d f(std::floor(q.x()), std::floor(q.y()), std::floor(q.z()));
  const Eigen::Vector3d t = q - f;
  auto lattice = [&](int x, int y, int z) {
    std::uint32_t h = seed ^ (static_cast<std::uint32_t>(x) * 73856093u) ^ (static_cast<std::uint32_t>(y) * 19349663u) ^
                      (static_cast<std::uint32_t>(z) * 83492791u);
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return static_cast<double>(h % 256u);
  };
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) * (dz ? t.z() : 1 - t.z());
    v += w * lattice(static_cast<int>(f.x()) + dx, static_cast<int>(f.y()) + dy, static_cast<int>(f.z()) + dz);
  }
  return v;
}

// Ray (origin o, direction d) against the axis-aligned box [lo, hi]: the entry distance.
inline std::optional<double> hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                                    const Eigen::Vector3d& hi) {
  double t0 = 0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    const double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    t0 = std::max(t0, std::min(a, b));
    t1 = std::min(t1, std::max(a, b));
  }
  if (t0 > t1 || t0 <= 0) return std::nullopt;
  return t0;
}

}  // namespace dymslam::test

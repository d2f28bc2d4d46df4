#include "icv/demo/noise.hpp"

#include <cmath>

namespace icv_demo {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double lattice(std::uint64_t seed, std::int64_t ix, std::int64_t iy) {
  // Two rounds of hashing so that neighbouring cells (ix, iy) and (ix, iy + 1) are unrelated.
  const std::uint64_t h = mix64(
      seed ^ mix64(static_cast<std::uint64_t>(ix) * 0x632BE59BD9B4E019ULL + static_cast<std::uint64_t>(iy)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;  // top 53 bits: exact doubles in [0, 1)
}

double value_noise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  // Smoothstep weights: continuous first derivative, so no visible grid creases.
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = lattice(seed, ix, iy), b = lattice(seed, ix + 1, iy);
  const double c = lattice(seed, ix, iy + 1), d = lattice(seed, ix + 1, iy + 1);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

double fbm(std::uint64_t seed, double x, double y, int octaves) {
  double sum = 0.0, amplitude = 1.0, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * value_noise(seed + static_cast<std::uint64_t>(o), x, y);
    norm += amplitude;
    amplitude *= 0.5;
    x *= 2.03;  // not exactly 2, so octaves' lattices do not line up
    y *= 2.03;
  }
  return sum / norm;
}

}  // namespace icv_demo

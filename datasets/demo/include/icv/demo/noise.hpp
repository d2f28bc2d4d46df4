// Hash-based value noise for the demo scene's procedural textures (wood grain, plaster, surface
// grime). Stateless: a texture is a pure function of (seed, position), so rendering order and
// supersampling do not change it, and no generator state has to be threaded through the renderer.
#pragma once

#include <cstdint>

namespace icv_demo {

// splitmix64 finaliser: a cheap, well-mixed 64-bit hash (also used to derive per-image seeds).
std::uint64_t mix64(std::uint64_t x);

// A pseudo-random value in [0, 1) for an integer lattice point.
double lattice(std::uint64_t seed, std::int64_t ix, std::int64_t iy);

// Smoothly interpolated lattice values, in [0, 1).
double value_noise(std::uint64_t seed, double x, double y);

// Fractal sum of `octaves` value-noise layers, normalised to [0, 1).
double fbm(std::uint64_t seed, double x, double y, int octaves);

}  // namespace icv_demo

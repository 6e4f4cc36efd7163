// The particle integrator's first half step over flat arrays, written for the vectoriser (world/integrate.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "pavedem/particles/particles.hpp"

namespace pavedem {

/// For particles [begin, end): v += h F / m, omega += h T / I (spheres), x += dt v, q = rotation(dt omega) q,
/// normalised. Returns the largest squared distance of a particle from its position in `x_ref`.
double kick_drift_range(Particles& p, const Vec3* x_ref, std::size_t begin, std::size_t end, double h, double dt);

/// |v + h F / m|^2 of particle p from flat arrays: the squared speed the next kick_drift_range() gives it, by the
/// same operations (next_speed2_max() is this in a vectorised loop).
inline double next_speed2(const double* __restrict V, const double* __restrict F, const double* __restrict M,
                          std::size_t p, double h) {
  const double km = h / M[p];
  const double vx = V[3 * p] + km * F[3 * p], vy = V[3 * p + 1] + km * F[3 * p + 1],
               vz = V[3 * p + 2] + km * F[3 * p + 2];
  return vx * vx + vy * vy + vz * vz;
}

/// The largest |v + h F / m|^2 over particles [begin, end): the squared speed the next kick_drift_range() gives
/// them, by the same operations. With `first_i`, only the particles p with first_i[p] >= from count.
double next_speed2_max(const Particles& p, std::size_t begin, std::size_t end, double h,
                       const std::uint32_t* first_i = nullptr, std::uint32_t from = 0);

/// The largest squared distance of a particle from its position in `x_ref`, by kick_drift_range()'s operations.
double displacement2_max(const Particles& p, const Vec3* x_ref);

}  // namespace pavedem

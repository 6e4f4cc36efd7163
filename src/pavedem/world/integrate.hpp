// The particle integrator's first half step over flat arrays, written for the vectoriser (world/integrate.cpp).
#pragma once

#include <cstddef>

#include "pavedem/particles/particles.hpp"

namespace pavedem {

/// For particles [begin, end): v += h F / m, omega += h T / I (spheres), x += dt v, q = rotation(dt omega) q,
/// normalised. Returns the largest squared distance of a particle from its position in `x_ref`.
double kick_drift_range(Particles& p, const Vec3* x_ref, std::size_t begin, std::size_t end, double h, double dt);

}  // namespace pavedem

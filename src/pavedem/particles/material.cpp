#include "pavedem/particles/material.hpp"

#include <cmath>

#include "pavedem/core/types.hpp"

namespace pavedem {

double rayleigh_time(const Material& m, double radius) {
  return kPi * radius * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace pavedem

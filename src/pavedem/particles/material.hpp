// Bulk material of particles and walls.
#pragma once

#include <string>
#include <vector>

namespace pavedem {

struct Material {
  std::string name;
  double density = 0.0;         ///< kg/m^3
  double youngs_modulus = 0.0;  ///< Pa
  double poisson_ratio = 0.0;   ///< -

  /// Shear modulus G = E / (2 (1 + nu)), Pa.
  double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

/// Effective contact moduli of two materials (shared/reference/physics.md, "Effective properties").
inline double effective_youngs(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}
inline double effective_shear(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

/// Rayleigh time of a sphere of radius r (s): pi r sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleigh_time(const Material& m, double radius);

}  // namespace pavedem

// Shared sub-model: a tangential spring on the accumulated tangential displacement with a viscous dashpot and a
// Coulomb cap (shared/reference/physics.md). Used by every law that has sliding friction.
#pragma once

#include <cmath>

#include "pavedem/core/types.hpp"

namespace pavedem {

/// Updates the tangential displacement `xi` (3 doubles, world frame, m) and returns the tangential force on i.
///   kt: tangential stiffness (N/m), ct: tangential damping (N s/m), cap: mu |F_n| (N).
/// `xi` is first rotated into the current tangent plane (keeping its length), then incremented by v_t dt.
/// When the trial force exceeds the cap, the force is scaled to the cap and xi reset to match (sliding).
/// `energy` receives the elastic energy 0.5 kt |xi|^2.
[[gnu::always_inline]] inline Vec3 tangential_force(const Vec3& n, const Vec3& v_rel, double kt, double ct, double cap, double dt,
                             double* xi_store, double& energy) {
  Vec3 xi(xi_store[0], xi_store[1], xi_store[2]);
  const Vec3 vt = v_rel - n * n.dot(v_rel);
  // Rotate the stored displacement into the tangent plane of the current normal, keeping its magnitude.
  const double len0 = xi.squaredNorm();
  if (len0 > 0.0) {
    xi -= n * n.dot(xi);
    const double len1 = xi.squaredNorm();
    if (len1 > 0.0) xi *= std::sqrt(len0 / len1);
  }
  xi += vt * dt;
  Vec3 ft = -kt * xi - ct * vt;
  const double ft2 = ft.squaredNorm();
  if (ft2 > cap * cap) {
    ft *= (ft2 > 0.0 ? cap / std::sqrt(ft2) : 0.0);
    xi = kt > 0.0 ? Vec3(-(ft + ct * vt) / kt) : Vec3(Vec3::Zero());
  }
  xi_store[0] = xi.x();
  xi_store[1] = xi.y();
  xi_store[2] = xi.z();
  energy = 0.5 * kt * xi.squaredNorm();
  return ft;
}

}  // namespace pavedem

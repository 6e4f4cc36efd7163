// The particle-wall contact loop, written once and instantiated per law so that the law's force is inlined, as
// pair_loop() (contact/pair_kernel.hpp) is for particle pairs. Geometry from Wall::probe(), the wall's velocity at
// the contact point from its rigid motion; conventions of docs/architecture.md.
#pragma once

#include <algorithm>

#include "pavedem/contact/law.hpp"
#include "pavedem/geometry/wall.hpp"

namespace pavedem {

/// Wall contact k of `b` out of reach: cleared once (history and results zero, state 0); a clean one costs nothing.
inline void clear_wall_contact(const WallBatch& b, std::size_t k) {
  if (!b.active[k]) return;
  std::fill_n(b.history + k * b.stride, b.stride, 0.0);
  b.force[k].setZero();
  b.torque_i[k].setZero();
  b.torque_j[k].setZero();
  b.normal_force[k] = b.stiffness[k] = b.damping[k] = b.energy[k] = 0.0;
  b.active[k] = 0;
}

/// Evaluates wall contacts [begin, end) of `b` with `eval(kinematics, history, result)`. `reach` is the law's reach().
template <class Eval>
inline void wall_loop(const WallBatch& b, std::size_t begin, std::size_t end, double reach, Eval&& eval) {
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = b.i[k];
    const Wall& w = b.walls[b.wall[k]];
    double* hist = b.history + k * b.stride;
    ContactKinematics kin;
    const double ri = b.radius[i];
    if (!w.probe(b.x[i], ri, reach, kin.overlap, kin.normal)) {
      clear_wall_contact(b, k);
      continue;
    }
    const double li = ri - 0.5 * kin.overlap;
    const Vec3 cp = b.x[i] + li * kin.normal;  // contact point
    kin.rel_velocity = b.v[i] + b.omega[i].cross(li * kin.normal) - w.velocity_at(cp);
    kin.rel_omega = b.omega[i] - w.omega;
    kin.radius_eff = ri;
    kin.mass_eff = b.mass[i];
    kin.dt = b.dt;
    ContactResult res;
    eval(kin, hist, res);
    b.force[k] = res.force;
    b.torque_i[k] = li * kin.normal.cross(res.force) + res.torque;
    b.torque_j[k] = (cp - w.point).cross(-res.force) - res.torque;
    b.normal_force[k] = res.normal_force;
    b.stiffness[k] = res.stiffness;
    b.damping[k] = res.damping;
    b.energy[k] = res.energy;
    b.active[k] = res.active ? 1 : 2;
  }
}

}  // namespace pavedem

// The particle-particle contact loop, written once and instantiated per law so that the law's force is inlined.
// Geometry and kinematics follow the conventions of docs/architecture.md.
#pragma once

#include <algorithm>
#include <cmath>

#include "pavedem/contact/law.hpp"
#include "pavedem/contact/wall_kernel.hpp"

namespace pavedem {

/// Evaluates contacts [begin, end) of `b` with `eval(kinematics, history, result)`. `reach` is the law's reach().
template <class Eval>
inline void pair_loop(const PairBatch& b, std::size_t begin, std::size_t end, double reach, Eval&& eval) {
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    const Vec3 d = b.x[j] - b.x[i];
    const double ri = b.radius[i], rj = b.radius[j];
    const double cut = ri + rj + reach;
    const double dist2 = d.squaredNorm();
    if (dist2 >= cut * cut) {
      // Out of reach: clear the contact once; a clean one costs nothing more.
      if (b.active[k]) {
        std::fill_n(b.history + k * b.stride, b.stride, 0.0);
        b.force[k].setZero();
        b.torque_i[k].setZero();
        b.torque_j[k].setZero();
        b.normal_force[k] = b.energy[k] = 0.0;
        if (b.stiffness) b.stiffness[k] = b.damping[k] = 0.0;
        b.active[k] = 0;
      }
      continue;
    }
    const double dist = std::sqrt(dist2);
    ContactKinematics kin;
    kin.normal = d * (1.0 / dist);
    kin.overlap = ri + rj - dist;
    const double li = ri - 0.5 * kin.overlap, lj = rj - 0.5 * kin.overlap;  // lever arms to the contact point
    kin.rel_velocity = (b.v[i] + b.omega[i].cross(li * kin.normal)) - (b.v[j] - b.omega[j].cross(lj * kin.normal));
    kin.rel_omega = b.omega[i] - b.omega[j];
    kin.radius_eff = reduced(ri, rj);
    kin.mass_eff = reduced(b.mass[i], b.mass[j]);
    kin.dt = b.dt;
    ContactResult res;
    eval(kin, b.history + k * b.stride, res);
    const Vec3 arm_f = kin.normal.cross(res.force);
    b.force[k] = res.force;
    b.torque_i[k] = li * arm_f + res.torque;
    b.torque_j[k] = lj * arm_f - res.torque;
    b.normal_force[k] = res.normal_force;
    if (b.stiffness) {
      b.stiffness[k] = res.stiffness;
      b.damping[k] = res.damping;
    }
    b.energy[k] = res.energy;
    b.active[k] = res.active ? 1 : 2;
  }
}

/// Base for laws with a non-virtual, inlinable `void evaluate(const ContactKinematics&, double*, ContactResult&)
/// const`: provides compute(), and a pair_batch() and a wall_batch() with evaluate() inlined into the loop.
template <class Derived>
class ContactLawImpl : public ContactLaw {
 public:
  void compute(const ContactKinematics& k, double* history, ContactResult& out) const override {
    static_cast<const Derived*>(this)->evaluate(k, history, out);
  }
  void pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const override {
    const Derived& law = *static_cast<const Derived*>(this);
    pair_loop(b, begin, end, law.reach(),
              [&law](const ContactKinematics& k, double* h, ContactResult& r) { law.evaluate(k, h, r); });
  }
  void wall_batch(const WallBatch& b, std::size_t begin, std::size_t end) const override {
    const Derived& law = *static_cast<const Derived*>(this);
    wall_loop(b, begin, end, law.reach(),
              [&law](const ContactKinematics& k, double* h, ContactResult& r) { law.evaluate(k, h, r); });
  }
};

}  // namespace pavedem

#include "pavedem/contact/linear.hpp"

#include <cmath>

#include "pavedem/contact/tangential.hpp"

namespace pavedem {

LinearLaw::LinearLaw(const Params& p) : p_(p), zeta_(linear_damping_ratio(p.restitution, p.restitution_model)) {}

double LinearLaw::critical_time_step(const Material&, double, double mass) const { return std::sqrt(mass / p_.kn); }

void LinearLaw::compute(const ContactKinematics& k, double* h, ContactResult& out) const {
  if (k.overlap <= 0.0) {
    h[0] = h[1] = h[2] = 0.0;
    out = ContactResult{};
    return;
  }
  const double vn = k.normal.dot(k.rel_velocity);  // > 0 approaching
  const double cn = 2.0 * zeta_ * std::sqrt(k.mass_eff * p_.kn);
  double fn = p_.kn * k.overlap + cn * vn;
  if (fn < 0.0) fn = 0.0;  // no tension
  const double ct = 2.0 * zeta_ * std::sqrt(k.mass_eff * p_.kt);
  double et = 0.0;
  const Vec3 ft = tangential_force(k.normal, k.rel_velocity, p_.kt, ct, p_.friction * fn, k.dt, h, et);
  out.force = -fn * k.normal + ft;
  out.torque = Vec3::Zero();
  out.normal_force = fn;
  out.stiffness = p_.kn;
  out.damping = cn;
  out.energy = 0.5 * p_.kn * k.overlap * k.overlap + et;
  out.active = true;
}

}  // namespace pavedem

#include "pavedem/contact/hertz_mindlin.hpp"

#include <cmath>

#include "pavedem/contact/tangential.hpp"

namespace pavedem {

HertzMindlinLaw::HertzMindlinLaw(const Params& p)
    : p_(p), damp_(hertz_damping_coefficient(p.restitution, p.restitution_model)) {}

HertzMindlinLaw::HertzMindlinLaw(const Material& a, const Material& b, double restitution, double friction,
                                 RestitutionModel model)
    : HertzMindlinLaw(Params{effective_youngs(a, b), effective_shear(a, b), restitution, friction, model}) {}

double HertzMindlinLaw::critical_time_step(const Material& particle, double radius, double) const {
  return rayleigh_time(particle, radius);
}

void HertzMindlinLaw::compute(const ContactKinematics& k, double* h, ContactResult& out) const {
  if (k.overlap <= 0.0) {
    h[0] = h[1] = h[2] = 0.0;
    out = ContactResult{};
    return;
  }
  const double a = std::sqrt(k.radius_eff * k.overlap);  // contact radius
  const double sn = 2.0 * p_.youngs_eff * a;
  const double st = 8.0 * p_.shear_eff * a;
  const double vn = k.normal.dot(k.rel_velocity);  // > 0 approaching
  const double fe = (4.0 / 3.0) * p_.youngs_eff * a * k.overlap;  // (4/3) E* sqrt(R*) delta^{3/2}
  const double cn = damp_ * std::sqrt(sn * k.mass_eff);
  double fn = fe + cn * vn;
  if (fn < 0.0) fn = 0.0;
  const double ct = damp_ * std::sqrt(st * k.mass_eff);
  double et = 0.0;
  const Vec3 ft = tangential_force(k.normal, k.rel_velocity, st, ct, p_.friction * fn, k.dt, h, et);
  out.force = -fn * k.normal + ft;
  out.torque = Vec3::Zero();
  out.normal_force = fn;
  out.stiffness = sn;
  out.damping = cn;
  out.energy = 0.4 * fe * k.overlap + et;  // (8/15) E* sqrt(R*) delta^{5/2}
  out.active = true;
}

}  // namespace pavedem

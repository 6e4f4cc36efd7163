#include "pavedem/contact/linear.hpp"

namespace pavedem {

LinearLaw::LinearLaw(const Params& p) : p_(p) {
  const double zeta = linear_damping_ratio(p.restitution, p.restitution_model);  // normal and tangential
  cn_factor_ = 2.0 * zeta * std::sqrt(p.kn);
  ct_factor_ = 2.0 * zeta * std::sqrt(p.kt);
}

double LinearLaw::critical_time_step(const Material&, double, double mass) const { return std::sqrt(mass / p_.kn); }

}  // namespace pavedem

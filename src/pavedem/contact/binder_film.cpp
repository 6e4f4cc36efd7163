#include "pavedem/contact/binder_film.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "pavedem/config/section.hpp"
#include "pavedem/contact/restitution.hpp"

namespace pavedem {

double BinderFilmLaw::critical_time_step(const Material&, double, double mass) const {
  const double k = p_.elastic.kn + std::max(p_.bond_normal_stiffness, 3.5 * p_.bond_shear_stiffness);
  const double sqrt_km = std::sqrt(k * mass);
  const double cbn = p_.bond_normal_damping_ratio >= 0.0
                         ? 2.0 * p_.bond_normal_damping_ratio * std::sqrt(p_.bond_normal_stiffness * mass)
                         : p_.bond_normal_damping;
  const double cbs = p_.bond_shear_damping_ratio >= 0.0
                         ? 2.0 * p_.bond_shear_damping_ratio * std::sqrt(p_.bond_shear_stiffness * mass)
                         : p_.bond_shear_damping;
  const double zeta = linear_damping_ratio(p_.elastic.restitution, p_.elastic.restitution_model) +
                      std::max(cbn, 3.5 * cbs) / (2.0 * sqrt_km);
  return (std::sqrt(1.0 + zeta * zeta) - zeta) * std::sqrt(mass / k);
}

namespace {
/// One direction of the bond (`normal` or `shear`): its stiffness (default 0) and its dashpot, a coefficient in
/// N s/m or a critical damping ratio (which needs the stiffness); one of the three must be given.
void read_bond(config::Section& s, const std::string& dir, double& stiffness, double& damping, double& ratio) {
  const std::string k = "bond_" + dir + "_stiffness", c = "bond_" + dir + "_damping", z = c + "_ratio";
  const bool has_k = s.has(k), has_c = s.has(c), has_z = s.has(z);
  stiffness = s.number(k, 0.0, config::Range::non_negative());
  damping = s.number(c, 0.0, config::Range::non_negative());
  ratio = has_z ? s.number(z, 0.0, config::Range::non_negative()) : -1.0;
  if (has_c && has_z)
    s.error(z, fmt::format("give the {} bond's dashpot as {} (N s/m) or as {} (a critical damping ratio), not both",
                           dir, c, z));
  else if (has_z && !(stiffness > 0.0))
    s.error(z, fmt::format("a damping ratio needs a spring: give {} (N/m) > 0", k));
  else if (!has_k && !has_c && !has_z)
    s.error(c, fmt::format("missing: the {} bond needs {} (N s/m), or {} (N/m) with or without {}", dir, c, k, z));
}
}  // namespace

std::unique_ptr<ContactLaw> make_binder_film(config::Section& s, const Material& a, const Material& b) {
  BinderFilmLaw::Params p;
  p.elastic = read_linear_params(s);
  read_bond(s, "normal", p.bond_normal_stiffness, p.bond_normal_damping, p.bond_normal_damping_ratio);
  read_bond(s, "shear", p.bond_shear_stiffness, p.bond_shear_damping, p.bond_shear_damping_ratio);
  return std::make_unique<BinderFilmLaw>(p, a.film_thickness + b.film_thickness);
}

}  // namespace pavedem

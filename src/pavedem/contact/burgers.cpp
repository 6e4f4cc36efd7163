#include "pavedem/contact/burgers.hpp"

#include <fmt/format.h>

#include <array>
#include <string>

#include "pavedem/config/section.hpp"
#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/contact/law_keys.hpp"
#include "pavedem/contact/restitution.hpp"

namespace pavedem {

double BurgersLaw::critical_time_step(const Material& particle, double radius, double mass) const {
  double k;
  if (p_.use_macro) {
    const double l = p_.macro.contact_length > 0.0 ? p_.macro.contact_length : 2.0 * radius;  // R* <= r
    const double s = 1.0 / (2.0 * (1.0 + p_.macro.poisson_ratio));
    k = p_.macro.maxwell_modulus * l * std::max(1.0, s);
  } else {
    k = std::max(p_.normal.k_maxwell, p_.shear.k_maxwell);
  }
  const double series = std::sqrt(mass / k);
  return p_.skeleton.overlap_ratio > 0.0 ? std::min(series, limited_rayleigh_time(particle, radius, 0.0)) : series;
}

namespace {

constexpr std::array<const char*, 8> kBurgersMicro = {"kn_kelvin", "cn_kelvin", "kn_maxwell", "cn_maxwell",
                                                      "ks_kelvin", "cs_kelvin", "ks_maxwell", "cs_maxwell"};
constexpr std::array<const char*, 4> kBurgersMacro = {"maxwell_modulus", "maxwell_viscosity", "kelvin_modulus",
                                                      "kelvin_viscosity"};

}  // namespace

std::unique_ptr<ContactLaw> make_burgers(config::Section& s, const Material& a, const Material& b) {
  BurgersLaw::Params p;
  const char* first_micro = nullptr;
  const char* first_macro = nullptr;
  for (const char* k : kBurgersMicro)
    if (!first_micro && s.has(k)) first_micro = k;
  for (const char* k : kBurgersMacro)
    if (!first_macro && s.has(k)) first_macro = k;
  const std::string both =
      "give either the eight micro values (kn_kelvin, cn_kelvin, kn_maxwell, cn_maxwell, ks_kelvin, cs_kelvin, "
      "ks_maxwell, cs_maxwell; N/m, N s/m) or the mastic's macro values (maxwell_modulus, maxwell_viscosity, "
      "kelvin_modulus, kelvin_viscosity; Pa, Pa s; with mastic_poisson_ratio)";
  if (first_micro && first_macro) {
    s.error(first_macro, fmt::format("the macro values cannot be given with the micro values (\"{}\" is one): {}",
                                     first_micro, both));
    for (const char* k : kBurgersMacro) s.touch(k);
    for (const char* k : {"mastic_poisson_ratio", "contact_length"}) s.touch(k);
  }
  const auto pos = config::Range::positive();
  if (first_macro && !first_micro) {
    p.use_macro = true;
    p.macro.maxwell_modulus = s.required_number("maxwell_modulus", pos);
    p.macro.maxwell_viscosity = s.required_number("maxwell_viscosity", pos);
    p.macro.kelvin_modulus = s.required_number("kelvin_modulus", pos);
    p.macro.kelvin_viscosity = s.required_number("kelvin_viscosity", pos);
    p.macro.poisson_ratio = s.required_number("mastic_poisson_ratio", config::Range::left_open(-1.0, 0.5));
    p.macro.contact_length = s.number("contact_length", 0.0, pos);
  } else {
    if (!first_micro) {
      s.error("", "missing the Burger's parameters: " + both);
      for (const char* k : kBurgersMicro) s.touch(k);
    } else if (first_macro) {
      for (const char* k : kBurgersMicro) s.touch(k);  // both kinds given: that alone is reported, above
    } else {
      p.normal = {s.required_number("kn_kelvin", pos), s.required_number("cn_kelvin", pos),
                  s.required_number("kn_maxwell", pos), s.required_number("cn_maxwell", pos)};
      p.shear = {s.required_number("ks_kelvin", pos), s.required_number("cs_kelvin", pos),
                 s.required_number("ks_maxwell", pos), s.required_number("cs_maxwell", pos)};
    }
    for (const char* k : {"mastic_poisson_ratio", "contact_length"})
      if (s.has(k) && !first_macro) {
        s.touch(k);
        s.error(k, "only with the macro values (maxwell_modulus, ...)");
      }
  }
  p.friction = read_friction(s);
  p.tension = s.boolean("tension").value_or(false);
  p.skeleton.overlap_ratio = s.number("skeleton_overlap_ratio", 0.0, pos);
  if (p.skeleton.overlap_ratio > 0.0) {
    p.skeleton.youngs_eff = hertz_moduli(a, b, 0.0).youngs_eff;
    const double e = s.number("skeleton_restitution", 1.0, config::Range::left_open(0.0, 1.0));
    p.skeleton.damping = hertz_damping_coefficient(e, RestitutionModel::Exact);
  } else if (s.has("skeleton_restitution")) {
    s.touch("skeleton_restitution");
    s.error("skeleton_restitution", "only with skeleton_overlap_ratio (the skeleton it damps)");
  }
  return std::make_unique<BurgersLaw>(p);
}

}  // namespace pavedem

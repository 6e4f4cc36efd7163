#include "pavedem/contact/registry.hpp"

#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/contact/linear.hpp"

namespace pavedem {

namespace {

double read_restitution(io::Section& s) { return s.required_number("restitution", io::Range::left_open(0.0, 1.0)); }
double read_friction(io::Section& s) { return s.required_number("friction", io::Range::non_negative()); }
RestitutionModel read_restitution_model(io::Section& s) {
  auto m = s.choice("restitution_model", {"exact", "formula"});
  return m && *m == "formula" ? RestitutionModel::Formula : RestitutionModel::Exact;
}

std::unique_ptr<ContactLaw> make_linear(io::Section& s, const Material&, const Material&) {
  LinearLaw::Params p;
  p.kn = s.required_number("normal_stiffness", io::Range::positive());
  // Default tangential stiffness 2/7 k_n: normal and tangential oscillations of a solid sphere then share a period.
  p.kt = s.number("tangential_stiffness", 2.0 / 7.0 * p.kn, io::Range::non_negative());
  p.restitution = read_restitution(s);
  p.friction = read_friction(s);
  p.restitution_model = read_restitution_model(s);
  return std::make_unique<LinearLaw>(p);
}

std::unique_ptr<ContactLaw> make_hertz_mindlin(io::Section& s, const Material& a, const Material& b) {
  const double e = read_restitution(s);
  const double mu = read_friction(s);
  return std::make_unique<HertzMindlinLaw>(a, b, e, mu, read_restitution_model(s));
}

}  // namespace

const std::vector<LawEntry>& contact_laws() {
  static const std::vector<LawEntry> table = {
      {"linear", "linear spring-dashpot, tangential spring with Coulomb cap", make_linear},
      {"hertz_mindlin", "Hertz normal, Mindlin no-slip tangential, damping from restitution", make_hertz_mindlin},
  };
  return table;
}

std::vector<std::string> contact_law_names() {
  std::vector<std::string> names;
  for (const auto& e : contact_laws()) names.push_back(e.name);
  return names;
}

}  // namespace pavedem

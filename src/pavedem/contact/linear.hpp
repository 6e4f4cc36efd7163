// `linear`: linear spring-dashpot in the normal direction, tangential spring-dashpot with a Coulomb cap
// (shared/reference/physics.md, "Linear spring-dashpot"). Damping from the coefficient of restitution.
#pragma once

#include "pavedem/contact/law.hpp"
#include "pavedem/contact/restitution.hpp"

namespace pavedem {

class LinearLaw final : public ContactLaw {
 public:
  struct Params {
    double kn = 0.0;           ///< normal stiffness, N/m
    double kt = 0.0;           ///< tangential stiffness, N/m
    double restitution = 1.0;  ///< coefficient of normal restitution, (0, 1]
    double friction = 0.0;     ///< Coulomb coefficient, >= 0
    RestitutionModel restitution_model = RestitutionModel::Exact;
  };
  explicit LinearLaw(const Params& p);
  std::string_view name() const override { return "linear"; }
  int history_size() const override { return 3; }
  /// sqrt(m / k_n) of the smallest particle (PFC's convention; a contact lasts about 2.2 of these).
  double critical_time_step(const Material& particle, double radius, double mass) const override;
  void compute(const ContactKinematics& k, double* history, ContactResult& out) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
  double zeta_;  ///< damping ratio from restitution (normal and tangential)
};

}  // namespace pavedem

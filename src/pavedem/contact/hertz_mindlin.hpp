// `hertz_mindlin`: Hertz normal force with Mindlin (no-slip) tangential stiffness, viscous damping from restitution
// as in LIGGGHTS and EDEM (shared/reference/physics.md, "Hertz-Mindlin").
#pragma once

#include "pavedem/contact/law.hpp"
#include "pavedem/contact/restitution.hpp"

namespace pavedem {

class HertzMindlinLaw : public ContactLaw {
 public:
  struct Params {
    double youngs_eff = 0.0;   ///< E*, Pa
    double shear_eff = 0.0;    ///< G*, Pa
    double restitution = 1.0;  ///< (0, 1]
    double friction = 0.0;     ///< >= 0
    RestitutionModel restitution_model = RestitutionModel::Exact;
  };
  HertzMindlinLaw(const Params& p);
  /// From the two materials' E and nu.
  HertzMindlinLaw(const Material& a, const Material& b, double restitution, double friction,
                  RestitutionModel model = RestitutionModel::Exact);
  std::string_view name() const override { return "hertz_mindlin"; }
  int history_size() const override { return 3; }
  /// Rayleigh time of the smallest particle.
  double critical_time_step(const Material& particle, double radius, double mass) const override;
  void compute(const ContactKinematics& k, double* history, ContactResult& out) const override;
  const Params& params() const { return p_; }

 protected:
  Params p_;
  double damp_;  ///< c_H of the damping force c_H sqrt(S m*) v (normal and tangential), >= 0
};

}  // namespace pavedem

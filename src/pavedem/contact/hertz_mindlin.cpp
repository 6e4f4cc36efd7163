#include "pavedem/contact/hertz_mindlin.hpp"

namespace pavedem {

HertzMindlinLaw::HertzMindlinLaw(const Params& p)
    : p_(p),
      damp_(hertz_damping_coefficient(p.restitution, p.restitution_model)),
      shear_ratio_(std::sqrt(4.0 * p.shear_eff / p.youngs_eff)) {}

HertzMindlinLaw::HertzMindlinLaw(const Material& a, const Material& b, double restitution, double friction,
                                 RestitutionModel model)
    : HertzMindlinLaw(Params{effective_youngs(a, b), effective_shear(a, b), restitution, friction, model}) {}

double HertzMindlinLaw::critical_time_step(const Material& particle, double radius, double) const {
  return rayleigh_time(particle, radius);
}

}  // namespace pavedem

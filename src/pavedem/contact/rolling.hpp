// Rolling resistance, combinable with any law (shared/reference/physics.md, "Rolling resistance"): a wrapper that
// evaluates the base law, then adds a torque about the contact normal's perpendicular axes. Its history follows the
// base law's. With rolling angular velocity w_r = (omega_i - omega_j) minus its component along n (twisting is not
// resisted) and the cap M_max = mu_r R* |F_n| (F_n the base law's normal force):
//   constant (EDEM's standard model): M = -M_max w_r / |w_r|;
//   epsd (Ai et al. 2011 model C, LIGGGHTS `epsd`): a rolling spring k_r = 2.25 k_n mu_r^2 R*^2 (k_n the base law's
//     tangent normal stiffness) on the accumulated relative rotation, M_k -= k_r w_r dt, capped at M_max (fully
//     mobilised), plus a dashpot -C_r w_r only while not fully mobilised.
// i gets M, j gets -M (pair_loop and the wall loop add ContactResult::torque so).
#pragma once

#include <memory>
#include <string>

#include "pavedem/contact/law.hpp"

namespace pavedem {

class HertzMindlinLaw;

enum class RollingModel { Constant, Epsd };

class RollingResistance final : public ContactLaw {
 public:
  struct Params {
    double friction = 0.0;  ///< mu_r, -: the torque cap is mu_r R* |F_n|
    RollingModel model = RollingModel::Constant;
    double damping = 0.0;   ///< C_r of epsd, N m s
  };
  RollingResistance(std::unique_ptr<ContactLaw> base, const Params& p);
  /// "<base> + rolling <model>", e.g. "linear + rolling epsd".
  std::string_view name() const override { return name_; }
  /// The base law's history, then for epsd the rolling spring torque (3, world frame, on i).
  int history_size() const override { return base_history_ + (p_.model == RollingModel::Epsd ? 3 : 0); }
  void mirror_history(double* h) const override;
  double reach() const override { return base_->reach(); }
  void prepare(const Material& a, const Material& b, double max_radius) override { base_->prepare(a, b, max_radius); }
  void set_time_step(double dt) override { base_->set_time_step(dt); }
  /// The base law's (for mu_r below about 0.4 the rolling spring is softer than the normal one for a sphere).
  double critical_time_step(const Material& particle, double radius, double mass) const override {
    return base_->critical_time_step(particle, radius, mass);
  }
  void compute(const ContactKinematics& k, double* history, ContactResult& out) const override;
  /// On a Hertz-Mindlin base: the Hertz family's vector kernel (contact/hertz_kernel.cpp); otherwise compute() for
  /// each contact.
  void pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const override;
  /// The Hertz family on a Hertz-Mindlin base, else none.
  const PairFamily* pair_family(double* row) const override;
  /// compute() for each contact (the generic loop), kept as the twin the vector kernel is tested against.
  void scalar_pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const {
    ContactLaw::pair_batch(b, begin, end);
  }
  const ContactLaw& base() const { return *base_; }
  const Params& params() const { return p_; }

 private:
  std::unique_ptr<ContactLaw> base_;
  const HertzMindlinLaw* hertz_base_;  ///< base_ when it is Hertz-Mindlin (the Hertz family), else null
  Params p_;
  int base_history_;
  std::string name_;
};

}  // namespace pavedem

#include "pavedem/contact/rolling.hpp"

#include <cmath>

#include "pavedem/contact/hertz_mindlin.hpp"

namespace pavedem {

RollingResistance::RollingResistance(std::unique_ptr<ContactLaw> base, const Params& p)
    : base_(std::move(base)),
      hertz_base_(dynamic_cast<const HertzMindlinLaw*>(base_.get())),
      p_(p),
      base_history_(base_->history_size()) {
  name_ = std::string(base_->name()) + (p.model == RollingModel::Epsd ? " + rolling epsd" : " + rolling constant");
}

const PairFamily* RollingResistance::pair_family(double* row) const {
  if (!hertz_base_) return nullptr;
  return hertz_family_row(*hertz_base_, HertzRolling{p_.friction, p_.damping, p_.model == RollingModel::Epsd}, row);
}

void RollingResistance::pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const {
  double row[kFamilyRow];
  if (const PairFamily* f = pair_family(row))
    f->kernel(b, begin, end, nullptr, row, 1);
  else
    ContactLaw::pair_batch(b, begin, end);
}

void RollingResistance::mirror_history(double* h) const {
  base_->mirror_history(h);
  if (p_.model == RollingModel::Epsd)
    for (int c = 0; c < 3; ++c) h[base_history_ + c] = -h[base_history_ + c];  // a torque on i becomes one on j
}

void RollingResistance::compute(const ContactKinematics& k, double* history, ContactResult& out) const {
  base_->compute(k, history, out);
  double* m = history + base_history_;
  const bool epsd = p_.model == RollingModel::Epsd;
  if (!out.active) {
    if (epsd) m[0] = m[1] = m[2] = 0.0;
    return;
  }
  const Vec3& n = k.normal;
  const Vec3 wr = k.rel_omega - n * n.dot(k.rel_omega);
  const double cap = p_.friction * k.radius_eff * std::abs(out.normal_force);
  if (!epsd) {
    const double w = wr.norm();
    if (w > 0.0) out.torque -= (cap / w) * wr;
    return;
  }
  Vec3 mk(m[0], m[1], m[2]);
  // Keep the spring torque perpendicular to the current normal, with its magnitude.
  const double len0 = mk.squaredNorm();
  if (len0 > 0.0) {
    mk -= n * n.dot(mk);
    const double len1 = mk.squaredNorm();
    if (len1 > 0.0) mk *= std::sqrt(len0 / len1);
  }
  const double kr = 2.25 * out.stiffness * p_.friction * p_.friction * k.radius_eff * k.radius_eff;
  mk -= kr * k.dt * wr;
  Vec3 md = Vec3::Zero();
  const double m2 = mk.squaredNorm();
  if (m2 > cap * cap)
    mk *= cap / std::sqrt(m2);  // fully mobilised: plastic rolling, no damping
  else
    md = -p_.damping * wr;
  m[0] = mk.x(), m[1] = mk.y(), m[2] = mk.z();
  out.torque += mk + md;
  if (kr > 0.0) out.energy += 0.5 * mk.squaredNorm() / kr;
}

}  // namespace pavedem

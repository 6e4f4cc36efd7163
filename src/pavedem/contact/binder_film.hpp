// `binder_film`: a binder bond in parallel with a linear elastic contact (Wang et al. 2021, section 3.1 and Fig. 3;
// docs/contact-laws.md, "binder_film"). Every particle of a material carries a film of thickness t
// (Material::film_thickness, given or derived from the binder content). While the surface gap g = -overlap is below
// the sum of the two films, t_a + t_b, the bond acts: normal and shear springs (k_bn, k_bs) on the approach and the
// tangential displacement since the bond formed, each with its dashpot (c_bn, c_bs, given in N s/m or as critical
// damping ratios),
//   F_bond = -(k_bn (g_0 - g) + c_bn v_n) n - k_bs u_s - c_bs v_t        (on i; v_n > 0 approaching; g_0 the gap
//   at which the bond formed, u_s the shear displacement since then, turned with the contact),
// which resists approach and separation alike (it carries tension) and is not capped. Beyond t_a + t_b it is broken
// and acts no more; it forms again, unstretched, when the films meet again. Without springs it is the two dashpots.
// While the particles overlap the `linear` law acts as well (spring-dashpot, tangential spring with its Coulomb cap).
#pragma once

#include "pavedem/contact/linear.hpp"
#include "pavedem/contact/pair_kernel.hpp"
#include "pavedem/contact/tangential.hpp"

namespace pavedem {

class BinderFilmLaw final : public ContactLawImpl<BinderFilmLaw> {
 public:
  struct Params {
    LinearLaw::Params elastic;           ///< the contact while the particles overlap
    double bond_normal_damping = 0.0;    ///< c_bn, N s/m (or from its ratio)
    double bond_shear_damping = 0.0;     ///< c_bs, N s/m (or from its ratio)
    double bond_normal_stiffness = 0.0;  ///< k_bn, N/m (0: no spring)
    double bond_shear_stiffness = 0.0;   ///< k_bs, N/m
    /// Critical damping ratios: c = 2 zeta sqrt(m* k) for each contact; negative: the coefficients above are used.
    double bond_normal_damping_ratio = -1.0, bond_shear_damping_ratio = -1.0;
  };
  /// `film` = t_a + t_b (m); prepare() sets it again from the materials once binder films are derived.
  BinderFilmLaw(const Params& p, double film) : p_(p), elastic_(p.elastic), film_(film) {}
  std::string_view name() const override { return "binder_film"; }
  /// The elastic contact's tangential spring; with bond springs also whether the bond is formed, its gap then and
  /// its shear displacement.
  int history_size() const override { return springs() ? 8 : 3; }
  void mirror_history(double* h) const override {
    for (int k : {0, 1, 2}) h[k] = -h[k];
    if (springs())
      for (int k : {5, 6, 7}) h[k] = -h[k];
  }
  /// The bond's range: the sum of the two films.
  double reach() const override { return film_; }
  void prepare(const Material& a, const Material& b, double) override { film_ = a.film_thickness + b.film_thickness; }
  /// The linear law's sqrt(m / k) with the bond's springs in parallel (k = k_n + max(k_bn, 3.5 k_bs): a tangential
  /// spring at the surface of a solid sphere free to turn meets 1/3.5 of its mass), shortened for the dashpots:
  /// (sqrt(1 + zeta^2) - zeta) sqrt(m / k) with zeta the damping ratio of the elastic dashpot plus
  /// max(c_bn, 3.5 c_bs) / (2 sqrt(k m)).
  double critical_time_step(const Material& particle, double radius, double mass) const override;
  const Params& params() const { return p_; }
  double film() const { return film_; }
  bool springs() const { return p_.bond_normal_stiffness > 0.0 || p_.bond_shear_stiffness > 0.0; }

  void evaluate(const ContactKinematics& k, double* h, ContactResult& out) const {
    const int n = history_size();
    if (k.overlap <= -film_) {  // beyond the films (or not touching, without films): no bond
      for (int i = 0; i < n; ++i) h[i] = 0.0;
      out = ContactResult{};
      return;
    }
    if (k.overlap > 0.0) {
      elastic_.evaluate(k, h, out);
    } else {
      h[0] = h[1] = h[2] = 0.0;
      out = ContactResult{};
    }
    const double vn = k.normal.dot(k.rel_velocity);
    const Vec3 vt = k.rel_velocity - k.normal * vn;
    const double cbn = p_.bond_normal_damping_ratio >= 0.0
                           ? 2.0 * p_.bond_normal_damping_ratio * std::sqrt(p_.bond_normal_stiffness * k.mass_eff)
                           : p_.bond_normal_damping;
    const double cbs = p_.bond_shear_damping_ratio >= 0.0
                           ? 2.0 * p_.bond_shear_damping_ratio * std::sqrt(p_.bond_shear_stiffness * k.mass_eff)
                           : p_.bond_shear_damping;
    double fb = cbn * vn;
    Vec3 ft = -cbs * vt;
    if (springs()) {
      if (h[3] == 0.0) {  // the films meet: the bond forms, unstretched
        h[3] = 1.0;
        h[4] = -k.overlap;
        h[5] = h[6] = h[7] = 0.0;
      }
      const double approach = h[4] + k.overlap;  // g_0 - g
      const lanes::V3<double> w =
          tangential::turned(tangential::v3(k.normal), lanes::V3<double>{h[5], h[6], h[7]});  // into today's plane
      const Vec3 u = Vec3(w.x, w.y, w.z) + vt * k.dt;
      h[5] = u.x(), h[6] = u.y(), h[7] = u.z();
      fb += p_.bond_normal_stiffness * approach;
      ft -= p_.bond_shear_stiffness * u;
      out.stiffness += p_.bond_normal_stiffness;
      out.energy += 0.5 * (p_.bond_normal_stiffness * approach * approach + p_.bond_shear_stiffness * u.squaredNorm());
    }
    out.force += -fb * k.normal + ft;
    out.normal_force += fb;
    out.damping += cbn;
    out.active = true;
  }

 private:
  Params p_;
  LinearLaw elastic_;
  double film_;
};

/// The registry's factory of `binder_film` (contact/registry.cpp): linear's keys; per direction (normal, shear) the
/// bond's stiffness `bond_*_stiffness` and its dashpot, `bond_*_damping` (N s/m) or `bond_*_damping_ratio` (with a
/// stiffness); the films are the materials' (set again by prepare() once binder films are derived).
std::unique_ptr<ContactLaw> make_binder_film(config::Section& s, const Material& a, const Material& b);

}  // namespace pavedem

// `burgers`: Burger's viscoelastic contact (PFC's "burger" model; Wang et al. 2025, Chen, Huang and Shu;
// docs/contact-laws.md, "Burger's contact"). In the normal and in the shear direction a Kelvin element (spring K_k
// parallel to dashpot C_k) is in series with a Maxwell element (spring K_m in series with dashpot C_m). Each step the
// element force f and the Kelvin displacement u_k are advanced by the trapezoidal (central-difference) update of the
// series model for the displacement increment du:
//   A = 1 + K_k dt / (2 C_k),  B = 1 - K_k dt / (2 C_k),
//   C = dt / (2 C_k A) + 1/K_m + dt / (2 C_m),  D = dt / (2 C_k A) - 1/K_m + dt / (2 C_m),
//   f' = [du + (1 - B/A) u_k - D f] / C,   u_k' = [B u_k + dt / (2 C_k) (f' + f)] / A,
// which is unconditionally stable for the dashpots and second-order accurate between load changes (a load step
// costs one O(dt) start-up error). Normal: du = v_n dt (approach positive; the overlap itself in a contact's first
// step), f compressive positive, clipped at 0 unless `tension`. Shear: vectors in the tangent plane, du = v_t dt, |f_s|
// capped at friction x max(f_n, 0). The contact exists while the particles overlap; it is cleared when they part.
//
// Macro input (Chen, Huang and Shu, Table 1: E1, eta1 Maxwell; E2, eta2 Kelvin): K = E L, C = eta L per contact with
// contact length L = `contact_length` or, by default, 2 R* (R for two equal spheres, 2 R against a wall); shear values
// are the normal ones / (2 (1 + nu)) with the mastic's Poisson ratio nu (docs/contact-laws.md).
//
// Skeleton (optional, `skeleton_overlap_ratio` s): the mastic's solid skeleton (its fine aggregate) in parallel with
// the series model. Past an overlap delta_s = s R* it carries the Hertz force of the pair's E* on the overlap beyond
// delta_s, F_sk = 4/3 E* sqrt(R*) (delta - delta_s)^(3/2), damped for `skeleton_restitution` as Hertz-Mindlin is
// (c_H sqrt(S m*) v_n), never tensile. Under a held load the series model's force relaxes to zero, so a creeping
// contact stops where the skeleton alone carries the load: delta_inf = delta_s + (3 F / (4 E* sqrt(R*)))^(2/3).
// The shear cap is friction x the whole normal force.
//
// Every element of a contact is its law's value per unit of contact length times L, so a step's coefficients are
// those of unit length scaled by L (1/C and D by L and 1/L, the others not at all): they are computed once per
// time step (set_time_step(), or for an evaluation at another dt on the spot), and a contact costs one division.
#pragma once

#include <algorithm>
#include <cmath>

#include "pavedem/contact/hertz_physics.hpp"
#include "pavedem/contact/pair_kernel.hpp"

namespace pavedem {

class BurgersLaw final : public ContactLawImpl<BurgersLaw> {
 public:
  /// One direction's series model.
  struct Elements {
    double k_kelvin = 0.0;   ///< K_k, N/m
    double c_kelvin = 0.0;   ///< C_k, N s/m
    double k_maxwell = 0.0;  ///< K_m, N/m
    double c_maxwell = 0.0;  ///< C_m, N s/m
  };
  /// Mastic values from which the elements are derived per contact.
  struct Macro {
    double maxwell_modulus = 0.0;    ///< E1, Pa
    double maxwell_viscosity = 0.0;  ///< eta1, Pa s
    double kelvin_modulus = 0.0;     ///< E2, Pa
    double kelvin_viscosity = 0.0;   ///< eta2, Pa s
    double poisson_ratio = 0.0;      ///< nu of the mastic: shear values = normal / (2 (1 + nu))
    double contact_length = 0.0;     ///< L, m; 0 = 2 R* of each contact
  };
  /// The mastic's skeleton in parallel (skeleton_overlap_ratio > 0).
  struct Skeleton {
    double overlap_ratio = 0.0;  ///< s: the skeleton carries load past an overlap of s R*; 0: no skeleton
    double youngs_eff = 0.0;     ///< E* of the pair, Pa
    double damping = 0.0;        ///< c_H of its damping force c_H sqrt(S m*) v_n (hertz_damping_coefficient())
  };
  struct Params {
    Elements normal, shear;  ///< micro values (when !use_macro)
    bool use_macro = false;
    Macro macro;
    double friction = 0.0;  ///< Coulomb coefficient on the shear force
    bool tension = false;   ///< whether the normal force may turn tensile while the particles overlap
    Skeleton skeleton;
  };
  /// The coefficients of one step of the trapezoidal update.
  struct Step {
    double inv_c;   ///< 1 / C, N/m: the contact's stiffness within one step
    double d;       ///< D, m/N
    double kelvin;  ///< 1 - B/A
    double keep;    ///< B/A
    double q;       ///< dt / (2 C_k A), m/N
  };

  /// A step's coefficients at unit contact length (macro input; micro input: the contact's own), normal and
  /// shear, with the Maxwell compliances and Kelvin stiffnesses for the stored energy.
  struct UnitStep {
    Step normal, shear;
    double inv_km_n, k_k_n, inv_km_s, k_k_s;  ///< 1 / K_m and K_k, normal and shear, at unit length
  };

  explicit BurgersLaw(const Params& p) : p_(p) {}
  std::string_view name() const override { return "burgers"; }
  /// Shear element force (3), shear Kelvin displacement (3), normal element force, normal Kelvin displacement.
  int history_size() const override { return 8; }
  /// Both shear vectors are defined relative to i; the normal values are symmetric.
  void mirror_history(double* h) const override {
    for (int c = 0; c < 6; ++c) h[c] = -h[c];
  }
  /// sqrt(m / K) with K the stiffer Maxwell spring (normal or shear) of a contact of this particle: within a step
  /// the series model is never stiffer than its Maxwell spring (1/C <= K_m). Macro input: K = E1 L, L at most 2 r.
  /// With a skeleton, at most the Rayleigh time of the particle's material as well.
  double critical_time_step(const Material& particle, double radius, double mass) const override;
  const Params& params() const { return p_; }
  /// Keeps the coefficients of steps of dt for evaluations at that dt.
  void set_time_step(double dt) override {
    unit_ = unit_step(dt);
    unit_dt_ = dt;
  }
  /// The elements at unit contact length (macro input) or the micro values, and their step coefficients at dt.
  UnitStep unit_step(double dt) const {
    Elements n = p_.normal, t = p_.shear;
    if (p_.use_macro) {
      const Macro& m = p_.macro;
      n = {m.kelvin_modulus, m.kelvin_viscosity, m.maxwell_modulus, m.maxwell_viscosity};
      const double f = 1.0 / (2.0 * (1.0 + m.poisson_ratio));
      t = {n.k_kelvin * f, n.c_kelvin * f, n.k_maxwell * f, n.c_maxwell * f};
    }
    if (!(dt > 0.0)) return {};
    return {step_coefficients(n, dt), step_coefficients(t, dt),
            1.0 / n.k_maxwell,        n.k_kelvin,
            1.0 / t.k_maxwell,        t.k_kelvin};
  }

  static Step step_coefficients(const Elements& e, double dt) {
    const double r = e.k_kelvin * dt / (2.0 * e.c_kelvin);
    const double a = 1.0 + r, b = 1.0 - r;
    const double q = dt / (2.0 * e.c_kelvin * a);
    const double m = dt / (2.0 * e.c_maxwell);
    const double c = q + 1.0 / e.k_maxwell + m;
    return {1.0 / c, q - 1.0 / e.k_maxwell + m, 2.0 * r / a, b / a, q};
  }
  /// The normal and shear elements of a contact of effective radius `reff` (m).
  void elements(double reff, Elements& normal, Elements& shear) const {
    if (!p_.use_macro) {
      normal = p_.normal;
      shear = p_.shear;
      return;
    }
    const Macro& m = p_.macro;
    const double l = m.contact_length > 0.0 ? m.contact_length : 2.0 * reff;
    normal = {m.kelvin_modulus * l, m.kelvin_viscosity * l, m.maxwell_modulus * l, m.maxwell_viscosity * l};
    const double s = 1.0 / (2.0 * (1.0 + m.poisson_ratio));
    shear = {normal.k_kelvin * s, normal.c_kelvin * s, normal.k_maxwell * s, normal.c_maxwell * s};
  }

  void evaluate(const ContactKinematics& k, double* h, ContactResult& out) const {
    if (k.overlap <= 0.0) {
      std::fill_n(h, 8, 0.0);
      out = ContactResult{};
      return;
    }
    const UnitStep u = k.dt == unit_dt_ ? unit_ : unit_step(k.dt);
    // The contact length L (1 for micro input): 1/C scales with L, D and the dt / (2 C_k A) term with 1/L.
    const double l = !p_.use_macro ? 1.0 : p_.macro.contact_length > 0.0 ? p_.macro.contact_length : 2.0 * k.radius_eff;
    const double il = 1.0 / l;
    const Step sn{u.normal.inv_c * l, u.normal.d * il, u.normal.kelvin, u.normal.keep, u.normal.q * il};
    const Step ss{u.shear.inv_c * l, u.shear.d * il, u.shear.kelvin, u.shear.keep, u.shear.q * il};
    const Vec3& n = k.normal;
    // Normal. A new contact (all history zero) began at zero overlap during this step: its displacement is the
    // overlap itself, not v_n dt (which counts the part of the step before the surfaces met).
    const double vn = n.dot(k.rel_velocity);
    const double fn0 = h[6];
    double ukn = h[7];
    bool fresh = true;
    for (int c = 0; c < 8; ++c) fresh = fresh && h[c] == 0.0;
    const double dun = fresh ? k.overlap : vn * k.dt;
    double fn = (dun + sn.kelvin * ukn - sn.d * fn0) * sn.inv_c;
    if (!p_.tension && fn < 0.0) fn = 0.0;
    ukn = sn.keep * ukn + sn.q * (fn + fn0);
    double fsk = 0.0, ksk = 0.0, esk = 0.0;
    const Skeleton& sk = p_.skeleton;
    if (sk.overlap_ratio > 0.0) {
      const double dc = k.overlap - sk.overlap_ratio * k.radius_eff;
      if (dc > 0.0) {
        ksk = hertz::normal_stiffness(sk.youngs_eff, hertz::contact_radius(k.radius_eff, dc));
        const double elastic = ksk * dc * (2.0 / 3.0);
        esk = 0.4 * elastic * dc;
        fsk = std::max(0.0, elastic + sk.damping * std::sqrt(ksk * k.mass_eff) * vn);
      }
    }
    const double total = fn + fsk;
    // Shear: the stored vectors are first turned into the current tangent plane, keeping their lengths.
    Vec3 fs0(h[0], h[1], h[2]), uks(h[3], h[4], h[5]);
    to_plane(n, fs0);
    to_plane(n, uks);
    const Vec3 vt = k.rel_velocity - n * vn;
    Vec3 fs = (vt * k.dt + ss.kelvin * uks - ss.d * fs0) * ss.inv_c;
    const double cap = p_.friction * std::max(total, 0.0), fs2 = fs.squaredNorm();
    if (fs2 > cap * cap) fs *= cap / std::sqrt(fs2);  // sliding: the slider carries the cap
    uks = ss.keep * uks + ss.q * (fs + fs0);
    h[0] = fs.x(), h[1] = fs.y(), h[2] = fs.z();
    h[3] = uks.x(), h[4] = uks.y(), h[5] = uks.z();
    h[6] = fn;
    h[7] = ukn;
    out.force = -total * n - fs;
    out.torque = Vec3::Zero();
    out.normal_force = total;
    out.stiffness = sn.inv_c + ksk;
    out.damping = sk.damping * std::sqrt(ksk * k.mass_eff);  // the series model's dashpots are inside inv_c
    out.energy = 0.5 * (fn * fn * u.inv_km_n * il + u.k_k_n * l * ukn * ukn + fs.squaredNorm() * u.inv_km_s * il +
                        u.k_k_s * l * uks.squaredNorm()) +
                 esk;
    out.active = true;
  }

 private:
  static void to_plane(const Vec3& n, Vec3& v) {
    const double len0 = v.squaredNorm();
    if (len0 > 0.0) {
      v -= n * n.dot(v);
      const double len1 = v.squaredNorm();
      if (len1 > 0.0) v *= std::sqrt(len0 / len1);
    }
  }
  Params p_;
  UnitStep unit_{};       ///< unit_step(unit_dt_)
  double unit_dt_ = 0.0;  ///< the dt of the last set_time_step(); 0: none
};

/// The registry's factory of `burgers` (contact/registry.cpp): either the eight micro values (kn_kelvin, cn_kelvin,
/// kn_maxwell, cn_maxwell, ks_kelvin, cs_kelvin, ks_maxwell, cs_maxwell) or the mastic's macro values
/// (maxwell_modulus, maxwell_viscosity, kelvin_modulus, kelvin_viscosity, mastic_poisson_ratio, contact_length),
/// not both; friction; tension; the skeleton (skeleton_overlap_ratio, skeleton_restitution).
std::unique_ptr<ContactLaw> make_burgers(config::Section& s, const Material& a, const Material& b);

}  // namespace pavedem

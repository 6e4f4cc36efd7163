#include "pavedem/contact/restitution.hpp"

#include <cmath>
#include <map>
#include <mutex>

#include "pavedem/core/types.hpp"

namespace pavedem {

namespace {

/// Finds c in [lo, hi] with f(c) = target for a decreasing f.
template <class F>
double bisect_decreasing(F f, double target, double lo, double hi) {
  for (int it = 0; it < 100 && hi - lo > 1e-10 * (1.0 + hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid) > target)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double linear_clipped_restitution(double zeta) {
  if (zeta <= 0.0) return 1.0;
  // Unit natural frequency, delta(0) = 0, delta'(0) = 1; the force is proportional to delta + 2 zeta delta'.
  if (std::abs(zeta - 1.0) < 1e-9) return std::exp(-2.0);  // critical: delta = t e^{-t}, force zero at t = 2
  if (zeta < 1.0) {
    // delta = e^{-zeta t} sin(w t) / w, w = sqrt(1 - zeta^2); the force vanishes at
    // w t = pi - atan2(2 zeta w, 1 - 2 zeta^2).
    const double w = std::sqrt(1.0 - zeta * zeta);
    const double phase = kPi - std::atan2(2.0 * zeta * w, 1.0 - 2.0 * zeta * zeta);
    const double t = phase / w;
    return -std::exp(-zeta * t) * (std::cos(phase) - zeta / w * std::sin(phase));
  }
  // Overdamped: delta = e^{-zeta t} sinh(w t) / w, w = sqrt(zeta^2 - 1); force zero at
  // tanh(w t) = 2 zeta w / (2 zeta^2 - 1).
  const double w = std::sqrt(zeta * zeta - 1.0);
  const double t = std::atanh(2.0 * zeta * w / (2.0 * zeta * zeta - 1.0)) / w;
  return -std::exp(-zeta * t) * (std::cosh(w * t) - zeta / w * std::sinh(w * t));
}

double linear_damping_ratio(double e, RestitutionModel model) {
  if (e >= 1.0) return 0.0;
  if (model == RestitutionModel::Formula) {
    const double l = std::log(e);
    return -l / std::sqrt(kPi * kPi + l * l);
  }
  return bisect_decreasing(linear_clipped_restitution, e, 0.0, 1e3);
}

double hertz_clipped_restitution(double c_h) {
  if (c_h <= 0.0) return 1.0;
  // Scaled impact: delta = delta0 x, t = t0 tau with m delta0 / t0^2 = K delta0^{3/2} and delta0 / t0 = v, where
  // F = K delta^{3/2} + c_h sqrt(S_n m) delta' with K = (4/3) E* sqrt(R*) and S_n = 1.5 K delta^{1/2} gives
  // x'' = -(x^{3/2} + c x^{1/4} x'), c = sqrt(1.5) c_h, x(0) = 0, x'(0) = 1. The contact ends when the force first
  // reaches zero.
  const double c = std::sqrt(1.5) * c_h;
  auto acc = [c](double x, double v) {
    const double xp = x > 0.0 ? x : 0.0;
    return -(xp * std::sqrt(xp) + c * std::sqrt(std::sqrt(xp)) * v);
  };
  const double h = 1e-4;
  double x = 0.0, v = 1.0;
  for (int step = 0; step < 10000000; ++step) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double fn = xn > 0.0 ? xn * std::sqrt(xn) + c * std::sqrt(std::sqrt(xn)) * vn : 0.0;
    if (fn <= 0.0 && vn < 0.0) {
      // Interpolate the zero crossing of the force between the two steps for the exit speed.
      const double f0 = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
      const double s = f0 > 0.0 ? f0 / (f0 - fn) : 1.0;
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

double hertz_damping_coefficient(double e, RestitutionModel model) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  const double formula = -2.0 * std::sqrt(5.0 / 6.0) * l / std::sqrt(l * l + kPi * kPi);
  if (model == RestitutionModel::Formula) return formula;
  // The inversion takes some ms; scenes use few distinct e, so remember them.
  static std::mutex mutex;
  static std::map<double, double> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(e); it != cache.end()) return it->second;
  // The clipped model's e falls from 1 towards 0 as c grows; bracket generously above the formula value.
  double hi = std::max(1.0, 4.0 * formula);
  while (hertz_clipped_restitution(hi) > e && hi < 1e3) hi *= 2.0;
  const double c = bisect_decreasing(hertz_clipped_restitution, e, 0.0, hi);
  cache.emplace(e, c);
  return c;
}

}  // namespace pavedem

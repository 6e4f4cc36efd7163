#include "pavedem/analysis/compaction.hpp"

#include <cmath>
#include <limits>

namespace pavedem::analysis {

namespace {
/// Value of column `get` at gyration n: exact row, else linear in log10(N) between neighbours, else NaN.
template <class Get>
double at_gyration(const std::vector<GyrationPoint>& p, int n, Get get) {
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p[k].gyration == n) return get(p[k]);
    if (p[k].gyration > n) {
      if (k == 0 || p[k - 1].gyration < 1) return std::numeric_limits<double>::quiet_NaN();
      const double a = std::log10(static_cast<double>(p[k - 1].gyration)),
                   b = std::log10(static_cast<double>(p[k].gyration));
      const double u = (std::log10(static_cast<double>(n)) - a) / (b - a);
      return get(p[k - 1]) + u * (get(p[k]) - get(p[k - 1]));
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}
}  // namespace

Volumetrics volumetrics(const std::vector<GyrationPoint>& points, int n_ini, int n_des, int n_max) {
  Volumetrics v;
  auto gmm = [](const GyrationPoint& q) { return q.gmm_percent; };
  auto height = [](const GyrationPoint& q) { return q.height_mm; };
  v.gmm_ini = at_gyration(points, n_ini, gmm);
  v.gmm_des = at_gyration(points, n_des, gmm);
  v.gmm_max = at_gyration(points, n_max, gmm);
  v.height_ini_mm = at_gyration(points, n_ini, height);
  v.height_des_mm = at_gyration(points, n_des, height);
  v.height_max_mm = at_gyration(points, n_max, height);
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int n = 0;
  for (const GyrationPoint& q : points)
    if (q.gyration >= std::max(1, n_ini) && q.gyration <= n_des) {
      const double x = std::log10(static_cast<double>(q.gyration));
      sx += x, sy += q.gmm_percent, sxx += x * x, sxy += x * q.gmm_percent, ++n;
    }
  const double d = n * sxx - sx * sx;
  if (n >= 2 && d > 0.0) {
    v.slope_per_decade = (n * sxy - sx * sy) / d;
    v.slope_intercept = (sy - v.slope_per_decade * sx) / n;
  } else {
    v.slope_per_decade = v.slope_intercept = std::numeric_limits<double>::quiet_NaN();
  }
  return v;
}

Vec3 mean_angular_velocity(const std::vector<Vec3>& omega) {
  Vec3 s = Vec3::Zero();
  for (const Vec3& w : omega) s += w;
  return omega.empty() ? s : Vec3(s / static_cast<double>(omega.size()));
}

double mean_combined_angular_velocity(const std::vector<Vec3>& omega) {
  double s = 0.0;
  for (const Vec3& w : omega) s += w.norm();
  return omega.empty() ? 0.0 : s / static_cast<double>(omega.size());
}

double effective_rotation(const std::vector<double>& t, const std::vector<double>& w, double* signed_out) {
  double area = 0.0, net = 0.0;
  for (std::size_t k = 1; k < t.size() && k < w.size(); ++k) {
    const double dt = t[k] - t[k - 1], a = w[k - 1], b = w[k];
    net += 0.5 * (a + b) * dt;
    if ((a >= 0.0) == (b >= 0.0)) {
      area += 0.5 * (std::abs(a) + std::abs(b)) * dt;
    } else {
      // The segment crosses zero: two triangles.
      const double tz = dt * std::abs(a) / (std::abs(a) + std::abs(b));
      area += 0.5 * std::abs(a) * tz + 0.5 * std::abs(b) * (dt - tz);
    }
  }
  if (signed_out) *signed_out = net;
  return area;
}

double compaction_increase_ratio(double rho_i, double rho_0) { return (rho_i - rho_0) / rho_0 * 100.0; }

}  // namespace pavedem::analysis

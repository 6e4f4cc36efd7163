#include "pavedem/calibration/fit.hpp"

#include <cmath>
#include <limits>

namespace pavedem::calibration {

double Covariance::standard_error(int k) const {
  return determined ? std::sqrt(cov(k, k)) : std::numeric_limits<double>::quiet_NaN();
}

double Covariance::correlation(int a, int b) const {
  return determined ? cov(a, b) / std::sqrt(cov(a, a) * cov(b, b)) : std::numeric_limits<double>::quiet_NaN();
}

Covariance covariance(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residuals) {
  Covariance c;
  const auto n = jacobian.rows(), p = jacobian.cols();
  c.dof = static_cast<int>(n - p);
  c.cov = Eigen::MatrixXd::Zero(p, p);
  if (c.dof <= 0 || p == 0) return c;
  c.s2 = residuals.squaredNorm() / static_cast<double>(c.dof);
  // (J^T J)^-1 = V S^-2 V^T from the singular values of J itself, which keeps the conditioning of J rather than
  // squaring it as J^T J would.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv.size() == p && sv(p - 1) > 1e-10 * sv(0)) || !std::isfinite(sv(0))) return c;
  const Eigen::MatrixXd v = svd.matrixV();
  const Eigen::VectorXd inv2 = sv.array().square().inverse();
  c.cov = c.s2 * v * inv2.asDiagonal() * v.transpose();
  c.determined = c.cov.allFinite();
  return c;
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  // The continued fraction converges fast for x < (a + 1) / (a + b + 2); otherwise use I_x(a,b) = 1 - I_1-x(b,a).
  if (x > (a + 1.0) / (a + b + 2.0)) return 1.0 - incomplete_beta(b, a, 1.0 - x);
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x)) / a;
  // Lentz's method for 1 / (1 + d1 / (1 + d2 / (1 + ...))).
  constexpr double tiny = 1e-300;
  double f = 1.0, cc = 1.0, d = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double num;
    if (i == 0)
      num = 1.0;
    else if (i % 2 == 0)
      num = (m * (b - m) * x) / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
    else
      num = -((a + m) * (a + b + m) * x) / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
    d = 1.0 + num * d;
    if (std::fabs(d) < tiny) d = tiny;
    d = 1.0 / d;
    cc = 1.0 + num / cc;
    if (std::fabs(cc) < tiny) cc = tiny;
    const double cd = cc * d;
    f *= cd;
    if (std::fabs(1.0 - cd) < 1e-15) break;
  }
  return front * (f - 1.0);
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof >= 1.0)) return std::numeric_limits<double>::quiet_NaN();
  if (p < 0.5) return -student_t_quantile(1.0 - p, dof);
  if (p == 0.5) return 0.0;
  // P(T <= t) = 1 - I_{dof / (dof + t^2)}(dof / 2, 1 / 2) / 2 for t > 0: bisection in t, monotone.
  auto cdf = [dof](double t) { return 1.0 - 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t)); };
  double lo = 0.0, hi = 1.0;
  while (cdf(hi) < p && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace pavedem::calibration

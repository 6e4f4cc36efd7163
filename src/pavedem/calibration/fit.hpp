// What the calibrations share (docs/calibration.md): the error of a fit that fails, and the statistics of a
// nonlinear least-squares optimum (covariance s^2 (J^T J)^-1 from the Jacobian, Student-t intervals).
#pragma once

#include <Eigen/Dense>
#include <stdexcept>

namespace pavedem::calibration {

/// A fit that did not converge, or whose optimum the data do not determine: exit code 5.
struct FitError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The linearised statistics of a least-squares optimum with Jacobian J (rows: residuals, columns: the free
/// parameters) and residuals r: s^2 = r.r / (N - P), covariance s^2 (J^T J)^-1.
struct Covariance {
  bool determined = false;  ///< J has full column rank (singular values above 1e-10 of the largest)
  int dof = 0;              ///< N - P
  double s2 = 0.0;          ///< residual variance
  Eigen::MatrixXd cov;      ///< P x P (zeros where not determined)
  double standard_error(int k) const;
  double correlation(int a, int b) const;
};
Covariance covariance(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residuals);

/// The p-quantile of Student's t distribution with `dof` degrees of freedom (0 < p < 1, dof >= 1); to 1e-10.
double student_t_quantile(double p, double dof);

/// The regularised incomplete beta function I_x(a, b) (a, b > 0, 0 <= x <= 1), by its continued fraction.
double incomplete_beta(double a, double b, double x);

}  // namespace pavedem::calibration

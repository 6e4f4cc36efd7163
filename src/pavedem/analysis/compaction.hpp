// Volumetric measures of a gyratory compaction curve and the paver measures of Wang et al. 2021 (docs/analysis.md).
#pragma once

#include <vector>

#include "pavedem/core/types.hpp"

namespace pavedem::analysis {

/// One row of gyrations.csv.
struct GyrationPoint {
  int gyration = 0;
  double height_mm = 0.0;
  double gmm_percent = 0.0;
};

struct Volumetrics {
  /// %Gmm at N_initial, N_design and N_maximum (linear in log N between the nearest rows; NaN beyond the record).
  double gmm_ini = 0.0, gmm_des = 0.0, gmm_max = 0.0;
  double height_ini_mm = 0.0, height_des_mm = 0.0, height_max_mm = 0.0;
  /// Densification slope: least-squares slope of %Gmm against log10(N) over N_ini <= N <= N_des, % per decade.
  double slope_per_decade = 0.0;
  double slope_intercept = 0.0;  ///< %Gmm at N = 1 on that line
};

/// `points` in increasing gyration order. Superpave's levels for 3 to 30 million ESALs are 8, 100, 160.
Volumetrics volumetrics(const std::vector<GyrationPoint>& points, int n_ini = 8, int n_des = 100, int n_max = 160);

/// Mean angular velocity per axis over a set of particles (signed components), rad/s.
Vec3 mean_angular_velocity(const std::vector<Vec3>& omega);
/// The combined value of a per-axis mean: its length, sqrt(wx^2 + wy^2 + wz^2).
inline double combined_angular_velocity(const Vec3& mean) { return mean.norm(); }
/// Liu et al. 2022's combined angular velocity, per particle and then averaged: the mean over the particles of
/// sqrt(wx^2 + wy^2 + wz^2) of each (never below the length of the mean vector; equal only when every particle
/// turns alike), rad/s; 0 for none.
double mean_combined_angular_velocity(const std::vector<Vec3>& omega);

/// Effective rotation of Wang et al. 2021 (section 4.3): the area between the curve of the mean angular velocity
/// about one axis and the time axis, integral of |w(t)| dt by the trapezoidal rule (rad); `signed_out`, when given,
/// receives the signed integral (the net rotation). `t` increasing.
double effective_rotation(const std::vector<double>& t, const std::vector<double>& w, double* signed_out = nullptr);

/// Compaction increase ratio of Wang et al. 2021 (eq. 5): (rho_i - rho_0) / rho_0 x 100 %, for a run i against the
/// reference run 0 (for example effective rotations at paving angle i and 0 degrees).
double compaction_increase_ratio(double rho_i, double rho_0);

}  // namespace pavedem::analysis

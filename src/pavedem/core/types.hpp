// Basic numeric types shared by every subsystem.
// Conventions (see docs/architecture.md): SI units, z up, right-handed world frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace pavedem {

using Vec3 = Eigen::Vector3d;     ///< world-frame vector (m, m/s, N, ... as stated at each use)
using Quat = Eigen::Quaterniond;  ///< unit quaternion, body frame -> world frame

/// Error in what the user gave us (scene, command line, input file): exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The simulation itself failed (unstable, non-finite state): exit code 3.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The run was stopped by a signal after writing a checkpoint: exit code 4.
struct InterruptedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr double kPi = 3.14159265358979323846;

/// Rotation by the vector `theta` (axis * angle, rad), exact for any angle.
inline Quat rotation_from_vector(const Vec3& theta) {
  const double angle = theta.norm();
  if (angle < 1e-300) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(angle, theta / angle));
}

/// Below this squared angle (rad^2) small_rotation() uses its series.
constexpr double kSeriesAngle2 = 1e-2;

/// cos(a/2) and sin(a/2)/a from a^2, for a below 0.1 rad (kSeriesAngle2): the series 1 - a^2/8 + a^4/384 -
/// a^6/46080 + a^8/10321920 and 1/2 - a^2/48 + a^4/3840 - a^6/645120 + a^8/185794560 are exact to double precision
/// there (the first term left out is below 3e-20). Summed from the largest term, so that below a = 1e-3 the last
/// two terms round away and the result is that of the series to a^4 alone. Also the integrator's (world/integrate.cpp).
[[gnu::always_inline]] inline void half_angle_series(double a2, double& c, double& s) {
  const double a4 = a2 * a2;
  c = 1.0 - a2 / 8.0 + a4 / 384.0 - a4 * a2 / 46080.0 + a4 * a4 / 10321920.0;
  s = 0.5 - a2 / 48.0 + a4 / 3840.0 - a4 * a2 / 645120.0 + a4 * a4 / 185794560.0;
}

/// The same rotation, without trigonometry for the angles of one time step (half_angle_series() below 0.1 rad).
inline Quat small_rotation(const Vec3& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 > kSeriesAngle2) return rotation_from_vector(theta);
  double c, s;
  half_angle_series(a2, c, s);
  return Quat(c, s * theta.x(), s * theta.y(), s * theta.z());
}

}  // namespace pavedem

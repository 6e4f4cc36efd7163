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

/// The same rotation, without trigonometry for the small angles of one time step: below 1e-3 rad the series
/// cos(a/2) = 1 - a^2/8 + a^4/384, sin(a/2)/a = 1/2 - a^2/48 + a^4/3840 are exact to double precision.
inline Quat small_rotation(const Vec3& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 > 1e-6) return rotation_from_vector(theta);
  const double c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0;
  const double s = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  return Quat(c, s * theta.x(), s * theta.y(), s * theta.z());
}

}  // namespace pavedem

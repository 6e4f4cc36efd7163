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

inline constexpr double kPi = 3.14159265358979323846;

/// Rotation by the vector `theta` (axis * angle, rad), exact for any angle.
inline Quat rotation_from_vector(const Vec3& theta) {
  const double angle = theta.norm();
  if (angle < 1e-300) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(angle, theta / angle));
}

}  // namespace pavedem

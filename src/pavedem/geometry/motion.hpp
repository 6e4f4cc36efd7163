// Prescribed and controlled motion of a rigid wall, as a list of components applied in order to the wall's t = 0
// pose. Each component maps a pose (point c, orientation q, velocity of c, angular velocity) to a new one:
//   velocity:  c += v * tau                               (tau = time since `start`, held after `end`)
//   rotation:  rotate the pose about a fixed `pivot` and `axis` by angle Omega * tau
//   vibration: c += A (sin(2 pi f tau + phi) - sin(phi)) d   (starts where the wall was placed)
//   servo:     c += s d, where s is integrated from the servo velocity, which is updated after every force
//              evaluation to drive the wall's reaction towards a target force (PFC-style servo).
//   gyration:  the gyratory mould's wobble: the pose is turned about `pivot` by
//              R = Rot(a, phi) Rot(b, theta) Rot(a, -phi), a = `axis` (the vertical), b = a x u (u = a's
//              unitOrthogonal(), the direction of the first tilt), phi = Omega tau + phase (precession), theta the
//              gyration angle (ramped over `ramp`). The mould's axis traces a cone of half-angle theta about a
//              and the mould does not spin about its own axis (beyond the precession's geometric
//              Omega (cos theta - 1), about Omega theta^2 / 2); its angular velocity is
//              Omega (a - R a) + theta' Rot(a, phi) b, so each wall point moves with the exact rigid velocity.
//   follow:    a plate inside a gyrating mould: the pose is translated (not turned) so that the point that was
//              on the vertical through `pivot` lies on the mould's tilted axis, R a through `pivot` (R and its
//              parameters as for gyration, at the height the earlier components left the point at):
//              c += h (R a / (R a . a) - a), h = (c - pivot) . a; its velocity follows from h' and (R a)'.
// Further kinds (a paver's screed) are added as components here.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "pavedem/core/types.hpp"

namespace pavedem {

struct MotionComponent {
  enum class Kind { Velocity, Rotation, Vibration, Servo, Gyration, Follow } kind = Kind::Velocity;
  /// The start of a component whose scenario has not yet started it (a time no run reaches; finite, so that the
  /// time since the start stays a number).
  static constexpr double kNotYet = 1e300;
  double start = 0.0;                                    ///< s
  double end = std::numeric_limits<double>::infinity();  ///< s
  // velocity
  Vec3 velocity = Vec3::Zero();  ///< m/s
  // rotation, gyration, follow (which takes the gyration's fields)
  Vec3 pivot = Vec3::Zero();      ///< m
  Vec3 axis = Vec3::UnitZ();      ///< unit; gyration: the precession axis (vertical)
  double angular_velocity = 0.0;  ///< rad/s (right-hand rule about axis); gyration: precession rate Omega
  // gyration (also `phase`, `ramp` for the angle)
  double angle = 0.0;  ///< gyration angle theta, rad
  // vibration
  double amplitude = 0.0;          ///< m
  double frequency = 0.0;          ///< Hz
  double phase = 0.0;              ///< rad
  Vec3 direction = Vec3::UnitZ();  ///< unit; vibration direction, servo advance direction
  // servo
  double target_force = 0.0;  ///< N, the reaction the servo holds (particles pushing back against `direction`)
  double gain = 0.0;          ///< m/(N s); 0 = automatic from the contact stiffness (alpha / (k dt))
  double alpha = 0.5;         ///< automatic gain factor
  double max_velocity = 1.0;  ///< m/s
  double ramp = 0.0;          ///< s over which the target (gyration: the angle) rises linearly from 0
  // servo state (checkpointed)
  double servo_offset = 0.0;    ///< s, m
  double servo_velocity = 0.0;  ///< ds/dt, m/s

  /// Active time since start at time t, clamped to [0, end - start].
  double tau(double t) const;
  bool active(double t) const { return t >= start && t <= end; }
};

struct WallMotion {
  std::vector<MotionComponent> components;
  bool has_servo() const;
};

}  // namespace pavedem

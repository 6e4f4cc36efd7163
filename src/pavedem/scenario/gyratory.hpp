// The Superpave gyratory compactor (issue 6): a specimen built from a mix design in a mould with two horizontal
// plates, settled under gravity, pressed by a servo-controlled ram and gyrated. The machine is made of ordinary
// walls with motion components (geometry/motion.hpp); this class builds them, decides when each phase starts (the
// scenario hook after every step), measures the specimen and tracks the sensor particles.
//
// Phases (simulated time; the lab's time is simulated time x speed_up, counted from the start of loading):
//   settling  gravity only, until the specimen is at rest: kinetic energy (translational + rotational) per unit
//             mass below `settle_ke` (checked every 64 steps once `settle_min` has passed), or at `settle_max`;
//   loading   the top plate is brought down to just above the highest particle (it touched nothing, so this is
//             free) and its servo raises the force to pressure x area over `pressure_ramp`; gyrating starts when
//             the ramp is over and the ram holds 95 % of that force (or `load_max` after the ramp at the latest);
//   gyrating  the mould wobbles (MotionComponent::Kind::Gyration) about the pivot at rpm x speed_up / 60 gyrations
//             per simulated second, its angle ramped over `angle_ramp` gyrations; the plates stay horizontal and
//             (plates = "follow", the default) are carried sideways with the mould's axis at their height; with
//             ram = "bottom" the top plate is locked where it stands and the bottom plate's servo holds the
//             pressure instead;
//   done      after `gyrations` gyrations: the run ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pavedem/core/binary.hpp"
#include "pavedem/mix/mix.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem {

/// The sensors' angle convention: the rotation from `q0` to `q` (q_rel = q0^-1 q) as ZYX Tait-Bryan angles,
/// R(q_rel) = Rz(z) Ry(y) Rx(x), in rad, each unwrapped to the turn nearest `near` (accumulated angles).
Vec3 accumulated_angles(const Quat& q0, const Quat& q, const Vec3& near);
/// The orientation whose accumulated angles from `q0` are `angles` (rad): q0 Rz Ry Rx.
Quat orientation_from_angles(const Quat& q0, const Vec3& angles);

/// A sensor particle (SmartRock / SmartKli): a sphere of its own diameter and material.
struct SensorSpec {
  std::string name;
  double diameter = 0.02;  ///< m
  int material = 0;
  double depth = 0.5;          ///< fraction of the specimen height from the top (unless has_position)
  Vec3 offset = Vec3::Zero();  ///< horizontal offset from the axis with `depth`, m
  bool has_position = false;
  Vec3 position = Vec3::Zero();  ///< m, world frame, where it is placed in the loose specimen
  double rate = 100.0;           ///< samples per second of lab time, Hz
  double face_area = 0.0;        ///< m^2 over which contact forces become stress; 0 = pi r^2
};

struct GyratorySettings {
  int material = 0;                 ///< mould and plates
  double radius = 0.05;             ///< inner radius of the mould, m
  double mould_height = 0.25;       ///< m (the simulated wall is extended upwards when the loose mix is taller)
  double angle = 1.25 * kPi / 180;  ///< gyration angle, rad
  double rpm = 30.0;                ///< gyrations per minute of the lab machine
  double speed_up = 1.0;            ///< simulated gyrations run this many times faster than the lab's
  double pressure = 600e3;          ///< Pa
  bool ram_top = true;              ///< which plate is servo-controlled (the other one is fixed)
  int gyrations = 100;
  enum class Pivot { Top, Bottom, Height } pivot = Pivot::Top;
  double pivot_height = 0.0;        ///< Pivot::Height: above the bottom plate, m
  /// plates = "follow": both plates are carried sideways with the mould's axis at their height (MotionComponent::
  /// Kind::Follow), as plates that fit inside the mould are; "fixed": they stay on the vertical through the pivot and
  /// the mould's wall sweeps past them (pavedem before 2026-12-18).
  bool plates_follow = true;
  // The four times below are multiplied by sqrt(simulation.density_scaling) in build() (see there).
  double pressure_ramp = 0.05;      ///< s (simulated)
  double load_max = 0.5;            ///< s: gyrating starts once the ram holds 95 % of its force, or this long after the ramp
  double angle_ramp = 1.0;          ///< gyrations
  double settle_ke = 1e-4;          ///< J/kg
  double settle_min = 0.05, settle_max = 1.0;  ///< s
  double max_velocity = 0.2;        ///< m/s, servo speed limit
  double servo_alpha = 0.5;         ///< automatic servo gain factor
  double loose_fraction = 0.3;      ///< solid fraction of the loose placement
  int lifts = 1;                    ///< placement in this many stacked layers
  int n_ini = 8, n_des = 100, n_max = 100;
  int layers = 44;                  ///< layers of layers.csv
  std::vector<int> layers_at;       ///< gyrations at which layers.csv is written; -1: the settled specimen
  std::vector<int> vtk_at;          ///< gyrations at which VTK snapshots are written; -1: the settled specimen
  int track_near = 0;               ///< per sensor, this many nearest particles also have their rotation recorded
  /// Simulated gyrations per second.
  double frequency() const { return rpm / 60.0 * speed_up; }
};

/// What a sensor particle reads at one sample (sensor frame, lab time units).
struct SensorReading {
  Vec3 angle_deg = Vec3::Zero();  ///< accumulated Euler angles (x roll, y pitch, z yaw), degrees
  Vec3 omega_deg_s = Vec3::Zero();
  Vec3 acc = Vec3::Zero();        ///< m/s^2
  Vec3 stress_kpa = Vec3::Zero();
};

class GyratoryCompactor {
 public:
  GyratorySettings settings;
  MixDesign mix;
  std::vector<SensorSpec> sensors;
  int aggregate_material = 0, fines_material = 0;
  bool coarse_estimate = false;  ///< volumetrics by the seed 004 estimate (fines omitted), else mass and height

  // Made by build().
  std::vector<std::string> groups;       ///< size classes, mastic, then "sensor"
  std::vector<bool> group_coarse;        ///< per group: coarse (counts as coarse in the seed 004 estimate)
  std::vector<std::size_t> group_count;  ///< particles per group
  std::vector<std::int32_t> group_of_id; ///< per particle id; -1 for particles not made here
  std::vector<std::int64_t> sensor_ids;  ///< particle id of each sensor
  /// Particles whose rotation is recorded like a sensor's (tracked.csv): the `track_near` nearest to each sensor
  /// in the loose placement, which depends on the mix and the seed only (not on the materials), so that runs with
  /// other contact parameters track the same particles.
  std::vector<std::int64_t> tracked_ids;
  std::vector<std::size_t> tracked_sensor;  ///< the sensor each tracked particle is near
  std::size_t wall_bottom = 0, wall_mould = 1, wall_top = 2;
  double loose_height = 0.0;             ///< m
  double coarse_volume = 0.0;            ///< solid volume of coarse spheres and sensors, m^3
  double solid_volume = 0.0;             ///< of every sphere made here, m^3
  double specimen_mass = 0.0;            ///< of every sphere made here (sensors too), kg: the simulated specimen

  /// Adds the sensors, the mix's spheres (loose, non-overlapping, in lifts) and the walls to `world`. Throws
  /// InputError when the spheres cannot be placed.
  void build(World& world, std::uint64_t seed);
  /// The longest the run can take (settle_max, loading, the gyrations), simulated s.
  double max_duration() const;

  enum class Phase : std::int32_t { Settling = 0, Loading = 1, Gyrating = 2, Done = 3 };
  struct State {
    Phase phase = Phase::Settling;
    double t_loading = -1.0;    ///< s, end of settling
    double t_gyration = -1.0;   ///< s, start of the gyrations
    std::int32_t gyration = -1; ///< last gyration reported
    bool settled_by_criterion = false;
  } state;

  /// The scenario hook, after every step: starts the next phase when due. Returns the number of the gyration just
  /// completed (0 when gyrating starts), or -1.
  int after_step(World& world);
  bool finished() const { return state.phase == Phase::Done; }
  const char* phase_name() const;

  double height(const World& w) const;     ///< between the plates' faces, m
  double ram_force(const World& w) const;  ///< the servo plate's reaction, N
  double ram_force_top(const World& w) const;  ///< the top plate's reaction (it loads the specimen first), N
  Volumetrics volumetrics(const World& w) const;
  /// The gyration's inertial number I = gamma_dot d sqrt(rho / p) (GDR MiDi 2004): gamma_dot = 2 pi f theta, the
  /// amplitude of the shear rate that a wobble of angle theta at f gyrations per simulated second imposes; d the
  /// volume-weighted mean diameter of the spheres made here; rho their inertial density (density scaling included);
  /// p the vertical pressure. Below about 1e-3 the specimen deforms quasi-statically and the speed-up factor and the
  /// density scaling do not change its response; above, inertia does.
  double inertial_number(const World& w) const;
  /// Packing fraction of `n` equal layers between the plates (exact sphere-slab volumes), with their mid heights
  /// above the bottom plate (m); with `height` > 0, of the layers up to that height above the bottom plate instead.
  std::vector<double> layer_packing(const World& w, int n, std::vector<double>& z_mid, double height = 0.0) const;
  /// From the bottom plate's face to the top of the highest particle, m (the settled specimen's height, before the
  /// top plate rests on it).
  double particle_height(const World& w) const;
  /// Layers and snapshots asked for at this gyration number are of the settled specimen, before loading.
  static constexpr int kSettled = -1;

  // Sensors: sampled from the start of loading, in lab time.
  double lab_time(double t) const { return (t - state.t_loading) * settings.speed_up; }
  bool recording() const { return state.t_loading >= 0.0; }
  /// Simulated time of sensor k's next sample.
  double next_sample(std::size_t k) const { return next_sample_[k]; }
  SensorReading read_sensor(const World& w, std::size_t k);
  /// Accumulated angles (deg) of tracked particle k, as read_sensor() gives them for a sensor; records them as the
  /// reference for the next unwrapping.
  Vec3 read_tracked(const World& w, std::size_t k);

  // Fusion (issue 8): the rotation state of a sensor in the lab sensor's convention, and setting it.
  /// Sensor k's accumulated angles (deg, unwrapped against its last reading, not recorded) and body-frame angular
  /// velocity in lab time (deg/s): what read_sensor() would report now.
  void sensor_rotation(const World& w, std::size_t k, Vec3& angle_deg, Vec3& omega_deg_s) const;
  /// Turns sensor k so that its accumulated angles are `angle_deg` (R = Rz(yaw) Ry(pitch) Rx(roll) relative to its
  /// orientation at the start of recording) and sets its body-frame angular velocity to `omega_deg_s` (lab time).
  void set_sensor_rotation(World& w, std::size_t k, const Vec3& angle_deg, const Vec3& omega_deg_s);

  void save(BinaryWriter& out) const;
  void restore(BinaryReader& in);

 private:
  void start_loading(World& world);
  void start_gyrating(World& world);
  /// Angles (rad) of body b (sensors 0..S-1, then the tracked particles) relative to its orientation at the start
  /// of recording, each unwrapped against the last recorded one.
  Vec3 body_angles(const World& w, std::size_t b, std::int64_t id) const;
  std::vector<Quat> q0_;           // orientations at the start of recording: sensors, then tracked particles
  std::vector<Vec3> last_angle_;   // last reported angles (rad), for unwrapping
  std::vector<double> next_sample_;
};

}  // namespace pavedem

// Rigid walls: an infinite plane (one-sided half-space), a finite disc (two-sided thin plate with a rim), the
// inner (or outer) surface of a finite cylinder, and a triangle mesh (two-sided; geometry/mesh.hpp). A wall's pose at
// time t comes from its motion (geometry/motion.hpp): a material point X0 of the wall at t = 0 is then at
// point + orientation (X0 - point0).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pavedem/core/types.hpp"
#include "pavedem/geometry/mesh.hpp"
#include "pavedem/geometry/motion.hpp"

namespace pavedem {

enum class WallShape { Plane, Disc, Cylinder, Mesh };

struct Wall {
  std::string name;
  WallShape shape = WallShape::Plane;
  int material = 0;
  // Geometry at t = 0 (world frame).
  Vec3 point0 = Vec3::Zero();  ///< plane: a point on it; disc: centre; cylinder: centre of the bottom end, m
  Vec3 axis0 = Vec3::UnitZ();  ///< plane: normal pointing into the particles' side; disc: normal; cylinder: axis
  double radius = 0.0;         ///< disc, cylinder, m
  double height = 0.0;         ///< cylinder length along the axis, m
  bool outer = false;          ///< cylinder: particles outside (true) or inside (false, a mould)
  double area = 0.0;           ///< loaded area for a pressure servo, m^2 (disc: pi r^2 unless given)
  /// Mesh: the triangles at t = 0, shared by the copies of the wall (a world's copy keeps the same shape).
  std::shared_ptr<const MeshWallShape> mesh;
  WallMotion motion;

  // Current pose (world frame), set by update_pose().
  Vec3 point = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  Quat orientation = Quat::Identity();  ///< rotation from the t = 0 pose
  Vec3 velocity = Vec3::Zero();         ///< velocity of `point`, m/s
  Vec3 omega = Vec3::Zero();            ///< angular velocity, rad/s

  // Loads of the current step (what the particles exert on the wall).
  Vec3 force = Vec3::Zero();   ///< N
  Vec3 torque = Vec3::Zero();  ///< about `point`, N m
  double stiffness = 0.0;      ///< sum of the tangent normal stiffness of its contacts, N/m
  double damping = 0.0;        ///< sum of the normal damping coefficients of its contacts, N s/m
  int contacts = 0;

  /// Sets point/axis/velocity/omega for time t.
  void update_pose(double t);
  /// Distance from a sphere (centre x, radius r) to this wall. Returns false when the gap exceeds `reach`;
  /// otherwise `overlap` (> 0 interpenetration) and the unit `normal` from the sphere centre towards the wall.
  bool probe(const Vec3& x, double r, double reach, double& overlap, Vec3& normal) const;
  /// Mesh: the contacts of a sphere with the mesh in its current pose, one per convex patch (sphere_mesh_contacts()),
  /// world frame; `scratch` holds the candidate triangles. Appends to `out`.
  void mesh_contacts(const Vec3& x, double r, double reach, std::vector<MeshContact>& out,
                     std::vector<int>& scratch) const;
  /// The same among the triangles `candidates` (a superset of those within reach, as mesh_candidates() gives).
  void mesh_contacts_among(const Vec3& x, double r, double reach, const std::vector<int>& candidates,
                           std::vector<MeshContact>& out) const;
  /// Appends to `out` the triangles that come within `range` of the sphere (centre x, radius r) now.
  void mesh_candidates(const Vec3& x, double r, double range, std::vector<int>& out, std::vector<int>& scratch) const;
  /// Where the world point x was at t = 0 in the wall's frame: point0 + orientation^-1 (x - point).
  Vec3 to_initial(const Vec3& x) const {
    return turned() ? Vec3(point0 + orientation.conjugate() * (x - point)) : Vec3(point0 + (x - point));
  }
  /// Where the wall's material point X0 (at t = 0) is now.
  Vec3 to_current(const Vec3& x0) const {
    return turned() ? Vec3(point + orientation * (x0 - point0)) : Vec3(point + (x0 - point0));
  }
  /// Whether the wall has turned from its pose at t = 0 (else its frame is only moved).
  bool turned() const { return orientation.w() != 1.0; }
  /// Velocity of the wall's material point at world position p.
  Vec3 velocity_at(const Vec3& p) const { return velocity + omega.cross(p - point); }
  /// Human-readable shape name ("plane", "disc", "cylinder", "mesh").
  const char* shape_name() const;
};

/// A motion component by where it lives: its wall's index and its index in that wall's list (both lists only grow,
/// so a handle taken when a machine is built stays valid).
struct MotionHandle {
  std::size_t wall = 0, component = 0;
  MotionComponent& in(std::vector<Wall>& walls) const { return walls[wall].motion.components[component]; }
  const MotionComponent& in(const std::vector<Wall>& walls) const { return walls[wall].motion.components[component]; }
};

}  // namespace pavedem

// [[wall]] and [[wall.motion]] (docs/config.md, "Walls").
#include <fmt/format.h>

#include <filesystem>
#include <limits>
#include <memory>

#include "pavedem/io/readers.hpp"
#include "pavedem/scenario/reading.hpp"

namespace pavedem::io::detail {

using config::Range;
using config::Section;

namespace {

void read_motion(Section& m, Wall& wall) {
  MotionComponent c;
  auto type = m.choice("type", {"velocity", "rotation", "vibration", "servo", "gyration", "follow"});
  if (!type) {
    if (!m.has("type"))
      m.error("type",
              "missing; expected \"velocity\", \"rotation\", \"vibration\", \"servo\", \"gyration\" or \"follow\"");
    m.finish();
    return;
  }
  c.start = m.number("start", 0.0, Range::non_negative());
  Range end_range = Range::non_negative();
  end_range.finite = false;  // `end = inf`: never stops, as when `end` is not given
  c.end = m.number("end", std::numeric_limits<double>::infinity(), end_range);
  if (c.end < c.start) m.error("end", "must not be before start");
  const Vec3 natural = wall.axis0;
  if (*type == "velocity") {
    c.kind = MotionComponent::Kind::Velocity;
    c.velocity = m.vec3("velocity").value_or(Vec3::Zero());
    if (!m.has("velocity")) m.error("velocity", "missing; expected [vx, vy, vz] in m/s");
  } else if (*type == "rotation") {
    c.kind = MotionComponent::Kind::Rotation;
    c.pivot = m.vec3("pivot").value_or(wall.point0);
    c.axis = unit_vector(m, "axis", Vec3::UnitZ());
    auto w = m.number("angular_velocity");
    auto rpm = m.number("rpm");
    if (w && rpm) m.error("rpm", "give angular_velocity (rad/s) or rpm, not both");
    if (!w && !rpm && !m.has("angular_velocity") && !m.has("rpm"))
      m.error("angular_velocity", "missing; expected rad/s (or give rpm)");
    c.angular_velocity = w ? *w : (rpm ? *rpm * 2.0 * kPi / 60.0 : 0.0);
  } else if (*type == "gyration" || *type == "follow") {
    c.kind = *type == "gyration" ? MotionComponent::Kind::Gyration : MotionComponent::Kind::Follow;
    c.pivot = m.vec3("pivot").value_or(wall.point0);
    c.axis = unit_vector(m, "axis", Vec3::UnitZ());
    c.angle = m.required_number("angle", Range::closed(0.0, kPi / 2.0));
    auto w = m.number("angular_velocity");
    auto rpm = m.number("rpm");
    if (w && rpm) m.error("rpm", "give angular_velocity (rad/s) or rpm, not both");
    if (!w && !rpm && !m.has("angular_velocity") && !m.has("rpm"))
      m.error("angular_velocity", "missing; expected the precession rate in rad/s (or give rpm)");
    c.angular_velocity = w ? *w : (rpm ? *rpm * 2.0 * kPi / 60.0 : 0.0);
    c.phase = m.number("phase", 0.0);
    c.ramp = m.number("ramp", 0.0, Range::non_negative());
  } else if (*type == "vibration") {
    c.kind = MotionComponent::Kind::Vibration;
    c.amplitude = m.required_number("amplitude", Range::non_negative());
    c.frequency = m.required_number("frequency", Range::non_negative());
    c.phase = m.number("phase", 0.0);
    c.direction = unit_vector(m, "direction", natural);
  } else {
    c.kind = MotionComponent::Kind::Servo;
    auto f = m.number("force", Range::non_negative());
    auto p = m.number("pressure", Range::non_negative());
    if (f && p) m.error("pressure", "give force (N) or pressure (Pa), not both");
    if (!f && !p && !m.has("force") && !m.has("pressure")) m.error("force", "missing; give force (N) or pressure (Pa)");
    if (p) {
      if (wall.area <= 0.0) m.error("pressure", "the wall has no area: give the wall an `area` (m^2)");
      c.target_force = *p * wall.area;
    } else if (f) {
      c.target_force = *f;
    }
    c.direction = unit_vector(m, "direction", natural);
    c.gain = m.number("gain", 0.0, Range::non_negative());
    c.alpha = m.number("alpha", 0.5, Range::left_open(0.0, 1.0));
    c.max_velocity = m.number("max_velocity", 1.0, Range::positive());
    c.ramp = m.number("ramp", 0.0, Range::non_negative());
  }
  m.finish();
  wall.motion.components.push_back(c);
}

}  // namespace

/// kind = "mesh": the STL file placed by scale, rotation and offset; `point` (the pose's reference, about which
/// loads are taken and rotations pivot by default) defaults to the centre of its bounding box.
void read_mesh(Section& s, Wall& w, const std::filesystem::path& base) {
  w.shape = WallShape::Mesh;
  const double scale = s.number("scale", 1.0, Range::positive());
  const Vec3 rotation = s.vec3("rotation").value_or(Vec3::Zero());
  const Vec3 offset = s.vec3("offset").value_or(Vec3::Zero());
  w.area = s.number("area", 0.0, Range::positive());
  auto path = s.string("path");
  if (!path) {
    if (!s.has("path")) s.error("path", "missing; expected the STL file of the mesh (relative to the scene)");
    return;
  }
  const std::filesystem::path file =
      std::filesystem::path(*path).is_absolute() ? std::filesystem::path(*path) : base / *path;
  TriangleMesh mesh;
  try {
    mesh = read_stl(file.string());
    if (mesh.triangles.empty()) throw InputError(file.string() + ": the mesh has no triangles");
    const std::string problem = mesh.orientation_problem();
    if (!problem.empty()) throw InputError(file.string() + ": " + problem);
  } catch (const InputError& e) {
    s.error("path", e.what());
    return;
  }
  mesh.transform(scale, rotation, offset);
  auto shape = std::make_shared<const MeshWallShape>(std::move(mesh), file.string());
  const auto given = s.vec3("point");
  w.point0 = given.value_or(0.5 * (shape->lo + shape->hi));
  w.mesh = std::move(shape);
}

void read_wall(Section& s, std::size_t index, World& world, const std::filesystem::path& base) {
  Wall w;
  w.name = s.string("name").value_or(std::to_string(index));
  auto kind = s.choice("kind", {"plane", "disc", "cylinder", "mesh"});
  if (!kind && !s.has("kind")) s.error("kind", "missing; expected \"plane\", \"disc\", \"cylinder\" or \"mesh\"");
  w.material = material_ref(s, "material", world);
  const bool mesh = kind && *kind == "mesh";
  if (mesh) {
    read_mesh(s, w, base);
  } else {
    w.point0 = s.vec3("point").value_or(Vec3::Zero());
    if (!s.has("point")) s.error("point", "missing; expected [x, y, z] in m");
  }
  if (mesh) {
    // Placed by its file, scale, rotation and offset (read_mesh).
  } else if (kind && *kind == "cylinder") {
    w.shape = WallShape::Cylinder;
    w.axis0 = unit_vector(s, "axis", Vec3::UnitZ());
    w.radius = s.required_number("radius", Range::positive());
    w.height = s.required_number("height", Range::positive());
    auto side = s.choice("side", {"inner", "outer"});
    w.outer = side && *side == "outer";
    w.area = s.number("area", kPi * w.radius * w.radius, Range::positive());
  } else {
    w.shape = kind && *kind == "disc" ? WallShape::Disc : WallShape::Plane;
    w.axis0 = unit_vector(s, "normal", Vec3::UnitZ());
    if (!s.has("normal")) s.error("normal", "missing; expected [nx, ny, nz]");
    if (w.shape == WallShape::Disc) {
      w.radius = s.required_number("radius", Range::positive());
      w.area = s.number("area", kPi * w.radius * w.radius, Range::positive());
    } else {
      w.area = s.number("area", 0.0, Range::positive());
    }
  }
  w.point = w.point0;
  w.axis = w.axis0;
  for (Section& m : s.subs("motion")) read_motion(m, w);
  s.finish();
  world.walls.push_back(std::move(w));
}

}  // namespace pavedem::io::detail

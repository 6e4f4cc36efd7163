#include "pavedem/geometry/wall.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pavedem {

double MotionComponent::tau(double t) const { return std::clamp(t, start, std::max(start, end)) - start; }

namespace {

/// The gyration's turn R at time t and, while it moves, its angular velocity (motion.hpp, gyration).
void gyration_turn(const MotionComponent& m, double t, Quat& r, Vec3& wr) {
  const double tau = m.tau(t);
  const bool ramping = m.ramp > 0.0 && tau < m.ramp;
  // Upright until the start (a ramp of 0 tilts the mould at once, then).
  const double theta = t < m.start ? 0.0 : ramping ? m.angle * tau / m.ramp : m.angle;
  const double phi = m.angular_velocity * tau + m.phase;
  const Vec3 b = m.axis.cross(m.axis.unitOrthogonal());
  const Quat spin(Eigen::AngleAxisd(phi, m.axis));
  r = spin * Quat(Eigen::AngleAxisd(theta, b)) * spin.conjugate();
  wr = m.angular_velocity * (m.axis - r * m.axis) + (ramping ? m.angle / m.ramp : 0.0) * (spin * b);
}

}  // namespace

bool WallMotion::has_servo() const {
  return std::any_of(components.begin(), components.end(),
                     [](const MotionComponent& c) { return c.kind == MotionComponent::Kind::Servo; });
}

void Wall::update_pose(double t) {
  Vec3 c = point0;
  Quat q = Quat::Identity();
  Vec3 vc = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  for (const MotionComponent& m : motion.components) {
    const double tau = m.tau(t);
    const bool moving = t >= m.start && t < m.end;
    switch (m.kind) {
      case MotionComponent::Kind::Velocity:
        c += m.velocity * tau;
        if (moving) vc += m.velocity;
        break;
      case MotionComponent::Kind::Rotation: {
        const Quat r(Eigen::AngleAxisd(m.angular_velocity * tau, m.axis));
        c = m.pivot + r * (c - m.pivot);
        q = r * q;
        vc = r * vc;
        w = r * w;
        if (moving) {
          const Vec3 wr = m.angular_velocity * m.axis;
          w += wr;
          vc += wr.cross(c - m.pivot);
        }
        break;
      }
      case MotionComponent::Kind::Vibration: {
        const double arg = 2.0 * kPi * m.frequency * tau + m.phase;
        c += m.amplitude * (std::sin(arg) - std::sin(m.phase)) * m.direction;
        if (moving) vc += m.amplitude * 2.0 * kPi * m.frequency * std::cos(arg) * m.direction;
        break;
      }
      case MotionComponent::Kind::Servo:
        c += m.servo_offset * m.direction;
        vc += m.servo_velocity * m.direction;
        break;
      case MotionComponent::Kind::Gyration: {
        Quat r;
        Vec3 wr;
        gyration_turn(m, t, r, wr);
        c = m.pivot + r * (c - m.pivot);
        q = r * q;
        vc = r * vc;
        w = r * w;
        if (moving) {
          w += wr;
          vc += wr.cross(c - m.pivot);
        }
        break;
      }
      case MotionComponent::Kind::Follow: {
        Quat r;
        Vec3 wr;
        gyration_turn(m, t, r, wr);
        const Vec3& a = m.axis;
        const Vec3 u = r * a, du = moving ? Vec3(wr.cross(u)) : Vec3::Zero();
        const double h = (c - m.pivot).dot(a), dh = vc.dot(a), ua = u.dot(a), dua = du.dot(a);
        c += h * (u / ua - a);
        vc += dh * (u / ua - a) + h * (du / ua - u * (dua / (ua * ua)));
        break;
      }
    }
  }
  point = c;
  orientation = q;
  axis = (q * axis0).normalized();
  velocity = vc;
  omega = w;
}

bool Wall::probe(const Vec3& x, double r, double reach, double& overlap, Vec3& normal) const {
  const Vec3 p = x - point;
  switch (shape) {
    case WallShape::Plane: {
      const double d = p.dot(axis);
      if (d - r > reach) return false;
      overlap = r - d;
      normal = -axis;
      return true;
    }
    case WallShape::Disc: {
      const double h = p.dot(axis);
      Vec3 radial = p - h * axis;
      const double rho = radial.norm();
      if (rho > radius) radial *= radius / rho;
      const Vec3 to_wall = radial - p;  // from the centre of the sphere to the nearest point of the disc
      const double d = to_wall.norm();
      if (d - r > reach) return false;
      overlap = r - d;
      normal = d > 1e-14 * r ? Vec3(to_wall / d) : Vec3(h >= 0.0 ? -axis : axis);
      return true;
    }
    case WallShape::Cylinder: {
      const double h = p.dot(axis);
      if (h < 0.0 || h > height) return false;  // the ends are closed by other walls (plates)
      const Vec3 radial = p - h * axis;
      const double rho = radial.norm();
      const Vec3 out = rho > 1e-14 * radius ? Vec3(radial / rho) : Vec3(axis.unitOrthogonal());
      const double gap = outer ? (rho - radius) - r : (radius - rho) - r;
      if (gap > reach) return false;
      overlap = -gap;
      normal = outer ? Vec3(-out) : out;
      return true;
    }
    case WallShape::Mesh: {
      // The nearest point of the mesh (two-sided): the deepest contact, or the smallest gap.
      thread_local std::vector<int> candidates;
      const Vec3 x0 = to_initial(x);
      const double range = r + std::max(reach, 0.0);
      mesh->grid.candidates(x0 - Vec3::Constant(range), x0 + Vec3::Constant(range), candidates);
      double best = std::numeric_limits<double>::infinity();
      ClosestPoint nearest;
      for (int t : candidates) {
        const ClosestPoint c = closest_point(mesh->mesh, t, x0);
        if (c.distance < best) best = c.distance, nearest = c, nearest.index = t;
      }
      if (!(best - r <= reach)) return false;
      overlap = r - best;
      const Vec3 to = nearest.point - x0;
      normal = orientation * (best > 1e-14 * r ? Vec3(to / best) : Vec3(-mesh->mesh.normals[nearest.index]));
      return true;
    }
  }
  return false;
}

void Wall::mesh_contacts(const Vec3& x, double r, double reach, std::vector<MeshContact>& out,
                         std::vector<int>& scratch) const {
  const Vec3 x0 = to_initial(x);
  const double range = r + std::max(reach, 0.0);
  mesh->grid.candidates(x0 - Vec3::Constant(range), x0 + Vec3::Constant(range), scratch);
  mesh_contacts_among(x, r, reach, scratch, out);
}

void Wall::mesh_candidates(const Vec3& x, double r, double range, std::vector<int>& out,
                           std::vector<int>& scratch) const {
  const Vec3 x0 = to_initial(x);
  const double reach = r + range;
  mesh->grid.candidates(x0 - Vec3::Constant(reach), x0 + Vec3::Constant(reach), scratch);
  for (int t : scratch)
    if (closest_point(mesh->mesh, t, x0).distance <= reach) out.push_back(t);
}

void Wall::mesh_contacts_among(const Vec3& x, double r, double reach, const std::vector<int>& candidates,
                               std::vector<MeshContact>& out) const {
  const Vec3 x0 = to_initial(x);
  const std::size_t first = out.size();
  sphere_mesh_contacts(mesh->mesh, candidates, x0, r, reach, out);
  const bool turn = turned();
  for (std::size_t c = first; c < out.size(); ++c) {
    out[c].point = to_current(out[c].point);
    if (turn) out[c].normal = orientation * out[c].normal;
  }
}

const char* Wall::shape_name() const {
  switch (shape) {
    case WallShape::Plane:
      return "plane";
    case WallShape::Disc:
      return "disc";
    case WallShape::Cylinder:
      return "cylinder";
    case WallShape::Mesh:
      return "mesh";
  }
  return "?";
}

}  // namespace pavedem

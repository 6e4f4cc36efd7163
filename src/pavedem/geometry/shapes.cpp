#include "pavedem/geometry/shapes.hpp"

#include <cmath>

#include <fmt/format.h>

namespace pavedem {

TriangleMesh box_mesh(double lx, double ly, double lz) {
  if (!(lx > 0.0 && ly > 0.0 && lz > 0.0))
    throw InputError(fmt::format("a box needs three positive edge lengths, not {:g} x {:g} x {:g} m", lx, ly, lz));
  TriangleMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.emplace_back((k & 1 ? 0.5 : -0.5) * lx, (k & 2 ? 0.5 : -0.5) * ly, (k & 4 ? 0.5 : -0.5) * lz);
  // Each face's corners counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  m.build_topology();
  return m;
}

double helicoid_turn_area(double r0, double r1, double pitch) {
  const double c = pitch / (2.0 * kPi);
  auto f = [&](double r) {
    const double s = std::sqrt(r * r + c * c);
    return r * s + c * c * std::log(r + s);
  };
  return kPi * (f(r1) - f(r0));
}

TriangleMesh rectangle_mesh(double lx, double ly, int nx, int ny) {
  TriangleMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.vertices.emplace_back(lx * (double(i) / nx - 0.5), ly * (double(j) / ny - 0.5), 0.0);
  auto v = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  m.build_topology();
  return m;
}

TriangleMesh auger_mesh(double shaft_radius, double flight_radius, double pitch, double length, int segments) {
  if (!(shaft_radius > 0.0 && flight_radius > shaft_radius && pitch > 0.0 && length > 0.0))
    throw InputError(
        fmt::format("an auger needs 0 < shaft radius < flight radius and a positive pitch and length, not "
                    "{:g}, {:g}, {:g}, {:g} m",
                    shaft_radius, flight_radius, pitch, length));
  if (segments < 8) throw InputError(fmt::format("an auger needs at least 8 segments a turn, not {}", segments));
  TriangleMesh m;
  auto vertex = [&](const Vec3& p) {
    m.vertices.push_back(p);
    return static_cast<int>(m.vertices.size()) - 1;
  };
  // The flight: rings of points from r0 to r1, about as far apart as the steps along the rim (so that the triangles
  // stay near square and the area converges as the square of the segments), at steps of the angle along the helix.
  const double c = pitch / (2.0 * kPi);
  const int steps = std::max(1, static_cast<int>(std::ceil(segments * length / pitch - 1e-9)));
  const double dtheta = length / c / steps;
  const int rings = std::max(
      2, static_cast<int>(std::lround(segments * (flight_radius - shaft_radius) / (2.0 * kPi * flight_radius))));
  std::vector<int> prev, cur;
  for (int k = 0; k <= steps; ++k) {
    const double th = k * dtheta;
    cur.clear();
    for (int j = 0; j <= rings; ++j) {
      const double r = shaft_radius + (flight_radius - shaft_radius) * j / rings;
      cur.push_back(vertex(Vec3(c * th, r * std::cos(th), r * std::sin(th))));
    }
    if (k > 0)
      for (int j = 0; j < rings; ++j) {
        m.triangles.push_back({prev[j], prev[j + 1], cur[j + 1]});
        m.triangles.push_back({prev[j], cur[j + 1], cur[j]});
      }
    std::swap(prev, cur);
  }
  // The shaft: a tube of `segments` sides from x = 0 to x = length, normals outwards, capped at both ends.
  std::vector<int> a(segments), b(segments);
  for (int k = 0; k < segments; ++k) {
    const double th = 2.0 * kPi * k / segments;
    a[k] = vertex(Vec3(0.0, shaft_radius * std::cos(th), shaft_radius * std::sin(th)));
    b[k] = vertex(Vec3(length, shaft_radius * std::cos(th), shaft_radius * std::sin(th)));
  }
  const int ca = vertex(Vec3::Zero()), cb = vertex(Vec3(length, 0.0, 0.0));
  for (int k = 0; k < segments; ++k) {
    const int n = (k + 1) % segments;
    m.triangles.push_back({a[k], a[n], b[n]});
    m.triangles.push_back({a[k], b[n], b[k]});
    m.triangles.push_back({ca, a[n], a[k]});
    m.triangles.push_back({cb, b[k], b[n]});
  }
  m.build_topology();
  return m;
}

}  // namespace pavedem

#include "pavedem/output/output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <tuple>

namespace pavedem::output {

void put_series(BinaryWriter& w, const Series& s) {
  w.put<std::uint64_t>(s.size());
  for (const auto& [t, name] : s) w.put(t), w.put_string(name);
}

void get_series(BinaryReader& r, Series& s) {
  const auto n = r.get<std::uint64_t>();
  if (n > (1u << 30)) throw InputError("the checkpoint is truncated or corrupt");
  s.clear();
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = r.get<double>();
    s.emplace_back(t, r.get_string());
  }
}

namespace {

std::string base64(const void* data, std::size_t n) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i < n) {
    unsigned v = p[i] << 16;
    if (i + 1 < n) v |= p[i + 1] << 8;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < n ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// A binary DataArray: base64 of (UInt64 byte count, then the values), as VTK's XML readers expect with
/// header_type="UInt64".
template <class T>
std::string data_array(const char* type, const char* name, int components, const std::vector<T>& values) {
  const std::uint64_t bytes = values.size() * sizeof(T);
  std::string raw(sizeof(bytes) + bytes, '\0');
  std::memcpy(raw.data(), &bytes, sizeof(bytes));
  if (bytes) std::memcpy(raw.data() + sizeof(bytes), values.data(), bytes);
  return fmt::format(
      "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">{}</DataArray>\n", type,
      name, components, base64(raw.data(), raw.size()));
}

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = v[i][c];
  return out;
}

std::string polydata(std::size_t npoints, const std::string& points, const std::string& point_data, std::size_t nverts,
                     const std::string& verts, std::size_t npolys, const std::string& polys, std::size_t nlines = 0,
                     const std::string& lines = "", const std::string& cell_data = "") {
  std::string s = "<?xml version=\"1.0\"?>\n";
  s += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  s += "  <PolyData>\n";
  s += fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
      "NumberOfPolys=\"{}\">\n",
      npoints, nverts, nlines, npolys);
  s += "      <PointData>\n" + point_data + "      </PointData>\n";
  if (!cell_data.empty()) s += "      <CellData>\n" + cell_data + "      </CellData>\n";
  s += "      <Points>\n" + points + "      </Points>\n";
  if (nverts) s += "      <Verts>\n" + verts + "      </Verts>\n";
  if (nlines) s += "      <Lines>\n" + lines + "      </Lines>\n";
  if (npolys) s += "      <Polys>\n" + polys + "      </Polys>\n";
  s += "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return s;
}

}  // namespace

void write_particles_vtp(const std::string& path, const World& world, const IdArrays& extra) {
  const Particles& P = world.particles;
  const std::size_t n = P.size();
  // Points in id order, whatever order the particles are stored in.
  std::vector<std::size_t> at(n);
  for (std::size_t id = 0; id < n; ++id) at[id] = world.index_of_id(static_cast<std::int64_t>(id));
  auto gather3 = [&](const std::vector<Vec3>& v) {
    std::vector<double> out(3 * n);
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) out[3 * k + c] = v[at[k]][c];
    return out;
  };
  std::vector<std::int64_t> conn(n), offs(n), ids(n);
  std::vector<double> radius(n);
  std::vector<std::int32_t> mat(n);
  for (std::size_t k = 0; k < n; ++k) {
    conn[k] = static_cast<std::int64_t>(k);
    offs[k] = static_cast<std::int64_t>(k + 1);
    ids[k] = P.id[at[k]];
    radius[k] = P.radius[at[k]];
    mat[k] = P.material[at[k]];
  }
  std::string pd;
  pd += data_array("Float64", "radius", 1, radius);
  pd += data_array("Int64", "id", 1, ids);
  pd += data_array("Float64", "velocity", 3, gather3(P.v));
  pd += data_array("Float64", "angular_velocity", 3, gather3(P.omega));
  pd += data_array("Int32", "material", 1, mat);
  for (const auto& [name, values] : extra) pd += data_array("Int32", name.c_str(), 1, values);
  const std::string pts = data_array("Float64", "Points", 3, gather3(P.x));
  const std::string verts = data_array("Int64", "connectivity", 1, conn) + data_array("Int64", "offsets", 1, offs);
  write_atomic(path, polydata(n, pts, pd, n, verts, 0, ""));
}

void write_walls_vtp(const std::string& path, const World& world, double plane_size) {
  std::vector<Vec3> pts;
  std::vector<std::int64_t> conn, offs;
  std::vector<std::int32_t> wall_id;
  const int seg = 48;
  for (std::size_t w = 0; w < world.walls.size(); ++w) {
    const Wall& wall = world.walls[w];
    const Vec3 a = wall.axis, u = a.unitOrthogonal(), v = a.cross(u);
    const std::int64_t base = static_cast<std::int64_t>(pts.size());
    auto tri = [&](std::int64_t p, std::int64_t q, std::int64_t r) {
      conn.insert(conn.end(), {base + p, base + q, base + r});
      offs.push_back(static_cast<std::int64_t>(conn.size()));
    };
    if (wall.shape == WallShape::Mesh) {
      for (const Vec3& v : wall.mesh->mesh.vertices) pts.push_back(wall.to_current(v));
      for (const auto& t : wall.mesh->mesh.triangles) tri(t[0], t[1], t[2]);
    } else if (wall.shape == WallShape::Plane) {
      const double h = 0.5 * plane_size;
      for (int c = 0; c < 4; ++c) pts.push_back(wall.point + ((c & 1) ? h : -h) * u + ((c & 2) ? h : -h) * v);
      tri(0, 1, 3);
      tri(0, 3, 2);
    } else if (wall.shape == WallShape::Disc) {
      pts.push_back(wall.point);
      for (int k = 0; k < seg; ++k) {
        const double phi = 2.0 * kPi * k / seg;
        pts.push_back(wall.point + wall.radius * (std::cos(phi) * u + std::sin(phi) * v));
      }
      for (int k = 0; k < seg; ++k) tri(0, 1 + k, 1 + (k + 1) % seg);
    } else {
      for (int k = 0; k < seg; ++k) {
        const double phi = 2.0 * kPi * k / seg;
        const Vec3 r = wall.radius * (std::cos(phi) * u + std::sin(phi) * v);
        pts.push_back(wall.point + r);
        pts.push_back(wall.point + r + wall.height * a);
      }
      for (int k = 0; k < seg; ++k) {
        const int k1 = (k + 1) % seg;
        tri(2 * k, 2 * k1, 2 * k1 + 1);
        tri(2 * k, 2 * k1 + 1, 2 * k + 1);
      }
    }
    wall_id.resize(pts.size(), static_cast<std::int32_t>(w));
  }
  const std::string pd = data_array("Int32", "wall", 1, wall_id);
  const std::string p = data_array("Float64", "Points", 3, flatten(pts));
  const std::string polys = data_array("Int64", "connectivity", 1, conn) + data_array("Int64", "offsets", 1, offs);
  write_atomic(path, polydata(pts.size(), p, pd, 0, "", offs.size(), polys));
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, file] : entries)
    s += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, file);
  s += "  </Collection>\n</VTKFile>\n";
  write_atomic(path, s);
}

std::vector<ContactRecord> loaded_contacts(const World& world) {
  const Particles& P = world.particles;
  std::vector<ContactRecord> out;
  const ContactSet& pp = world.particle_contacts();
  for (std::size_t k = 0; k < pp.size(); ++k) {
    if (pp.active[k] != 1) continue;
    const std::uint32_t i = pp.i[k], j = pp.j[k];
    const Vec3 d = P.x[j] - P.x[i];
    const double dist = d.norm();
    ContactRecord c;
    c.normal = d / dist;
    c.overlap = P.radius[i] + P.radius[j] - dist;
    c.point = P.x[i] + (P.radius[i] - 0.5 * c.overlap) * c.normal;
    c.fn = pp.normal_force[k];
    c.ft = (pp.force[k] + c.fn * c.normal).norm();  // force on i = tangential - f_n n
    c.force = pp.force[k];
    c.ri = P.radius[i];
    c.rj = P.radius[j];
    c.i = P.id[i];
    c.j = P.id[j];
    if (c.i > c.j) std::swap(c.i, c.j), std::swap(c.ri, c.rj), c.normal = -c.normal, c.force = -c.force;
    out.push_back(c);
  }
  const ContactSet& pw = world.wall_contacts();
  for (std::size_t k = 0; k < pw.size(); ++k) {
    if (pw.active[k] != 1) continue;
    const std::uint32_t i = pw.i[k];
    const Wall& w = world.walls[pw.j[k]];
    ContactRecord c;
    if (!w.probe(P.x[i], P.radius[i], P.radius[i], c.overlap, c.normal)) continue;  // a loaded contact is nearer
    c.point = P.x[i] + (P.radius[i] - 0.5 * c.overlap) * c.normal;
    c.fn = pw.normal_force[k];
    c.ft = (pw.force[k] + c.fn * c.normal).norm();
    c.force = pw.force[k];
    c.ri = P.radius[i];
    c.i = P.id[i];
    c.j = static_cast<std::int64_t>(pw.j[k]);
    c.wall = true;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const ContactRecord& a, const ContactRecord& b) {
    return std::tie(a.wall, a.i, a.j) < std::tie(b.wall, b.i, b.j);
  });
  return out;
}

void write_contacts_csv(const std::string& path, const World& world) {
  const std::vector<ContactRecord> cs = loaded_contacts(world);
  std::string s = "i,j,j_wall,x,y,z,nx,ny,nz,fn,ft,overlap,particles,fx,fy,fz,ri,rj\n";
  for (const ContactRecord& c : cs)
    s += fmt::format(
        "{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},"
        "{:.9g},{:.9g}\n",
        c.i, c.j, c.wall ? 1 : 0, c.point.x(), c.point.y(), c.point.z(), c.normal.x(), c.normal.y(), c.normal.z(), c.fn,
        c.ft, c.overlap, world.particles.size(), c.force.x(), c.force.y(), c.force.z(), c.ri, c.rj);
  write_atomic(path, s);
}

void write_contacts_vtp(const std::string& path, const World& world) {
  // Force chains for ParaView: one line per loaded contact between the two centres (a wall contact ends at its
  // contact point), with the normal and tangential force as cell data (colour or tube radius by "fn").
  const std::vector<ContactRecord> cs = loaded_contacts(world);
  const Particles& P = world.particles;
  std::vector<double> pts;
  std::vector<std::int64_t> conn, offs;
  std::vector<double> fn, ft;
  std::vector<std::int32_t> wall;
  for (const ContactRecord& c : cs) {
    const Vec3 a = P.x[world.index_of_id(c.i)];
    const Vec3 b = c.wall ? c.point : P.x[world.index_of_id(c.j)];
    for (const Vec3& p : {a, b}) {
      pts.insert(pts.end(), {p.x(), p.y(), p.z()});
      conn.push_back(static_cast<std::int64_t>(conn.size()));
    }
    offs.push_back(static_cast<std::int64_t>(conn.size()));
    fn.push_back(c.fn);
    ft.push_back(c.ft);
    wall.push_back(c.wall ? 1 : 0);
  }
  const std::string cells =
      data_array("Float64", "fn", 1, fn) + data_array("Float64", "ft", 1, ft) + data_array("Int32", "wall", 1, wall);
  const std::string lines = data_array("Int64", "connectivity", 1, conn) + data_array("Int64", "offsets", 1, offs);
  write_atomic(path, polydata(pts.size() / 3, data_array("Float64", "Points", 3, pts), "", 0, "", 0, "", cs.size(),
                              lines, cells));
}

}  // namespace pavedem::output

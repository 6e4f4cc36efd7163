#include "pavedem/geometry/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>

namespace pavedem {

// ---- grid -----------------------------------------------------------------------------------------------------

void TriangleGrid::build(const TriangleMesh& mesh) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  if (mesh.vertices.empty()) lo = hi = Vec3::Zero();
  double size = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    size += (a.cwiseMax(b).cwiseMax(c) - a.cwiseMin(b).cwiseMin(c)).maxCoeff();
  }
  const Vec3 span = hi - lo;
  cell = mesh.triangles.empty() ? 1.0 : size / static_cast<double>(mesh.triangles.size());
  cell = std::max(cell, 1e-9 * std::max(1.0, span.maxCoeff()));
  // At most about 2 million cells: coarser where the triangles are many and small in a large box.
  const double cells = (span / cell + Vec3::Ones()).prod();
  if (cells > 2e6) cell *= std::cbrt(cells / 2e6);
  origin = lo;
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(std::floor(span[d] / cell)) + 1);
  const std::size_t nc = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  std::vector<std::vector<int>> lists(nc);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    std::array<int, 3> c0{}, c1{};
    for (int d = 0; d < 3; ++d) {
      c0[d] =
          std::clamp(static_cast<int>(std::floor((std::min({a[d], b[d], c[d]}) - origin[d]) / cell)), 0, dims[d] - 1);
      c1[d] =
          std::clamp(static_cast<int>(std::floor((std::max({a[d], b[d], c[d]}) - origin[d]) / cell)), 0, dims[d] - 1);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          lists[(static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x].push_back(static_cast<int>(t));
  }
  start.assign(nc + 1, 0);
  items.clear();
  for (std::size_t k = 0; k < nc; ++k) {
    items.insert(items.end(), lists[k].begin(), lists[k].end());
    start[k + 1] = static_cast<int>(items.size());
  }
}

void TriangleGrid::candidates(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const {
  out.clear();
  std::array<int, 3> c0{}, c1{};
  for (int d = 0; d < 3; ++d) {
    const double a = std::floor((lo[d] - origin[d]) / cell), b = std::floor((hi[d] - origin[d]) / cell);
    if (b < 0.0 || a > dims[d] - 1) return;  // the box misses the grid, so every triangle
    c0[d] = static_cast<int>(std::max(a, 0.0));
    c1[d] = static_cast<int>(std::min(b, static_cast<double>(dims[d] - 1)));
  }
  for (int z = c0[2]; z <= c1[2]; ++z)
    for (int y = c0[1]; y <= c1[1]; ++y)
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const std::size_t c = (static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x;
        out.insert(out.end(), items.begin() + start[c], items.begin() + start[c + 1]);
      }
  if (c0 != c1) {
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
}

MeshWallShape::MeshWallShape(TriangleMesh m, std::string from) : mesh(std::move(m)), source(std::move(from)) {
  grid.build(mesh);
  lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
}

// ---- topology -------------------------------------------------------------------------------------------------

namespace {
void bound_triangles(TriangleMesh& m) {
  m.boxes.resize(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 &a = m.vertices[m.triangles[t][0]], &b = m.vertices[m.triangles[t][1]],
               &c = m.vertices[m.triangles[t][2]];
    m.boxes[t] = {a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)};
  }
}
}  // namespace

void TriangleMesh::build_topology() {
  const int nv = static_cast<int>(vertices.size());
  normals.clear();
  edges.clear();
  triangle_edges.assign(triangles.size(), {0, 0, 0});
  vertex_faces.assign(vertices.size(), {});
  std::map<std::pair<int, int>, int> edge_of;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int v : tri)
      if (v < 0 || v >= nv)
        throw InputError(fmt::format("triangle {} names vertex {}, not one of the {} vertices", t, v, nv));
    const Vec3 n = (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
    const double scale = std::max({(vertices[tri[1]] - vertices[tri[0]]).squaredNorm(),
                                   (vertices[tri[2]] - vertices[tri[0]]).squaredNorm(),
                                   (vertices[tri[2]] - vertices[tri[1]]).squaredNorm()});
    if (!(n.norm() > 1e-12 * scale))
      throw InputError(fmt::format("triangle {} has no area (its vertices are on one line)", t));
    normals.push_back(n.normalized());
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(tri[k], tri[(k + 1) % 3]), b = std::max(tri[k], tri[(k + 1) % 3]);
      auto [it, fresh] = edge_of.try_emplace({a, b}, static_cast<int>(edges.size()));
      if (fresh) edges.push_back(Edge{a, b, {}});
      edges[it->second].faces.push_back(static_cast<int>(t));
      triangle_edges[t][k] = it->second;
      vertex_faces[tri[k]].push_back(static_cast<int>(t));
    }
  }
  bound_triangles(*this);
}

void TriangleMesh::transform(double scale, const Vec3& rotation_deg, const Vec3& offset) {
  const double d = kPi / 180.0;
  const Quat q = Quat(Eigen::AngleAxisd(rotation_deg.z() * d, Vec3::UnitZ())) *
                 Quat(Eigen::AngleAxisd(rotation_deg.y() * d, Vec3::UnitY())) *
                 Quat(Eigen::AngleAxisd(rotation_deg.x() * d, Vec3::UnitX()));
  for (Vec3& v : vertices) v = q * (scale * v) + offset;
  for (Vec3& n : normals) n = (q * n).normalized();  // a positive scale keeps every normal's direction
  bound_triangles(*this);
}

std::string TriangleMesh::orientation_problem() const {
  // Edge k of triangle t runs from vertex k to vertex k + 1; its direction along the stored edge (v0 < v1).
  auto forward = [&](int t, int e) {
    for (int k = 0; k < 3; ++k)
      if (triangle_edges[t][k] == e) return triangles[t][k] == edges[e].v0;
    return true;
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto& f = edges[e].faces;
    if (f.size() > 2)
      return fmt::format("{} triangles share the edge between vertices {} and {} (at most two may)", f.size(),
                         edges[e].v0, edges[e].v1);
    if (f.size() == 2 && forward(f[0], static_cast<int>(e)) == forward(f[1], static_cast<int>(e)))
      return fmt::format("triangles {} and {} share an edge but face opposite ways (one of them is inverted)", f[0],
                         f[1]);
  }
  return "";
}

double TriangleMesh::surface_area() const {
  double a = 0.0;
  for (const auto& t : triangles)
    a += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return a;
}

// ---- STL --------------------------------------------------------------------------------------------------------

namespace {

/// Adds a triangle of three points, merging a point equal (to the bit) to one already there.
struct MeshBuilder {
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index;
  void add(const std::array<Vec3, 3>& p) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = index.try_emplace({p[k].x(), p[k].y(), p[k].z()}, static_cast<int>(mesh.vertices.size()));
      if (fresh) mesh.vertices.push_back(p[k]);
      tri[k] = it->second;
    }
    mesh.triangles.push_back(tri);
  }
};

TriangleMesh finish(MeshBuilder& b, const std::string& source) {
  if (b.mesh.triangles.empty()) throw InputError(source + ": the STL file holds no triangle");
  for (const Vec3& v : b.mesh.vertices)
    if (!v.allFinite()) throw InputError(source + ": a vertex is not a finite number");
  try {
    b.mesh.build_topology();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", source, e.what()));
  }
  return std::move(b.mesh);
}

float read_f32(const char* p) {
  float f;
  std::memcpy(&f, p, 4);  // STL is little-endian, as every machine pavedem builds for
  return f;
}

TriangleMesh parse_binary(const std::string& bytes, const std::string& source, std::uint32_t n) {
  MeshBuilder b;
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* p = bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // past the facet's normal
    std::array<Vec3, 3> v;
    for (int k = 0; k < 3; ++k) v[k] = Vec3(read_f32(p + 12 * k), read_f32(p + 12 * k + 4), read_f32(p + 12 * k + 8));
    b.add(v);
  }
  return finish(b, source);
}

TriangleMesh parse_ascii(const std::string& text, const std::string& source) {
  MeshBuilder b;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  auto fail = [&](const std::string& what) { throw InputError(fmt::format("{}:{}: {}", source, number, what)); };
  // The expected keywords in order: solid, then per facet "facet normal", "outer loop", 3 x "vertex", "endloop",
  // "endfacet", until "endsolid".
  enum class Want { Solid, Facet, Loop, Vertex, EndLoop, EndFacet } want = Want::Solid;
  std::array<Vec3, 3> v;
  int nv = 0;
  bool ended = false;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream words(line);
    std::string w;
    if (!(words >> w)) continue;
    if (ended) fail(fmt::format("'{}' after endsolid", w));
    switch (want) {
      case Want::Solid:
        if (w != "solid") fail("expected 'solid NAME' (an ASCII STL file begins with it)");
        want = Want::Facet;
        break;
      case Want::Facet:
        if (w == "endsolid") {
          ended = true;
          break;
        }
        if (w != "facet") fail(fmt::format("expected 'facet normal nx ny nz' or 'endsolid', not '{}'", w));
        want = Want::Loop;
        break;
      case Want::Loop: {
        std::string loop;
        if (w != "outer" || !(words >> loop) || loop != "loop") fail("expected 'outer loop'");
        want = Want::Vertex;
        nv = 0;
        break;
      }
      case Want::Vertex: {
        double x, y, z;
        if (w != "vertex" || !(words >> x >> y >> z)) fail("expected 'vertex x y z'");
        std::string extra;
        if (words >> extra) fail(fmt::format("'{}' after the vertex's three numbers", extra));
        v[nv++] = Vec3(x, y, z);
        if (nv == 3) want = Want::EndLoop;
        break;
      }
      case Want::EndLoop:
        if (w != "endloop") fail("expected 'endloop' (a facet has three vertices)");
        want = Want::EndFacet;
        break;
      case Want::EndFacet:
        if (w != "endfacet") fail("expected 'endfacet'");
        b.add(v);
        want = Want::Facet;
        break;
    }
  }
  if (!ended) {
    number = std::max<std::size_t>(number, 1);
    fail(want == Want::Solid ? "empty: expected 'solid NAME'" : "the file ends before 'endsolid'");
  }
  return finish(b, source);
}

}  // namespace

TriangleMesh parse_stl(const std::string& bytes, const std::string& source) {
  if (bytes.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50 * static_cast<std::size_t>(n)) return parse_binary(bytes, source, n);
  }
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && bytes.compare(first, 5, "solid") == 0) return parse_ascii(bytes, source);
  if (bytes.size() >= 84)
    throw InputError(
        fmt::format("{}: neither an ASCII STL (it does not begin with 'solid') nor a binary one ({} "
                    "bytes, where its count of triangles needs 84 + 50 x that count)",
                    source, bytes.size()));
  throw InputError(fmt::format("{}: not an STL file ({} bytes)", source, bytes.size()));
}

TriangleMesh read_stl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the STL file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_stl(ss.str(), path);
}

std::string binary_stl(const TriangleMesh& mesh, const std::string& header) {
  std::string out(80, ' ');
  std::copy_n(header.begin(), std::min<std::size_t>(header.size(), 80), out.begin());
  auto put_u32 = [&](std::uint32_t u) { out.append(reinterpret_cast<const char*>(&u), 4); };
  auto put_vec = [&](const Vec3& v) {
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(v[k]);
      out.append(reinterpret_cast<const char*>(&f), 4);
    }
  };
  put_u32(static_cast<std::uint32_t>(mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    put_vec(mesh.normals.size() == mesh.triangles.size() ? mesh.normals[t] : Vec3::Zero());
    for (int v : mesh.triangles[t]) put_vec(mesh.vertices[v]);
    out.append(2, '\0');
  }
  return out;
}

// ---- closest points and contacts ---------------------------------------------------------------------------------

ClosestPoint closest_point(const TriangleMesh& mesh, int t, const Vec3& x) {
  // The Voronoi regions of the triangle's vertices, edges and face, tested in turn (Ericson, Real-Time Collision
  // Detection, 5.1.5); a point on a region's boundary goes to the vertex or edge.
  const auto& tri = mesh.triangles[t];
  const auto& te = mesh.triangle_edges[t];
  const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
  const Vec3 ab = b - a, ac = c - a, ap = x - a;
  ClosestPoint r;
  auto at = [&](const Vec3& p, MeshFeature f, int index) {
    r.point = p;
    r.feature = f;
    r.index = index;
    r.distance = (x - p).norm();
    return r;
  };
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return at(a, MeshFeature::Vertex, tri[0]);
  const Vec3 bp = x - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return at(b, MeshFeature::Vertex, tri[1]);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return at(a + d1 / (d1 - d3) * ab, MeshFeature::Edge, te[0]);
  const Vec3 cp = x - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return at(c, MeshFeature::Vertex, tri[2]);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return at(a + d2 / (d2 - d6) * ac, MeshFeature::Edge, te[2]);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return at(b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b), MeshFeature::Edge, te[1]);
  const double denom = 1.0 / (va + vb + vc);
  return at(a + ab * (vb * denom) + ac * (vc * denom), MeshFeature::Face, t);
}

void sphere_mesh_contacts(const TriangleMesh& mesh, const std::vector<int>& candidates, const Vec3& x, double r,
                          double reach, std::vector<MeshContact>& out) {
  const double limit = r + reach;
  const double tol = 1e-10 * r;  // rounding in the distances of one point computed from two triangles
  // An edge or vertex stands for its patch only where no triangle that shares it comes nearer to the centre, nor
  // as near (within rounding) on a feature of more dimensions: a centre just inside a face's edge is nearest that
  // face, though the next triangle's edge is as near to within the square of the offset.
  auto rank = [](MeshFeature f) { return f == MeshFeature::Face ? 2 : f == MeshFeature::Edge ? 1 : 0; };
  // Each candidate's closest point, once (a triangle whose box or plane is out of reach: none, its distance
  // infinite); the
  // triangles round an edge or vertex are looked up among them (candidates ascending), else computed.
  thread_local std::vector<ClosestPoint> near;
  near.resize(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const int t = candidates[k];
    const Vec3& a = mesh.vertices[mesh.triangles[t][0]];
    const auto& box = mesh.boxes[t];
    if ((x.array() + limit < box[0].array()).any() || (x.array() - limit > box[1].array()).any() ||
        std::abs(mesh.normals[t].dot(x - a)) > limit) {
      near[k].distance = std::numeric_limits<double>::infinity();
      continue;
    }
    near[k] = closest_point(mesh, t, x);
  }
  const bool sorted = std::is_sorted(candidates.begin(), candidates.end());
  auto closest_of = [&](int f) {
    if (sorted) {
      const auto it = std::lower_bound(candidates.begin(), candidates.end(), f);
      if (it != candidates.end() && *it == f && std::isfinite(near[it - candidates.begin()].distance))
        return near[it - candidates.begin()];
    }
    return closest_point(mesh, f, x);
  };
  auto dominated = [&](const std::vector<int>& faces, double distance, MeshFeature feature) {
    return std::any_of(faces.begin(), faces.end(), [&](int f) {
      const ClosestPoint o = closest_of(f);
      return o.distance < distance - tol || (rank(o.feature) > rank(feature) && o.distance <= distance + tol);
    });
  };
  const std::size_t first = out.size();
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const int t = candidates[k];
    const ClosestPoint& c = near[k];
    if (!(c.distance <= limit)) continue;
    if (c.feature == MeshFeature::Edge && dominated(mesh.edges[c.index].faces, c.distance, c.feature)) continue;
    if (c.feature == MeshFeature::Vertex && dominated(mesh.vertex_faces[c.index], c.distance, c.feature)) continue;
    // An edge or vertex is reported once, by the first of its triangles; and a point that two triangles both
    // claim by rounding (on their shared edge, one calls it its face, the other its edge) once.
    if (std::any_of(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), [&](const MeshContact& m) {
          return (c.feature != MeshFeature::Face && m.feature == c.feature && m.index == c.index) ||
                 (m.point - c.point).squaredNorm() <= tol * tol;
        }))
      continue;
    MeshContact m;
    m.point = c.point;
    m.overlap = r - c.distance;
    m.normal = c.distance > 0.0 ? Vec3((c.point - x) / c.distance) : Vec3(-mesh.normals[t]);
    m.triangle = t;
    m.feature = c.feature;
    m.index = c.index;
    out.push_back(m);
  }
}

}  // namespace pavedem

// Triangle meshes for walls of any shape (a paver's tools, a hopper): read from STL (binary or ASCII), placed by
// scale, rotation and offset, with the adjacency that sphere contact needs, and the contacts of a sphere with a mesh,
// one per convex patch of surface.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pavedem/core/types.hpp"

namespace pavedem {

/// A triangle mesh. Vertices shared by triangles are stored once (an STL file's copies of one point, equal to the
/// bit, are merged when it is read), so that edges and vertices know the triangles that meet there.
struct TriangleMesh {
  std::vector<Vec3> vertices;                 ///< m
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, counter-clockwise about the normal
  std::vector<Vec3> normals;                  ///< unit normal of each triangle (right-handed from its vertex order)

  struct Edge {
    int v0 = 0, v1 = 0;      ///< its vertices, v0 < v1
    std::vector<int> faces;  ///< the triangles that share it (one on an open boundary, two on a closed surface)
  };
  std::vector<Edge> edges;
  std::vector<std::array<int, 3>> triangle_edges;  ///< edges of each triangle: (v0 v1), (v1 v2), (v2 v0)
  std::vector<std::vector<int>> vertex_faces;      ///< the triangles that meet at each vertex
  std::vector<std::array<Vec3, 2>> boxes;          ///< each triangle's bounding box (lowest, highest corner), m

  /// Builds normals, edges and adjacency from `vertices` and `triangles`. Throws InputError (the caller names the
  /// file) for a triangle with a vertex index out of range or without area.
  void build_topology();
  /// Scales about the origin, rotates about x, then y, then z (degrees, fixed axes), then moves by `offset` (m).
  void transform(double scale, const Vec3& rotation_deg, const Vec3& offset);
  double surface_area() const;
  /// "" when every edge shared by two triangles is walked in opposite directions by them (a consistent
  /// orientation, as an STL file's outward normals need); else which two triangles disagree, or which edge more
  /// than two triangles share.
  std::string orientation_problem() const;
};

/// The triangles of a mesh by cell of a uniform grid over its bounding box, for finding those near a point.
struct TriangleGrid {
  Vec3 origin = Vec3::Zero();  ///< the grid's lowest corner, m
  double cell = 1.0;           ///< edge of a cubic cell, m
  std::array<int, 3> dims{1, 1, 1};
  std::vector<int> start, items;  ///< cell c's triangles: items[start[c] .. start[c + 1])

  /// Cells of about the triangles' mean size (their bounding boxes' largest side), at most about 2 million in all.
  void build(const TriangleMesh& mesh);
  /// Every triangle whose bounding box may meet the box [lo, hi] (a superset), each once, ascending; appends to
  /// `out` after clearing it.
  void candidates(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const;
};

/// A mesh wall's shape: its mesh where it stands at t = 0 (the wall's pose moves it) and the grid over it.
struct MeshWallShape {
  TriangleMesh mesh;
  TriangleGrid grid;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< bounding box of the vertices, m
  std::string source;                         ///< where the mesh came from (a file's path), for messages

  /// Builds the grid and the bounding box from `mesh` (topology built).
  explicit MeshWallShape(TriangleMesh m, std::string from = "");
};

/// Reads an STL file, binary or ASCII (told apart by their content, not by the name). Errors are InputError naming
/// the file, and for ASCII the line: "tool.stl:12: expected 'vertex x y z'".
TriangleMesh read_stl(const std::string& path);
/// The same from the file's bytes; `source` names it in errors.
TriangleMesh parse_stl(const std::string& bytes, const std::string& source);
/// A binary STL of the mesh (80-byte header, float32 normals and vertices).
std::string binary_stl(const TriangleMesh& mesh, const std::string& header = "pavedem");

/// Which part of a triangle a point is closest to.
enum class MeshFeature { Face, Edge, Vertex };

struct ClosestPoint {
  Vec3 point = Vec3::Zero();
  MeshFeature feature = MeshFeature::Face;
  int index = 0;  ///< Face: the triangle; Edge: the edge (TriangleMesh::edges); Vertex: the vertex
  double distance = 0.0;
};

/// The point of triangle `t` closest to `x`, and the feature it lies on. A point on a triangle's boundary belongs to
/// the edge or vertex there, not to the face, so that two triangles meeting at an edge report the same feature.
ClosestPoint closest_point(const TriangleMesh& mesh, int t, const Vec3& x);

/// A contact of a sphere with a mesh.
struct MeshContact {
  Vec3 point = Vec3::Zero();    ///< the mesh's point nearest the sphere's centre, m
  Vec3 normal = Vec3::UnitZ();  ///< unit, from the sphere's centre towards the mesh (as Wall::probe gives it)
  double overlap = 0.0;         ///< > 0 interpenetration, m (negative: a gap within reach)
  int triangle = 0;             ///< a triangle the point lies on
  MeshFeature feature = MeshFeature::Face;
  int index = 0;  ///< the feature's index, as in ClosestPoint
};

/// The contacts of a sphere (centre x, radius r) with the triangles `candidates` of the mesh (those that may lie
/// within reach: every triangle within `reach` of the sphere's surface must be among them), one per convex patch.
/// Each triangle whose face (inside) is nearest gives a contact; an edge or a vertex gives one, however many
/// triangles share it, only when none of them comes nearer to the centre than it does. So a sphere on a flat or
/// convex surface gets one contact where it lies over a shared edge or vertex, and a sphere in a concave corner one
/// per face it touches. The mesh is two-sided: the normal
/// points from the centre to the nearest point, whichever side the sphere is on. Appends to `out`.
void sphere_mesh_contacts(const TriangleMesh& mesh, const std::vector<int>& candidates, const Vec3& x, double r,
                          double reach, std::vector<MeshContact>& out);

}  // namespace pavedem

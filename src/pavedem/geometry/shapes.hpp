// Built-in shapes as triangle meshes, for tools that need no STL file: a box (a screed plate, a tamper bar, a
// hopper wall) and an auger (a helical flight round its shaft). Each is built in its own frame (stated per shape),
// then placed like any mesh (TriangleMesh::transform).
#pragma once

#include "pavedem/geometry/mesh.hpp"

namespace pavedem {

/// A closed box of edge lengths (lx, ly, lz), m, centred on the origin with its edges along x, y, z: 12 triangles,
/// normals outwards.
TriangleMesh box_mesh(double lx, double ly, double lz);

/// The rectangle [-lx/2, lx/2] x [-ly/2, ly/2] at z = 0 cut into nx x ny cells of two triangles each, normals +z:
/// a base plate, or a flat surface whose contacts cross triangle edges and vertices.
TriangleMesh rectangle_mesh(double lx, double ly, int nx, int ny);

/// An auger along +x from x = 0 to x = `length`: a helical flight (a helicoid of zero thickness, the surface swept
/// by the segment from radius `shaft_radius` to `flight_radius` turning once per `pitch` along x, right-handed for a
/// positive pitch) round a shaft (the closed tube of `shaft_radius`, its two ends capped). `segments` per turn
/// (>= 8) of the helix and of the shaft's circle. The flight is two-sided, as every mesh is for contact.
TriangleMesh auger_mesh(double shaft_radius, double flight_radius, double pitch, double length, int segments = 48);

/// The area of one turn of a helicoid between radii r0 and r1 with rise c = pitch / (2 pi) per radian:
/// pi [r s + c^2 ln(r + s)] from r0 to r1, s = sqrt(r^2 + c^2) (the closed form the auger's mesh converges to).
double helicoid_turn_area(double r0, double r1, double pitch);

}  // namespace pavedem

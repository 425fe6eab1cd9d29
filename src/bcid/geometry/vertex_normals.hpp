// Vertex normals of a triangle surface, angle-weighted (Thuermer and Wuethrich 1998): the
// weights make the normal independent of how the faces around a vertex are triangulated, and
// they are the pseudo-normals that give the inside/outside sign of a closest point on the flat
// surface (Baerentzen and Aanaes 2005).
#pragma once

#include <bcid/core/types.hpp>

#include <array>
#include <vector>

namespace bcid::geometry {

/// Unit outward normal of the triangle p0, p1, p2 (m), counter-clockwise seen from outside.
Vec3 face_normal(const Vec3& p0, const Vec3& p1, const Vec3& p2);

/// Unit normals (#F) of the faces (#F x 3) over positions (#V x 3, m).
std::vector<Vec3> face_normals(const MatX3& positions, const MatX3i& faces);

/// Unit vertex normals (#V x 3): the sum of the incident face normals, each weighted by the
/// face's angle at the vertex (rad), normalised; zero rows for vertices used by no face.
/// Throws bcid::Error for a degenerate triangle (see check_triangles) or a vertex whose
/// weighted normals cancel.
MatX3 vertex_normals(const MatX3& positions, const MatX3i& faces);

/// The unit normals of the faces incident to each vertex (#V sets; empty for vertices used by
/// no face): the orientation of a vertex on a crease, corner or spike, where the averaged
/// normal can point away from every face. Throws like face_normals.
std::vector<std::vector<Vec3>> incident_face_normals(const MatX3& positions, const MatX3i& faces);

/// The faces around each vertex split into sectors by creases: edges whose two faces' unit
/// normals (`face_normals`, #F) have a dot product below `crease_cosine`, and open or
/// non-manifold edges. A vertex with two or more sectors lies on a crease or a corner.
struct CornerSectors {
    std::vector<std::array<int, 3>> sector;  ///< (#F) per face corner, its sector at that vertex, 0 .. count - 1
    std::vector<int> count;                  ///< (#V) sectors at each vertex; 0 for vertices used by no face
};
CornerSectors corner_sectors(const MatX3i& faces, Index num_vertices, const std::vector<Vec3>& face_normals,
                             double crease_cosine);

}  // namespace bcid::geometry

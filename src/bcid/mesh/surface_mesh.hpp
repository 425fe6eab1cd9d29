// The triangulated surface (positions and outward triangles), SI units.
#pragma once

#include <bcid/core/types.hpp>

#include <string>
#include <vector>

namespace bcid::mesh {

/// A triangle surface: positions (#V x 3, m) and faces (#F x 3 indices, outward).
struct SurfaceMesh {
    MatX3 positions;
    MatX3i faces;

    [[nodiscard]] Index num_vertices() const { return positions.rows(); }
    [[nodiscard]] Index num_faces() const { return faces.rows(); }
};

/// Total area (m^2) of the surface.
double surface_area(const SurfaceMesh& surface);

/// Enclosed volume (m^3) by the divergence theorem; positive for a closed outward surface.
double enclosed_volume(const SurfaceMesh& surface);

/// Throws bcid::Error, naming `source`, if the surface is empty, has a non-finite coordinate, an
/// index out of range or a triangle with a repeated vertex.
void check_surface(const SurfaceMesh& surface, const std::string& source);

/// Throws bcid::Error, naming `source` and the offending edge, unless every edge has exactly two
/// incident triangles with opposite orientation (closed and consistently oriented).
void check_closed(const SurfaceMesh& surface, const std::string& source);

/// The vertices of a closed, consistently oriented surface (check_closed) whose triangles form
/// more than one fan: where two parts of the surface touch at a point (a pinch), ascending.
std::vector<Index> pinched_vertices(const SurfaceMesh& surface);

/// check_closed, and throws bcid::Error naming `source` and the first vertex whose triangles form
/// more than one fan (every vertex fan must be one disc).
void check_closed_manifold(const SurfaceMesh& surface, const std::string& source);

}  // namespace bcid::mesh

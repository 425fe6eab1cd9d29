// The triangulated surface (positions and outward triangles), SI units.
#pragma once

#include <bcid/core/types.hpp>

#include <string>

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

/// Throws bcid::Error, naming `source` and the offending edge or vertex, unless every edge has
/// exactly two incident triangles with opposite orientation and every vertex fan is one disc.
void check_closed_manifold(const SurfaceMesh& surface, const std::string& source);

}  // namespace bcid::mesh

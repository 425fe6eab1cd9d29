// Distances between two boundary surfaces: vertex-to-surface distances both ways, their mean
// and maximum (the vertex-sampled symmetric Hausdorff distance).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

namespace bcid::metrics {

/// Distances from the vertices of one surface to the other surface.
struct DirectedDistance {
    VecX distance;      ///< (#V of the source surface) distance to the flat triangles (m)
    double mean = 0.0;  ///< m
    double max = 0.0;   ///< m
};

/// Both directed distances and their symmetric aggregates.
struct SurfaceDistance {
    DirectedDistance truth_to_registered;
    DirectedDistance registered_to_truth;
    double mean = 0.0;       ///< mean over the distances of both directions together (m)
    double hausdorff = 0.0;  ///< max of both maxima (m)
};

/// Distance (m) from every vertex of `from` used by a face to the flat triangles of `to` (exact
/// closest points: geometry::PnSurface in Flat mode). Throws bcid::Error for a degenerate
/// triangle of `to` or an empty surface.
DirectedDistance directed_surface_distance(const mesh::SurfaceMesh& from,
                                           const mesh::SurfaceMesh& to);

/// Symmetric vertex-to-surface distances between the truth and the registered surface (m).
SurfaceDistance surface_distance(const mesh::SurfaceMesh& truth,
                                 const mesh::SurfaceMesh& registered);

}  // namespace bcid::metrics

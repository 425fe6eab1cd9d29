// Boundary surface of a tet mesh: the faces used by exactly one tet, oriented outward.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <string>

namespace bcid::mesh {

/// Boundary faces of a tet mesh, indexed into the volume's nodes.
struct BoundarySurface {
    MatX3i faces;      ///< (#F x 3) volume node indices, outward for positively oriented tets
    VecXi nodes;       ///< sorted volume indices of the nodes on the boundary
    VecXi face_tets;   ///< (#F) the tet each face belongs to

    /// The surface with compact vertex numbering (vertex k is volume node nodes[k]).
    [[nodiscard]] SurfaceMesh compact(const MatX3& positions) const;
};

/// Boundary faces of `tets` over `num_nodes` nodes; throws bcid::Error if a face is shared by
/// more than two tets.
BoundarySurface extract_boundary(const MatX4i& tets, Index num_nodes);

/// Boundary surface of `tets`, checked to be a closed, edge- and vertex-manifold surface;
/// throws bcid::Error naming `source` otherwise.
BoundarySurface extract_closed_boundary(const MatX3& positions, const MatX4i& tets,
                                        const std::string& source);

}  // namespace bcid::mesh

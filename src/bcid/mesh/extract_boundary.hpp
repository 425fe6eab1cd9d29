// Boundary surface of a tet mesh: the faces used by exactly one tet, oriented outward.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <string>
#include <vector>

namespace bcid::mesh {

/// Boundary faces of a tet mesh, indexed into the volume's nodes.
struct BoundarySurface {
    MatX3i faces;      ///< (#F x 3) volume node indices, outward for positively oriented tets
    VecXi nodes;       ///< sorted volume indices of the nodes on the boundary
    VecXi face_tets;   ///< (#F) the tet each face belongs to
    /// Volume nodes where two parts of the boundary touch at a point (their boundary triangles
    /// form more than one fan), ascending; extract_closed_boundary accepts them
    std::vector<Index> pinched;

    /// The surface with compact vertex numbering (vertex k is volume node nodes[k]).
    [[nodiscard]] SurfaceMesh compact(const MatX3& positions) const;
};

/// Boundary faces of `tets` over `num_nodes` nodes; throws bcid::Error if a face is shared by
/// more than two tets.
BoundarySurface extract_boundary(const MatX4i& tets, Index num_nodes);

/// Boundary surface of `tets`, checked to be closed and edge-manifold (every edge in two
/// triangles of opposite orientation); throws bcid::Error naming `source` otherwise. Vertices
/// where parts of it touch at a point (real meshes have them: SOFA's armadillo at one vertex)
/// are accepted and listed in `pinched`: the FE model does not mind them, and the surface's
/// normal there averages the fans. describe_pinched() words them for a warning.
BoundarySurface extract_closed_boundary(const MatX3& positions, const MatX4i& tets,
                                        const std::string& source);

/// One line for a warning about b.pinched ("" when there are none).
std::string describe_pinched(const BoundarySurface& b);

}  // namespace bcid::mesh

// Sharp features (edges and corners) of the FE boundary surface, found once at rest, to which
// the control points on the target's sharp features bind.
#pragma once

#include <bcid/core/types.hpp>

#include <array>
#include <vector>

namespace bcid::registration {

/// Sharp edges and corners of a boundary surface (volume node indices).
struct MeshFeatures {
    std::vector<std::array<Index, 2>> edges;  ///< boundary edges with a dihedral angle above the limit
    std::vector<Index> corners;               ///< nodes where three or more sharp edges meet
    std::vector<Index> ends;                  ///< nodes where a chain of sharp edges ends (one edge), sorted
    /// True if node is the end of a chain of sharp edges.
    [[nodiscard]] bool is_end(Index node) const;
};

/// Features of the boundary faces (#F x 3, volume node indices) at positions (#V x 3): an edge
/// is sharp when its two faces' normals differ by more than angle_deg (degrees).
MeshFeatures mesh_features(const MatX3& positions, const MatX3i& faces, double angle_deg);

/// The closest point of q (m) on the sharp edges at positions: the edge (a, b) and the weight t
/// of b (p = (1 - t) x_a + t x_b). Returns false if there are no sharp edges.
bool closest_on_edges(const MeshFeatures& features, const MatX3& positions, const Vec3& q,
                      std::array<Index, 2>& edge, double& t);

/// The corner closest to q (m), or -1 if there is none.
Index closest_corner(const MeshFeatures& features, const MatX3& positions, const Vec3& q);

}  // namespace bcid::registration

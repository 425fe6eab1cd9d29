// The tetrahedral volume mesh (rest positions and connectivity), SI units.
#pragma once

#include <bcid/core/types.hpp>

#include <string>

namespace bcid::mesh {

/// A linear tetrahedral mesh: rest positions (#V x 3, m) and tets (#T x 4 node indices).
struct TetMesh {
    MatX3 rest_positions;
    MatX4i tets;

    [[nodiscard]] Index num_nodes() const { return rest_positions.rows(); }
    [[nodiscard]] Index num_tets() const { return tets.rows(); }
};

/// Signed volume (m^3) of the tet (x0, x1, x2, x3); positive for positive orientation.
double signed_volume(const Vec3& x0, const Vec3& x1, const Vec3& x2, const Vec3& x3);

/// Signed volume (m^3) of tet t of a (#V x 3) position matrix.
double signed_volume(const MatX3& positions, const MatX4i& tets, Index t);

/// Throws bcid::Error, naming `source`, if the mesh is empty, has a non-finite coordinate, an
/// index out of range, a repeated node in a tet, or an unused node.
void check_connectivity(const TetMesh& mesh, const std::string& source);

/// Throws bcid::Error, naming `source`, the tet index and its volume, on the first inverted or
/// degenerate (zero-volume) tet; calls check_connectivity first.
void check_for_simulation(const TetMesh& mesh, const std::string& source);

}  // namespace bcid::mesh

// Mesh statistics for `bcid info`: counts, extent, volume, area, dihedral angles, bad elements.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/tet_mesh.hpp>

namespace bcid::mesh {

/// Shape class of one tet.
enum class TetShapeClass { Valid, Inverted, Degenerate };

/// Relative volume below which a tet counts as degenerate: |V| <= kDegenerateVolume * l_max^3
/// (a regular tet has V = 0.118 l^3).
inline constexpr double kDegenerateVolume = 1e-10;

/// Classifies tet t: Degenerate when |V| <= kDegenerateVolume l_max^3, Inverted when V < 0.
TetShapeClass classify_tet(const MatX3& positions, const MatX4i& tets, Index t);

/// The six interior dihedral angles (rad) of the tet (x0, x1, x2, x3), at edges 01 02 03 12 13 23.
Eigen::Matrix<double, 6, 1> dihedral_angles(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                            const Vec3& x3);

/// Statistics of a tet mesh (SI units, angles in degrees).
struct MeshQuality {
    Index nodes = 0;
    Index elements = 0;
    Vec3 bbox_min = Vec3::Zero();
    Vec3 bbox_max = Vec3::Zero();
    double volume = 0.0;           ///< sum of signed tet volumes (m^3)
    double surface_area = 0.0;     ///< area of the boundary surface (m^2)
    Index boundary_faces = 0;
    double min_dihedral_deg = 0.0;  ///< over non-degenerate tets
    double max_dihedral_deg = 0.0;
    Index inverted = 0;
    Index degenerate = 0;
};

/// Computes the statistics of `mesh` (does not throw on bad elements: it counts them).
MeshQuality mesh_quality(const TetMesh& mesh);

}  // namespace bcid::mesh

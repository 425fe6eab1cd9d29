// Mesh statistics: volume, boundary area, dihedral angles, inverted and degenerate elements.
#include <bcid/mesh/mesh_quality.hpp>

#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bcid::mesh {

TetShapeClass classify_tet(const MatX3& positions, const MatX4i& tets, Index t) {
    double l_max = 0.0;
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
            l_max = std::max(l_max, (positions.row(tets(t, a)) - positions.row(tets(t, b))).norm());
    const double v = signed_volume(positions, tets, t);
    if (!(std::abs(v) > kDegenerateVolume * l_max * l_max * l_max)) return TetShapeClass::Degenerate;
    return v < 0.0 ? TetShapeClass::Inverted : TetShapeClass::Valid;
}

Eigen::Matrix<double, 6, 1> dihedral_angles(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                            const Vec3& x3) {
    const Vec3 x[4] = {x0, x1, x2, x3};
    // Edge (a, b) is shared by the faces opposite the two other vertices c and d.
    static constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                         {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    Eigen::Matrix<double, 6, 1> angles;
    for (int e = 0; e < 6; ++e) {
        const Vec3& a = x[kEdges[e][0]];
        const Vec3& b = x[kEdges[e][1]];
        const Vec3 axis = (b - a).normalized();
        // Components of (c - a) and (d - a) orthogonal to the edge; their angle is the dihedral.
        Vec3 u = x[kEdges[e][2]] - a;
        Vec3 w = x[kEdges[e][3]] - a;
        u -= u.dot(axis) * axis;
        w -= w.dot(axis) * axis;
        angles[e] = std::atan2(u.cross(w).norm(), u.dot(w));
    }
    return angles;
}

MeshQuality mesh_quality(const TetMesh& mesh) {
    MeshQuality q;
    q.nodes = mesh.num_nodes();
    q.elements = mesh.num_tets();
    if (q.nodes > 0) {
        q.bbox_min = mesh.rest_positions.colwise().minCoeff().transpose();
        q.bbox_max = mesh.rest_positions.colwise().maxCoeff().transpose();
    }
    double min_angle = std::numeric_limits<double>::infinity();
    double max_angle = 0.0;
    for (Index t = 0; t < mesh.num_tets(); ++t) {
        q.volume += signed_volume(mesh.rest_positions, mesh.tets, t);
        const TetShapeClass c = classify_tet(mesh.rest_positions, mesh.tets, t);
        if (c == TetShapeClass::Degenerate) {
            ++q.degenerate;
            continue;
        }
        if (c == TetShapeClass::Inverted) ++q.inverted;
        const auto row = [&](int k) -> Vec3 { return mesh.rest_positions.row(mesh.tets(t, k)); };
        const auto angles = dihedral_angles(row(0), row(1), row(2), row(3));
        min_angle = std::min(min_angle, angles.minCoeff());
        max_angle = std::max(max_angle, angles.maxCoeff());
    }
    const double to_deg = 180.0 / std::numbers::pi;
    q.min_dihedral_deg = std::isfinite(min_angle) ? min_angle * to_deg : 0.0;
    q.max_dihedral_deg = max_angle * to_deg;
    if (mesh.num_tets() > 0) {
        const BoundarySurface boundary = extract_boundary(mesh.tets, mesh.num_nodes());
        q.boundary_faces = boundary.faces.rows();
        q.surface_area = surface_area(SurfaceMesh{mesh.rest_positions, boundary.faces});
    }
    return q;
}

}  // namespace bcid::mesh

// Validation and signed volume of tetrahedral meshes.
#include <bcid/mesh/tet_mesh.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/mesh_quality.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::mesh {

double signed_volume(const Vec3& x0, const Vec3& x1, const Vec3& x2, const Vec3& x3) {
    return (x1 - x0).cross(x2 - x0).dot(x3 - x0) / 6.0;
}

double signed_volume(const MatX3& positions, const MatX4i& tets, Index t) {
    const auto row = [&](int k) -> Vec3 { return positions.row(tets(t, k)).transpose(); };
    return signed_volume(row(0), row(1), row(2), row(3));
}

void check_connectivity(const TetMesh& mesh, const std::string& source) {
    const Index nv = mesh.num_nodes();
    if (nv == 0 || mesh.num_tets() == 0)
        fail("{}: empty mesh ({} nodes, {} tetrahedra)", source, nv, mesh.num_tets());
    for (Index i = 0; i < nv; ++i)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(mesh.rest_positions(i, k)))
                fail("{}: node {} has a non-finite coordinate ({}, {}, {})", source, i,
                     mesh.rest_positions(i, 0), mesh.rest_positions(i, 1),
                     mesh.rest_positions(i, 2));
    std::vector<char> used(static_cast<size_t>(nv), 0);
    for (Index t = 0; t < mesh.num_tets(); ++t) {
        for (int a = 0; a < 4; ++a) {
            const int v = mesh.tets(t, a);
            if (v < 0 || v >= nv)
                fail("{}: tet {} refers to node {}, outside 0..{}", source, t, v, nv - 1);
            for (int b = 0; b < a; ++b)
                if (mesh.tets(t, b) == v) fail("{}: tet {} repeats node {}", source, t, v);
            used[static_cast<size_t>(v)] = 1;
        }
    }
    const auto unused = static_cast<Index>(std::count(used.begin(), used.end(), 0));
    if (unused > 0) {
        const auto first = static_cast<Index>(std::find(used.begin(), used.end(), 0) - used.begin());
        // A node no tet holds has no stiffness: the solve would be singular there.
        fail("{}: node {} is not used by any tetrahedron ({} of the {} nodes are not): it would move freely; remove "
             "the unused nodes and number the tets' nodes anew",
             source, first, unused, nv);
    }
}

void check_for_simulation(const TetMesh& mesh, const std::string& source) {
    check_connectivity(mesh, source);
    Index inverted = 0, first_inverted = -1;
    for (Index t = 0; t < mesh.num_tets(); ++t) {
        const TetShapeClass c = classify_tet(mesh.rest_positions, mesh.tets, t);
        if (c == TetShapeClass::Degenerate)
            fail("{}: tet {} is degenerate (rest volume {:.3e} m^3)", source, t,
                 signed_volume(mesh.rest_positions, mesh.tets, t));
        if (c == TetShapeClass::Inverted && inverted++ == 0) first_inverted = t;
    }
    if (inverted == 0) return;
    const double v = signed_volume(mesh.rest_positions, mesh.tets, first_inverted);
    if (mesh.num_tets() == 1) fail("{}: tet 0 is inverted (negative rest volume {:.3e} m^3)", source, v);
    if (inverted == mesh.num_tets())
        fail("{}: all {} tets are inverted (negative rest volumes; tet 0: {:.3e} m^3): the file lists each tet's nodes "
             "in the opposite order to the one bcid takes, (x1 - x0) x (x2 - x0) . (x3 - x0) > 0; swap two nodes of "
             "every tet (the second and the third, say)",
             source, inverted, v);
    fail("{}: tet {} is inverted (negative rest volume {:.3e} m^3), and {} of the {} tets in all: their node orders "
         "are mixed, or the mesh folds over itself there",
         source, first_inverted, v, inverted, mesh.num_tets());
}

}  // namespace bcid::mesh

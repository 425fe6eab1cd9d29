#include <bcid/mesh/mesh_quality.hpp>

#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <numbers>

#include "support/tiny_meshes.hpp"

namespace bcid::mesh {
namespace {

TEST(MeshQuality, RegularTetDihedralAngles) {
    const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
    const auto angles = dihedral_angles(a, b, c, d);
    for (int e = 0; e < 6; ++e) EXPECT_NEAR(angles[e], std::acos(1.0 / 3.0), 1e-12);
}

TEST(MeshQuality, BeamStatisticsAndBadElementCounts) {
    TetMesh m = make_beam({3, 3, 3}, Vec3(1, 2, 3));
    MeshQuality q = mesh_quality(m);
    EXPECT_EQ(q.nodes, 27);
    EXPECT_EQ(q.elements, 48);
    EXPECT_NEAR(q.volume, 6.0, 1e-12);
    EXPECT_NEAR(q.surface_area, 2 * (2 + 3 + 6), 1e-12);
    EXPECT_EQ(q.inverted, 0);
    EXPECT_EQ(q.degenerate, 0);
    // Kuhn tets of a 0.5 x 1 x 1.5 cell: the flattest dihedral is atan(1/3) = 18.43 degrees.
    EXPECT_NEAR(q.min_dihedral_deg, std::atan(1.0 / 3.0) * 180.0 / std::numbers::pi, 1e-9);
    EXPECT_LE(q.max_dihedral_deg, 180.0);
    TetMesh inverted = m;
    std::swap(inverted.tets(0, 0), inverted.tets(0, 1));
    q = mesh_quality(inverted);
    EXPECT_EQ(q.inverted, 1);
    EXPECT_EQ(q.degenerate, 0);
    TetMesh flat = m;
    flat.rest_positions.row(flat.tets(47, 3)) = flat.rest_positions.row(flat.tets(47, 2));
    q = mesh_quality(flat);
    EXPECT_GE(q.degenerate, 1);
}

}  // namespace
}  // namespace bcid::mesh

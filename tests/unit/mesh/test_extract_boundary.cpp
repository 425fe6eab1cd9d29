#include <bcid/mesh/extract_boundary.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include "support/tiny_meshes.hpp"

namespace bcid::mesh {
namespace {

TEST(ExtractBoundary, BeamBoundaryIsClosedOutwardAndEnclosesTheVolume) {
    const TetMesh m = make_beam({4, 3, 5}, Vec3(0.03, 0.02, 0.04));
    const BoundarySurface b = extract_closed_boundary(m.rest_positions, m.tets, "beam");
    // 2 triangles per boundary quad: 2 (3*2 + 3*4 + 2*4) = 52 quads... count directly.
    EXPECT_EQ(b.faces.rows(), 2 * 2 * (3 * 2 + 3 * 4 + 2 * 4));
    EXPECT_EQ(b.nodes.size(), 4 * 3 * 5 - 2 * 1 * 3);
    const SurfaceMesh s{m.rest_positions, b.faces};
    EXPECT_NEAR(enclosed_volume(s), 0.03 * 0.02 * 0.04, 1e-15);
    EXPECT_NEAR(surface_area(s), 2 * (0.03 * 0.02 + 0.03 * 0.04 + 0.02 * 0.04), 1e-15);
    const SurfaceMesh compact = b.compact(m.rest_positions);
    EXPECT_EQ(compact.num_vertices(), b.nodes.size());
    EXPECT_NEAR(enclosed_volume(compact), 0.03 * 0.02 * 0.04, 1e-15);
}

TEST(ExtractBoundary, TetsTouchingAtAVertexAreAcceptedAndTheVertexListed) {
    // Two parts of a mesh that touch at one node (SOFA's armadillo has such a node): the FE
    // model is fine with it, and the boundary is closed and edge-manifold.
    TetMesh m;
    m.rest_positions.resize(7, 3);
    m.rest_positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
    m.tets.resize(2, 4);
    m.tets << 0, 1, 2, 3, 0, 4, 5, 6;  // share only node 0
    for (Index t = 0; t < 2; ++t)
        if (signed_volume(m.rest_positions, m.tets, t) < 0) std::swap(m.tets(t, 2), m.tets(t, 3));
    const BoundarySurface b = extract_closed_boundary(m.rest_positions, m.tets, "pinched.vtu");
    EXPECT_EQ(b.faces.rows(), 8);
    EXPECT_EQ(b.pinched, std::vector<Index>{0});
    EXPECT_NE(describe_pinched(b).find("1 boundary node where parts of the surface touch at a point (node 0)"),
              std::string::npos)
        << describe_pinched(b);
    EXPECT_TRUE(describe_pinched(extract_closed_boundary(m.rest_positions, m.tets.topRows(1), "one.vtu")).empty());
}

TEST(ExtractBoundary, TetsTouchingAtAnEdgeGiveANonManifoldError) {
    TetMesh m;
    m.rest_positions.resize(6, 3);
    m.rest_positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
    m.tets.resize(2, 4);
    m.tets << 0, 1, 2, 3, 0, 1, 5, 4;  // share only edge 0-1
    for (Index t = 0; t < 2; ++t)
        if (signed_volume(m.rest_positions, m.tets, t) < 0) std::swap(m.tets(t, 2), m.tets(t, 3));
    EXPECT_THROW(extract_closed_boundary(m.rest_positions, m.tets, "bad.vtu"), Error);
}

// Three tets on one face: the first such face (in the order of its sorted nodes) is named; a node
// index beyond the node count is named too (and nothing is written past the node arrays).
TEST(ExtractBoundary, AFaceOfThreeTetsAndANodeOutOfRangeAreNamed) {
    MatX4i tets(4, 4);
    tets << 5, 6, 7, 8, 0, 1, 2, 3, 0, 1, 2, 4, 0, 2, 1, 5;
    try {
        (void)extract_boundary(tets, 9);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("face (0, 1, 2) is shared by 3 tetrahedra"), std::string::npos) << e.what();
    }
    MatX4i beyond(1, 4);
    beyond << 0, 1, 2, 9;
    try {
        (void)extract_boundary(beyond, 9);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("tet 0 has a node index outside 0..8"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace bcid::mesh

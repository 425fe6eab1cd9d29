#include <bcid/mesh/beam_mesh.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/mesh_quality.hpp>

#include <gtest/gtest.h>

namespace bcid::mesh {
namespace {

TEST(BeamMesh, PaperBeamCountsOrientationAndConformity) {
    const TetMesh m = make_paper_beam();
    EXPECT_EQ(m.num_nodes(), 1080);
    EXPECT_EQ(m.num_tets(), 4350);
    for (Index t = 0; t < m.num_tets(); ++t) ASSERT_GT(signed_volume(m.rest_positions, m.tets, t), 0.0);
    const MeshQuality q = mesh_quality(m);
    EXPECT_NEAR(q.volume, 6e-6, 1e-18);
    EXPECT_NEAR(q.bbox_max.z(), 0.06, 1e-15);
    EXPECT_EQ(q.bbox_min, Vec3::Zero());
    // Conforming: every interior face is shared by exactly two tets, so the boundary is the box.
    const BoundarySurface b = extract_closed_boundary(m.rest_positions, m.tets, "beam");
    EXPECT_NEAR(surface_area(SurfaceMesh{m.rest_positions, b.faces}), 2 * 1e-4 + 4 * 6e-4, 1e-15);
    EXPECT_EQ(b.nodes.size(), 1080 - 4 * 4 * 28);
}

TEST(BeamMesh, RejectsTooFewNodesOrNonPositiveSize) {
    EXPECT_THROW(make_beam({1, 2, 2}, Vec3(1, 1, 1)), Error);
    EXPECT_THROW(make_beam({2, 2, 2}, Vec3(1, 0, 1)), Error);
}

}  // namespace
}  // namespace bcid::mesh

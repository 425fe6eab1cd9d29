#include <bcid/registration/force_identification.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

namespace bcid::registration {
namespace {

TEST(ForceIdentification, AreasDensitiesAndRegions) {
    const mesh::TetMesh m = mesh::make_beam({3, 3, 7}, Vec3(0.01, 0.01, 0.06));
    const MatX3i faces = mesh::extract_boundary(m.tets, m.num_nodes()).faces;
    MatX3 force = MatX3::Zero(m.num_nodes(), 3);
    // A push (into the body) on the z = 0 face, a pull (out of it) on the z = 0.06 face.
    for (Index i = 0; i < m.num_nodes(); ++i) {
        if (m.rest_positions(i, 2) < 1e-12) force(i, 2) = 1.0;
        if (m.rest_positions(i, 2) > 0.06 - 1e-12) force(i, 2) = 2.0;
    }
    const SurfaceForces f = surface_forces(m.rest_positions, faces, force);
    EXPECT_NEAR(f.area.sum(), 2 * 1e-4 + 4 * 6e-4, 1e-15);
    for (Index i = 0; i < m.num_nodes(); ++i)
        if (f.area[i] > 0.0) {
            EXPECT_NEAR(f.force_density(i, 2), force(i, 2) / f.area[i], 1e-9);
        }
    const auto regions = identify_regions(f, m.rest_positions, faces, {});
    ASSERT_EQ(regions.size(), 2u);
    // Largest resultant first: the pull of 9 x 2 N on the far face.
    EXPECT_EQ(regions[0].kind, "pull");
    EXPECT_NEAR(regions[0].resultant.z(), 18.0, 1e-12);
    EXPECT_NEAR(regions[0].centroid.z(), 0.06, 1e-12);
    // The face (1e-4 m^2) plus its rim nodes' shares of the adjacent side cells: half of 4 x 1e-4.
    EXPECT_NEAR(regions[0].area, 3e-4, 1e-15);
    EXPECT_LT(regions[0].mean_pressure, 0.0);
    EXPECT_EQ(regions[1].kind, "push");
    EXPECT_NEAR(regions[1].resultant.z(), 9.0, 1e-12);
    EXPECT_GT(regions[1].mean_pressure, 0.0);
    EXPECT_EQ(regions[1].nodes.size(), 9u);
    // A high threshold keeps only the strongest nodes.
    RegionOptions strict;
    strict.relative_threshold = 0.99;
    for (const auto& r : identify_regions(f, m.rest_positions, faces, strict)) EXPECT_EQ(r.kind, "pull");
}

}  // namespace
}  // namespace bcid::registration

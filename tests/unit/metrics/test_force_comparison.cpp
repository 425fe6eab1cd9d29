// Tests of force_comparison: resultant and moment by hand, identical and scaled fields.
#include <bcid/metrics/force_comparison.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "support/tiny_meshes.hpp"

#include <gtest/gtest.h>

#include <random>

namespace bcid::metrics {
namespace force_comparison_test {
namespace {

constexpr double kTolerance = 1e-12;

struct Beam {
    MatX3 positions;
    MatX3i faces;
    VecXi surface_nodes;
};

Beam small_beam() {
    const mesh::TetMesh m = mesh::make_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.05));
    const mesh::BoundarySurface b = mesh::extract_boundary(m.tets, m.num_nodes());
    return {m.rest_positions, b.faces, b.nodes};
}

// Seeded random forces on the surface nodes (N), zero inside.
MatX3 surface_forces(const Beam& beam) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1e-3);
    MatX3 f = MatX3::Zero(beam.positions.rows(), 3);
    for (Index k = 0; k < beam.surface_nodes.size(); ++k)
        for (int c = 0; c < 3; ++c) f(beam.surface_nodes[k], c) = n(rng);
    return f;
}

TEST(ForceComparison, ResultantAndMomentByHand) {
    MatX3 x(2, 3), f(2, 3);
    x << 1, 0, 0, -1, 0, 0;
    f << 0, 1, 0, 0, 1, 0;
    ForceResultant r = force_resultant(x, f, Vec3::Zero());
    EXPECT_TRUE(r.force.isApprox(Vec3(0, 2, 0)));
    EXPECT_NEAR(r.moment.norm(), 0.0, kTolerance);  // the arms cancel
    f.row(1) *= -1.0;
    r = force_resultant(x, f, Vec3::Zero());
    EXPECT_NEAR(r.force.norm(), 0.0, kTolerance);
    EXPECT_TRUE(r.moment.isApprox(Vec3(0, 0, 2)));  // a couple: (1,0,0) x (0,1,0) twice
    r = force_resultant(x, f, Vec3(0, 0, 5));       // a couple is the same about any point
    EXPECT_TRUE(r.moment.isApprox(Vec3(0, 0, 2)));
    // One force: the moment depends on the centre, (x - c) x F = (-1, 0, 0) x (0, 1, 0).
    r = force_resultant(x.topRows(1), f.topRows(1), Vec3(2, 0, 0));
    EXPECT_TRUE(r.moment.isApprox(Vec3(0, 0, -1)));
}

TEST(ForceComparison, CentroidOfACubeSurfaceIsItsCentre) {
    const mesh::TetMesh m = test::cube_five_tets(0.02);
    const mesh::BoundarySurface b = mesh::extract_boundary(m.tets, m.num_nodes());
    EXPECT_TRUE(surface_centroid(m.rest_positions, b.faces).isApprox(Vec3(0.01, 0.01, 0.01)));
    EXPECT_THROW(surface_centroid(m.rest_positions, MatX3i(0, 3)), Error);
}

TEST(ForceComparison, IdenticalFieldsGiveZeroErrors) {
    const Beam beam = small_beam();
    const MatX3 f = surface_forces(beam);
    const ForceComparison c = compare_forces(beam.positions, beam.faces, f, beam.positions, f);
    EXPECT_EQ(c.resultant_rel_error, 0.0);
    EXPECT_EQ(c.moment_rel_error, 0.0);
    EXPECT_EQ(c.moment_error_scaled, 0.0);
    EXPECT_EQ(c.localisation.precision, 1.0);
    EXPECT_EQ(c.localisation.recall, 1.0);
    EXPECT_EQ(c.localisation.f1, 1.0);
    EXPECT_FALSE(c.direction.nodes.empty());
    EXPECT_NEAR(c.direction.mean_angle_deg, 0.0, 1e-9);
    EXPECT_EQ(c.truth_significant, c.identified_significant);
}

TEST(ForceComparison, TenPercentLargerForcesGiveTenPercentErrors) {
    const Beam beam = small_beam();
    const MatX3 f = surface_forces(beam);
    const ForceComparison c =
        compare_forces(beam.positions, beam.faces, f, beam.positions, 1.1 * f);
    EXPECT_NEAR(c.resultant_rel_error, 0.1, 1e-10);
    EXPECT_NEAR(c.moment_rel_error, 0.1, 1e-10);
    EXPECT_NEAR(c.identified_threshold, 1.1 * c.truth_threshold, kTolerance);
    EXPECT_EQ(c.truth_significant, c.identified_significant);  // thresholds scale too
    EXPECT_NEAR(c.direction.mean_angle_deg, 0.0, 1e-9);
    EXPECT_TRUE(c.centre.isApprox(Vec3(0.005, 0.005, 0.025)));
}

TEST(ForceComparison, OptionsAndShapesAreChecked) {
    const Beam beam = small_beam();
    const MatX3 f = surface_forces(beam);
    EXPECT_THROW(compare_forces(beam.positions, beam.faces, f, beam.positions, f.topRows(3)),
                 Error);
    ForceComparisonOptions bad;
    bad.threshold_fraction = 2.0;
    EXPECT_THROW(compare_forces(beam.positions, beam.faces, f, beam.positions, f, bad), Error);
    bad = {};
    bad.match_distance = -1.0;
    EXPECT_THROW(compare_forces(beam.positions, beam.faces, f, beam.positions, f, bad), Error);
    bad = {};
    bad.spread_radius = -1.0;
    EXPECT_THROW(compare_forces(beam.positions, beam.faces, f, beam.positions, f, bad), Error);
}

}  // namespace
}  // namespace force_comparison_test
}  // namespace bcid::metrics

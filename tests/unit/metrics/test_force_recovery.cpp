// Tests of force_recovery on a beam held at both ends: exact identification, forces one layer
// off, kinds, and partial data that drops the far end.
#include <bcid/metrics/force_recovery.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace force_recovery_test {
namespace {

constexpr double kTolerance = 1e-12;
constexpr int kNx = 3, kNy = 3, kNz = 7;           // node (i, j, k) is i + kNx (j + kNy k)
constexpr double kLength = 0.06, kWidth = 0.01;    // m; layers 0.01 m apart
constexpr double kNearLoad = 0.2, kFarLoad = 0.1;  // N per node at z = 0 and z = kLength
constexpr Index kLayerNodes = kNx * kNy;

struct Beam {
    MatX3 positions;
    MatX4i tets;
    MatX3i faces;  // the boundary: partial data is a part of it
    MatX3 truth;  // the two ends carry kNearLoad and kFarLoad per node, upwards
};

Index node(int i, int j, int k) {
    return i + kNx * (j + kNy * k);
}

// Forces at the layer k (N per node, along y).
void load_layer(MatX3& f, int k, double load) {
    for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i) f(node(i, j, k), 1) = load;
}

Beam beam() {
    const mesh::TetMesh m = mesh::make_beam({kNx, kNy, kNz}, Vec3(kWidth, kWidth, kLength));
    Beam b{m.rest_positions, m.tets, mesh::extract_boundary(m.tets, m.num_nodes()).faces,
           MatX3::Zero(m.num_nodes(), 3)};
    load_layer(b.truth, 0, kNearLoad);
    load_layer(b.truth, kNz - 1, kFarLoad);
    return b;
}

TEST(ForceRecovery, ExactIdentification) {
    const Beam b = beam();
    const ForceRecovery r = force_recovery(b.positions, b.tets, b.truth, {}, b.truth);
    EXPECT_NEAR(r.size, std::sqrt(2.0 * kWidth * kWidth + kLength * kLength), kTolerance);
    EXPECT_NEAR(r.near_distance, ForceRecoveryOptions{}.near_fraction * r.size, kTolerance);
    EXPECT_EQ(r.truth_nodes, 2 * kLayerNodes);
    EXPECT_EQ(r.kept_truth_nodes, r.truth_nodes);
    EXPECT_FALSE(r.under_data);
    EXPECT_EQ(r.near.fraction, 1.0);
    ASSERT_EQ(r.regions.regions.size(), 2U);
    EXPECT_NEAR(r.regions.regions[0].truth_resultant.y(), kLayerNodes * kNearLoad, kTolerance);
    EXPECT_NEAR(r.regions.regions[1].truth_resultant.y(), kLayerNodes * kFarLoad, kTolerance);
    EXPECT_EQ(r.regions.worst_rel_error, 0.0);
    EXPECT_EQ(r.global.rel_error, 0.0);
}

TEST(ForceRecovery, ForcesOneLayerOff) {
    const Beam b = beam();
    MatX3 identified = MatX3::Zero(b.positions.rows(), 3);  // 0.01 m inside each end
    load_layer(identified, 1, kNearLoad);
    load_layer(identified, kNz - 2, kFarLoad);
    // 0.01 m is more than 5 % of the size (3.1 mm): nothing is near, nothing balances.
    ForceRecovery r = force_recovery(b.positions, b.tets, b.truth, {}, identified);
    EXPECT_EQ(r.near.fraction, 0.0);
    EXPECT_NEAR(r.regions.worst_rel_error, 1.0, kTolerance);
    EXPECT_NEAR(r.global.rel_error, 0.0, kTolerance);  // the totals still agree
    // Within 20 % of the size (12.3 mm) each layer is counted for its own end.
    ForceRecoveryOptions wide;
    wide.near_fraction = 0.2;
    r = force_recovery(b.positions, b.tets, b.truth, {}, identified, wide);
    EXPECT_NEAR(r.near.fraction, 1.0, kTolerance);
    EXPECT_NEAR(r.regions.worst_rel_error, 0.0, kTolerance);
}

TEST(ForceRecovery, AClampedSlabIsOneRegionOverTheTetrahedra) {
    // The near end clamped two layers deep: its reaction includes the node inside the slab,
    // (1, 1, 1), which no surface force can stand for. The identification puts the slab's whole
    // reaction on its surface nodes. Regions joined over the surface's edges only would make the
    // inside node a region of its own (1 / 19 of the slab's reaction: significant) that nothing
    // balances, 100 % off.
    const Beam b = beam();
    MatX3 truth = b.truth;
    load_layer(truth, 1, kNearLoad);
    const Index inside = node(1, 1, 1);
    MatX3 identified = truth;
    identified(node(1, 1, 0), 1) += truth(inside, 1);  // the surface node in front of it
    identified(inside, 1) = 0.0;
    const ForceRecovery r = force_recovery(b.positions, b.tets, truth, {}, identified);
    ASSERT_EQ(r.regions.regions.size(), 2U);
    EXPECT_EQ(r.regions.regions[0].region.nodes.size(), static_cast<size_t>(2 * kLayerNodes));
    EXPECT_NEAR(r.regions.regions[0].truth_resultant.y(), 2 * kLayerNodes * kNearLoad, kTolerance);
    EXPECT_NEAR(r.regions.worst_rel_error, 0.0, kTolerance);
    EXPECT_NEAR(r.near.fraction, 1.0, kTolerance);
}

// A fixed node that carries no reaction (inside a clamped slab whose neighbours are all held,
// exactly zero when the solver eliminates its dofs) is a true node all the same: with kinds it
// counts, and the slab is one region with it; without kinds only forces say which nodes are true.
TEST(ForceRecovery, FixedNodesWithoutReactionAreTrueNodes) {
    const Beam b = beam();
    VecXi kinds = VecXi::Zero(b.positions.rows());
    for (int k : {0, 1})
        for (int j = 0; j < kNy; ++j)
            for (int i = 0; i < kNx; ++i) kinds[node(i, j, k)] = 1;
    const ForceRecovery with = force_recovery(b.positions, b.tets, b.truth, kinds, b.truth);
    EXPECT_EQ(with.truth_nodes, 3 * kLayerNodes);  // both ends, and the held layer behind the near one
    const ForceRecovery without = force_recovery(b.positions, b.tets, b.truth, {}, b.truth);
    EXPECT_EQ(without.truth_nodes, 2 * kLayerNodes);
    // Identified forces on the held layer behind the near end (0.01 m in) are near a true node
    // with kinds, and not without them (0.01 m is beyond 5 % of the size from either end).
    MatX3 identified = MatX3::Zero(b.positions.rows(), 3);
    load_layer(identified, 1, kNearLoad);
    EXPECT_NEAR(force_recovery(b.positions, b.tets, b.truth, kinds, identified).near.fraction, 1.0, kTolerance);
    EXPECT_EQ(force_recovery(b.positions, b.tets, b.truth, {}, identified).near.fraction, 0.0);
    EXPECT_THROW(force_recovery(b.positions, b.tets, b.truth, VecXi::Zero(3), b.truth), Error);
}

TEST(ForceRecovery, KindsAreKeptPerRegion) {
    const Beam b = beam();
    VecXi kinds = VecXi::Zero(b.positions.rows());
    for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i) {
            kinds[node(i, j, 0)] = 2;  // contact at the near end
            kinds[node(i, j, kNz - 1)] = 1;
        }
    kinds[node(0, 0, 0)] = 1;  // one fixed corner inside the contact patch
    const ForceRecovery r = force_recovery(b.positions, b.tets, b.truth, kinds, b.truth);
    ASSERT_EQ(r.regions.regions.size(), 3U);
    EXPECT_EQ(r.regions.regions[0].region.kind, 2);
    EXPECT_EQ(r.regions.regions[0].region.nodes.size(), static_cast<size_t>(kLayerNodes - 1));
    EXPECT_EQ(r.regions.regions[1].region.kind, 1);
    EXPECT_EQ(r.regions.regions[2].region.nodes, (std::vector<Index>{node(0, 0, 0)}));
    EXPECT_EQ(r.regions.significant_regions, 3);  // the corner carries 0.2 / 1.6 of the largest
}

TEST(ForceRecovery, DataRestrictionDropsTheFarEnd) {
    const Beam b = beam();
    // Data: the boundary triangles of the near half only.
    mesh::SurfaceMesh data{b.positions, MatX3i(0, 3)};
    std::vector<Index> near_half;
    for (Index f = 0; f < b.faces.rows(); ++f) {
        bool near = true;
        for (int k = 0; k < 3; ++k) near = near && b.positions(b.faces(f, k), 2) < 0.5 * kLength;
        if (near) near_half.push_back(f);
    }
    data.faces.resize(static_cast<Index>(near_half.size()), 3);
    for (size_t k = 0; k < near_half.size(); ++k)
        data.faces.row(static_cast<Index>(k)) = b.faces.row(near_half[k]);
    ForceRecovery r = force_recovery(b.positions, b.tets, b.truth, {}, b.truth, {}, data);
    EXPECT_TRUE(r.under_data);
    EXPECT_NEAR(r.data_tolerance, ForceRecoveryOptions{}.data_tolerance_fraction * r.size,
                kTolerance);
    EXPECT_EQ(r.truth_nodes, 2 * kLayerNodes);
    EXPECT_EQ(r.kept_truth_nodes, kLayerNodes);
    ASSERT_EQ(r.regions.regions.size(), 1U);
    EXPECT_EQ(r.regions.regions[0].region.nodes.front(), 0);
    EXPECT_EQ(r.regions.worst_rel_error, 0.0);
    // The far end's identified force is now near no kept true node.
    EXPECT_NEAR(r.near.fraction, kNearLoad / (kNearLoad + kFarLoad), kTolerance);
    EXPECT_EQ(r.global.rel_error, 0.0);  // over every node, whatever the data
    // Data moved by twice the tolerance along each axis (the sides with it) keeps nothing.
    data.positions.array() -= 2.0 * r.data_tolerance;
    r = force_recovery(b.positions, b.tets, b.truth, {}, b.truth, {}, data);
    EXPECT_EQ(r.kept_truth_nodes, 0);
    EXPECT_TRUE(r.regions.regions.empty());
    EXPECT_EQ(r.near.fraction, 0.0);
}

TEST(ForceRecovery, BadInput) {
    const Beam b = beam();
    ForceRecoveryOptions o;
    o.near_fraction = -0.1;
    EXPECT_THROW(force_recovery(b.positions, b.tets, b.truth, {}, b.truth, o), Error);
    o = {};
    o.data_tolerance_fraction = -0.1;
    EXPECT_THROW(force_recovery(b.positions, b.tets, b.truth, {}, b.truth, o), Error);
    EXPECT_THROW(force_recovery(b.positions, b.tets, b.truth, {}, MatX3::Zero(3, 3)), Error);
}

}  // namespace
}  // namespace force_recovery_test
}  // namespace bcid::metrics

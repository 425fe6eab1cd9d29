// Tests of force_balance: global balance by hand, two regions with known resultants, the
// nearest-region rule and the significance of regions.
#include <bcid/metrics/force_balance.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace bcid::metrics {
namespace force_balance_test {
namespace {

constexpr double kTolerance = 1e-12;

// Nodes on the x axis, 1 m apart: distances are exact integers.
MatX3 line_of_nodes(Index n) {
    MatX3 x = MatX3::Zero(n, 3);
    for (Index i = 0; i < n; ++i) x(i, 0) = static_cast<double>(i);
    return x;
}

TEST(ForceBalance, GlobalBalanceByHand) {
    MatX3 truth = MatX3::Zero(3, 3), identified = MatX3::Zero(3, 3);
    truth(0, 1) = 1.0;  // two supports carry 2 N
    truth(2, 1) = 1.0;
    identified(1, 1) = 2.2;
    GlobalBalance b = global_balance(truth, identified);
    EXPECT_TRUE(b.truth_resultant.isApprox(Vec3(0.0, 2.0, 0.0)));
    EXPECT_TRUE(b.identified_resultant.isApprox(Vec3(0.0, 2.2, 0.0)));
    EXPECT_NEAR(b.truth_magnitude, 2.0, kTolerance);
    EXPECT_NEAR(b.rel_error, 0.1, kTolerance);
    // Forces that cancel: the error is relative to the nodal magnitudes, not to R_t = 0.
    truth.setZero();
    truth(0, 0) = 1.0;
    truth(2, 0) = -1.0;
    identified.setZero();
    EXPECT_EQ(global_balance(truth, identified).rel_error, 0.0);
    identified(1, 0) = 0.1;
    EXPECT_NEAR(global_balance(truth, identified).rel_error, 0.05, kTolerance);
    // No truth force at all: zero error only if nothing is identified either.
    EXPECT_EQ(global_balance(MatX3::Zero(3, 3), MatX3::Zero(3, 3)).rel_error, 0.0);
    EXPECT_GT(global_balance(MatX3::Zero(3, 3), identified).rel_error, 1.0);
    // The same field on both sides balances exactly, to the bit.
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    MatX3 field(1000, 3);
    for (Index i = 0; i < field.rows(); ++i)
        for (int c = 0; c < 3; ++c) field(i, c) = n(rng);
    const MatX3 copy = field;
    EXPECT_EQ(global_balance(field, copy).rel_error, 0.0);
    EXPECT_THROW(global_balance(truth, MatX3::Zero(2, 3)), Error);
}

// Region A = {0, 1} carrying 2 N up, B = {10, 11} carrying 1 N up, C = {20} carrying 0.01 N.
struct Scene {
    MatX3 positions = line_of_nodes(21);
    std::vector<ConstraintRegion> regions{{{10, 11}, 1}, {{0, 1}, 1}, {{20}, 2}};  // B, A, C
    MatX3 truth = MatX3::Zero(21, 3);
    MatX3 identified = MatX3::Zero(21, 3);
    Scene() {
        truth(0, 1) = truth(1, 1) = 1.0;
        truth(10, 1) = truth(11, 1) = 0.5;
        truth(20, 1) = 0.01;
        identified(2, 1) = 2.0;  // 1 m from A: all of A's load
        identified(9, 1) = 1.1;  // 1 m from B: 10 % too much
        identified(5, 1) = 0.3;  // 4 m from A, 5 m from B
    }
};

TEST(ForceBalance, TwoRegionsWithKnownResultants) {
    const Scene s;
    const RegionBalances b =
        region_balance(s.positions, s.regions, s.truth, s.identified, 1.5, 0.05);
    ASSERT_EQ(b.regions.size(), 3U);
    // Largest truth resultant first: A, B, C.
    EXPECT_EQ(b.regions[0].region.nodes, (std::vector<Index>{0, 1}));
    EXPECT_EQ(b.regions[1].region.nodes, (std::vector<Index>{10, 11}));
    EXPECT_EQ(b.regions[2].region.kind, 2);
    EXPECT_TRUE(b.regions[0].truth_resultant.isApprox(Vec3(0.0, 2.0, 0.0)));
    EXPECT_TRUE(b.regions[1].centroid.isApprox(Vec3(10.5, 0.0, 0.0)));
    EXPECT_TRUE(b.regions[0].identified_resultant.isApprox(Vec3(0.0, 2.0, 0.0)));
    EXPECT_NEAR(b.regions[0].rel_error, 0.0, kTolerance);
    EXPECT_EQ(b.regions[0].identified_nodes, 1);
    EXPECT_NEAR(b.regions[1].rel_error, 0.1, kTolerance);
    EXPECT_NEAR(b.regions[1].share, 0.5, kTolerance);
    // C found nothing (rel error 1) but carries 0.5 % of A's load: not significant.
    EXPECT_NEAR(b.regions[2].rel_error, 1.0, kTolerance);
    EXPECT_EQ(b.significant_regions, 2);
    EXPECT_NEAR(b.worst_rel_error, 0.1, kTolerance);
    EXPECT_EQ(b.worst_region, 1);
    EXPECT_NEAR(b.unassigned_force, 0.3, kTolerance);  // node 5 is near no region
    // Every region significant: C is the worst; only A: A's zero error.
    const RegionBalances all =
        region_balance(s.positions, s.regions, s.truth, s.identified, 1.5, 0.0);
    EXPECT_EQ(all.worst_region, 2);
    EXPECT_NEAR(all.worst_rel_error, 1.0, kTolerance);
    const RegionBalances largest =
        region_balance(s.positions, s.regions, s.truth, s.identified, 1.5, 0.6);
    EXPECT_EQ(largest.significant_regions, 1);
    EXPECT_EQ(largest.worst_region, 0);
}

TEST(ForceBalance, EachNodeCountsForItsNearestRegionOnly) {
    const Scene s;
    // Within 6 m node 5 is near A (4 m) and B (5 m): it counts for A only.
    const RegionBalances b = region_balance(s.positions, s.regions, s.truth, s.identified, 6.0);
    EXPECT_TRUE(b.regions[0].identified_resultant.isApprox(Vec3(0.0, 2.3, 0.0)));
    EXPECT_TRUE(b.regions[1].identified_resultant.isApprox(Vec3(0.0, 1.1, 0.0)));
    EXPECT_EQ(b.regions[0].identified_nodes, 2);
    EXPECT_EQ(b.unassigned_force, 0.0);
    Vec3 counted = Vec3::Zero();
    for (const RegionBalance& r : b.regions) counted += r.identified_resultant;
    EXPECT_TRUE(counted.isApprox(Vec3(s.identified.colwise().sum().transpose())));
}

TEST(ForceBalance, NoRegionsAndBadInput) {
    const Scene s;
    const RegionBalances none = region_balance(s.positions, {}, s.truth, s.identified, 1.0);
    EXPECT_TRUE(none.regions.empty());
    EXPECT_EQ(none.worst_region, -1);
    EXPECT_TRUE(std::isnan(none.worst_rel_error));
    EXPECT_NEAR(none.unassigned_force, 3.4, kTolerance);
    // Regions without truth force: no share, none significant.
    const RegionBalances zero =
        region_balance(s.positions, s.regions, MatX3::Zero(21, 3), s.identified, 1.0);
    EXPECT_TRUE(std::isnan(zero.regions[0].share));
    EXPECT_TRUE(std::isnan(zero.regions[0].rel_error));
    EXPECT_EQ(zero.significant_regions, 0);
    EXPECT_THROW(region_balance(s.positions, s.regions, s.truth, s.identified, -1.0), Error);
    EXPECT_THROW(region_balance(s.positions, s.regions, s.truth, s.identified, 1.0, 1.5), Error);
    EXPECT_THROW(region_balance(s.positions, s.regions, s.truth, MatX3::Zero(3, 3), 1.0), Error);
    EXPECT_THROW(region_balance(s.positions, {{{0, 1}, 0}, {{1}, 0}}, s.truth, s.identified, 1.0),
                 Error);  // node 1 in two regions
    EXPECT_THROW(region_balance(s.positions, {{{21}, 0}}, s.truth, s.identified, 1.0), Error);
}

}  // namespace
}  // namespace force_balance_test
}  // namespace bcid::metrics

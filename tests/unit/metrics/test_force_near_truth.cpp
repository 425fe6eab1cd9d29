// Tests of force_near_truth: fields whose near fraction is known exactly.
#include <bcid/metrics/force_near_truth.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace force_near_truth_test {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kDistance = 0.01;  // m

// Nodes on the x axis at the given coordinates (m).
MatX3 nodes_at(const std::vector<double>& xs) {
    MatX3 x = MatX3::Zero(static_cast<Index>(xs.size()), 3);
    for (size_t i = 0; i < xs.size(); ++i) x(static_cast<Index>(i), 0) = xs[i];
    return x;
}

TEST(ForceNearTruth, AllForceOnTheTrueNodesGivesOne) {
    const MatX3 x = nodes_at({0.0, 0.05, 0.1, 0.15});
    MatX3 f = MatX3::Zero(4, 3);
    f.row(0) = Vec3(0.0, 3.0, 4.0);  // 5 N
    f.row(2) = Vec3(-1.0, 0.0, 0.0);
    const ForceNearTruth r = force_near_truth(x, {0, 2}, f, 0.0);  // even at distance 0
    EXPECT_EQ(r.truth_nodes, 2);
    EXPECT_EQ(r.loaded_nodes, 2);
    EXPECT_EQ(r.near_nodes, 2);
    EXPECT_NEAR(r.total_force, 6.0, kTolerance);
    EXPECT_NEAR(r.near_force, 6.0, kTolerance);
    EXPECT_EQ(r.fraction, 1.0);
}

TEST(ForceNearTruth, HalfOfItThreeDistancesAwayGivesOneHalf) {
    // True node at 0; loaded nodes at 0.9 d (near) and 3 d (far), 2 N each.
    const MatX3 x = nodes_at({0.0, 0.9 * kDistance, 3.0 * kDistance});
    MatX3 f = MatX3::Zero(3, 3);
    f(1, 1) = 2.0;
    f(2, 2) = -2.0;
    const ForceNearTruth r = force_near_truth(x, {0}, f, kDistance);
    EXPECT_EQ(r.distance, kDistance);
    EXPECT_EQ(r.loaded_nodes, 2);
    EXPECT_EQ(r.near_nodes, 1);
    EXPECT_NEAR(r.fraction, 0.5, kTolerance);
    // Wider than 3 d, all of it is near.
    EXPECT_NEAR(force_near_truth(x, {0}, f, 3.0 * kDistance).fraction, 1.0, kTolerance);
    // No true node: nothing is near.
    EXPECT_EQ(force_near_truth(x, {}, f, kDistance).fraction, 0.0);
}

TEST(ForceNearTruth, MagnitudesNotResultants) {
    // Opposite forces near the truth cancel in a resultant but not in the magnitude.
    const MatX3 x = nodes_at({0.0, 0.5 * kDistance, 10.0 * kDistance});
    MatX3 f = MatX3::Zero(3, 3);
    f(0, 0) = 1.0;
    f(1, 0) = -1.0;
    f(2, 0) = 2.0;
    EXPECT_NEAR(force_near_truth(x, {0}, f, kDistance).fraction, 0.5, kTolerance);
}

TEST(ForceNearTruth, NoIdentifiedForceAndBadInput) {
    const MatX3 x = nodes_at({0.0, 1.0});
    const ForceNearTruth r = force_near_truth(x, {0}, MatX3::Zero(2, 3), kDistance);
    EXPECT_EQ(r.loaded_nodes, 0);
    EXPECT_TRUE(std::isnan(r.fraction));
    EXPECT_THROW(force_near_truth(x, {0}, MatX3::Zero(3, 3), kDistance), Error);
    EXPECT_THROW(force_near_truth(x, {0}, MatX3::Zero(2, 3), -kDistance), Error);
    EXPECT_THROW(force_near_truth(x, {2}, MatX3::Zero(2, 3), kDistance), Error);
}

}  // namespace
}  // namespace force_near_truth_test
}  // namespace bcid::metrics

// Tests of force_direction: Gaussian spreading by hand, angles of rotated and shifted fields.
#include <bcid/metrics/force_direction.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

namespace bcid::metrics {
namespace force_direction_test {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kAngleTolerance = 1e-9;  // degrees

MatX3 line_of_nodes(const std::vector<double>& x_mm) {
    MatX3 x = MatX3::Zero(static_cast<Index>(x_mm.size()), 3);
    for (size_t i = 0; i < x_mm.size(); ++i) x(static_cast<Index>(i), 0) = 1e-3 * x_mm[i];
    return x;
}

TEST(ForceDirection, ZeroRadiusKeepsTheForcesOfTheNodes) {
    const MatX3 x = line_of_nodes({0, 1, 2, 3});
    MatX3 f(4, 3);
    f << 1, 0, 0, 0, 2, 0, 0, 0, 3, 4, 4, 4;
    const MatX3 s = spread_forces(x, {0, 1, 2}, f, 0.0);
    EXPECT_EQ(s.topRows(3), f.topRows(3));
    EXPECT_EQ(s.row(3).norm(), 0.0);  // not a surface node
}

TEST(ForceDirection, HandComputedGaussianWeights) {
    // Nodes at 0, 1 and 3 mm, one force of 1 N (y) at node 0, radius 2 mm (sigma 1 mm).
    const MatX3 x = line_of_nodes({0, 1, 3});
    MatX3 f = MatX3::Zero(3, 3);
    f(0, 1) = 1.0;
    const MatX3 s = spread_forces(x, {0, 1, 2}, f, 0.002);
    const double w1 = std::exp(-0.5), w2 = std::exp(-2.0);  // d = 1 mm and d = 2 mm
    EXPECT_NEAR(s(0, 1), 1.0 / (1.0 + w1), kTolerance);     // node 2 is 3 mm away: left out
    EXPECT_NEAR(s(1, 1), w1 / (1.0 + w1 + w2), kTolerance);
    EXPECT_NEAR(s(2, 1), 0.0, kTolerance);  // its only neighbour, node 1, carries nothing
    EXPECT_THROW(spread_forces(x, {0, 1, 2}, f, -1.0), Error);
}

TEST(ForceDirection, IdenticalFieldsHaveZeroAngle) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    const MatX3 x = line_of_nodes({0, 1, 2, 3, 4, 5});
    MatX3 f(6, 3);
    for (Index i = 0; i < f.size(); ++i) f.data()[i] = n(rng);
    const DirectionComparison d = compare_directions(x, {0, 1, 2, 3, 4, 5}, f, f, 0.002, 0.05);
    EXPECT_FALSE(d.nodes.empty());
    EXPECT_NEAR(d.mean_angle_deg, 0.0, kAngleTolerance);
    EXPECT_NEAR(d.median_angle_deg, 0.0, kAngleTolerance);
}

TEST(ForceDirection, RotatedFieldHasTheRotationAngle) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    const MatX3 x = line_of_nodes({0, 1, 2, 3, 4});
    MatX3 f(5, 3);
    for (Index i = 0; i < f.size(); ++i) f.data()[i] = n(rng);
    // Rotating every force by 30 degrees about one axis rotates every spread force the same way.
    const Mat3 r =
        Eigen::AngleAxisd(std::numbers::pi / 6.0, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const MatX3 g = f * r.transpose();
    const DirectionComparison d = compare_directions(x, {0, 1, 2, 3, 4}, f, g, 0.002, 0.0);
    EXPECT_EQ(d.nodes.size(), 5u);
    // The angle between F and R F is 30 degrees only for F across the axis; it is less
    // otherwise, so check against each node's own value.
    const MatX3 sf = spread_forces(x, {0, 1, 2, 3, 4}, f, 0.002);
    for (size_t k = 0; k < d.nodes.size(); ++k) {
        const Vec3 a = sf.row(d.nodes[k]).normalized(), b = r * a;
        const double expected =
            std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi;
        EXPECT_NEAR(d.angle_deg[static_cast<Index>(k)], expected, 1e-6);
        EXPECT_LE(d.angle_deg[static_cast<Index>(k)], 30.0 + 1e-9);
    }
    // Across the axis it is exactly 30 degrees.
    MatX3 across = MatX3::Zero(5, 3);
    const Vec3 perpendicular = Vec3(1, 2, 3).cross(Vec3::UnitX()).normalized();
    across.row(2) = perpendicular.transpose();
    const DirectionComparison e =
        compare_directions(x, {0, 1, 2, 3, 4}, across, across * r.transpose(), 0.002, 0.05);
    EXPECT_NEAR(e.mean_angle_deg, 30.0, kAngleTolerance);
}

TEST(ForceDirection, ForcesOnNeighbouringNodesCompareAfterSpreading) {
    // The truth loads node 1, the identification its neighbour node 2 (1 mm away), same
    // direction: without spreading there is no common node, with a 2 mm radius the angle is 0.
    const MatX3 x = line_of_nodes({0, 1, 2, 3, 10});
    MatX3 t = MatX3::Zero(5, 3), r = MatX3::Zero(5, 3);
    t(1, 1) = 1.0;
    r(2, 1) = 0.8;
    const std::vector<Index> nodes{0, 1, 2, 3, 4};
    const DirectionComparison none = compare_directions(x, nodes, t, r, 0.0, 0.05);
    EXPECT_TRUE(none.nodes.empty());
    EXPECT_TRUE(std::isnan(none.mean_angle_deg));
    const DirectionComparison spread = compare_directions(x, nodes, t, r, 0.002, 0.05);
    EXPECT_EQ(spread.nodes, (std::vector<Index>{0, 1, 2, 3}));
    EXPECT_NEAR(spread.mean_angle_deg, 0.0, kAngleTolerance);
}

}  // namespace
}  // namespace force_direction_test
}  // namespace bcid::metrics

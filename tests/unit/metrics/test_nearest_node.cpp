// Tests of nearest_node: hand-placed nodes on a line, and a seeded cloud against brute force.
#include <bcid/metrics/nearest_node.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace bcid::metrics {
namespace nearest_node_test {
namespace {

// Nodes on the x axis, 1 m apart: distances are exact integers.
MatX3 line_of_nodes(Index n) {
    MatX3 x = MatX3::Zero(n, 3);
    for (Index i = 0; i < n; ++i) x(i, 0) = static_cast<double>(i);
    return x;
}

TEST(NearestNode, NearestTargetWithinTheDistance) {
    const MatX3 x = line_of_nodes(10);
    const std::vector<Index> targets{2, 7};
    // Within 1.5 m: 1..3 near 2, 6..8 near 7; 0, 4, 5 and 9 are 2 m or more from both.
    EXPECT_EQ(nearest_nodes_within(x, targets, 1.5),
              (std::vector<Index>{-1, 2, 2, 2, -1, -1, 7, 7, 7, -1}));
    // A node exactly at the distance counts; node 5 (3 m from 2, 2 m from 7) goes to the nearer.
    EXPECT_EQ(nearest_nodes_within(x, targets, 2.0),
              (std::vector<Index>{2, 2, 2, 2, 2, 7, 7, 7, 7, 7}));
    // Distance 0: the targets themselves.
    EXPECT_EQ(nearest_nodes_within(x, targets, 0.0),
              (std::vector<Index>{-1, -1, 2, -1, -1, -1, -1, 7, -1, -1}));
}

TEST(NearestNode, NoTargetsAndBadInput) {
    const MatX3 x = line_of_nodes(3);
    EXPECT_EQ(nearest_nodes_within(x, {}, 10.0), (std::vector<Index>{-1, -1, -1}));
    EXPECT_THROW(nearest_nodes_within(x, {0}, -1.0), Error);
    EXPECT_THROW(nearest_nodes_within(x, {3}, 1.0), Error);
    EXPECT_THROW(nearest_nodes_within(x, {-1}, 1.0), Error);
}

TEST(NearestNode, MatchesBruteForceOnARandomCloud) {
    constexpr Index kNodes = 500;
    constexpr Index kTargets = 40;
    constexpr double kDistance = 0.15;  // m, in a unit cube: some nodes near, some not
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(0.0, 1.0);
    MatX3 x(kNodes, 3);
    for (Index i = 0; i < kNodes; ++i)
        for (int c = 0; c < 3; ++c) x(i, c) = u(rng);
    std::vector<Index> targets;
    for (Index k = 0; k < kTargets; ++k) targets.push_back(k * (kNodes / kTargets));
    const std::vector<Index> found = nearest_nodes_within(x, targets, kDistance);
    Index near = 0;
    for (Index i = 0; i < kNodes; ++i) {
        Index best = -1;
        double best_d = std::numeric_limits<double>::infinity();
        for (const Index t : targets) {
            const double d = (x.row(i) - x.row(t)).norm();
            if (d < best_d) {
                best_d = d;
                best = t;
            }
        }
        EXPECT_EQ(found[static_cast<size_t>(i)], best_d <= kDistance ? best : -1) << "node " << i;
        near += best_d <= kDistance ? 1 : 0;
    }
    EXPECT_GT(near, kTargets);  // the sweep covers both outcomes
    EXPECT_LT(near, kNodes);
}

}  // namespace
}  // namespace nearest_node_test
}  // namespace bcid::metrics

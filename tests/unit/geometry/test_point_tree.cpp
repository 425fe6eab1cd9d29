// Tests of PointTree: k nearest neighbours against a brute-force search.
#include <bcid/geometry/point_tree.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace bcid::geometry {
namespace {

// Indices of the k points nearest to q by sorting every distance.
std::vector<Index> brute_force(const MatX3& points, const Vec3& q, Index k) {
    std::vector<Index> order(static_cast<size_t>(points.rows()));
    std::iota(order.begin(), order.end(), Index{0});
    std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) {
        return (points.row(a).transpose() - q).squaredNorm() <
               (points.row(b).transpose() - q).squaredNorm();
    });
    order.resize(static_cast<size_t>(std::min(k, points.rows())));
    return order;
}

TEST(PointTree, MatchesBruteForce) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> uniform(-0.05, 0.05);
    MatX3 points(500, 3);
    for (Index i = 0; i < points.rows(); ++i)
        points.row(i) << uniform(rng), uniform(rng), uniform(rng);
    const PointTree tree(points);
    EXPECT_EQ(tree.size(), 500);
    for (int trial = 0; trial < 50; ++trial) {
        const Vec3 q(2 * uniform(rng), 2 * uniform(rng), 2 * uniform(rng));
        for (const Index k : {1, 7, 30})
            EXPECT_EQ(tree.nearest(q, k), brute_force(points, q, k)) << "k " << k;
        EXPECT_EQ(tree.nearest(q), brute_force(points, q, 1).front());
    }
}

TEST(PointTree, FewerPointsThanAskedAndEmptyTrees) {
    MatX3 points(3, 3);
    points << 0, 0, 0, 1, 0, 0, 3, 0, 0;
    const PointTree tree(points);
    EXPECT_EQ(tree.nearest(Vec3(2.9, 0, 0), 10), (std::vector<Index>{2, 1, 0}));
    EXPECT_TRUE(tree.nearest(Vec3::Zero(), 0).empty());
    const PointTree empty{MatX3(0, 3)};
    EXPECT_EQ(empty.size(), 0);
    EXPECT_EQ(empty.nearest(Vec3::Zero()), -1);
    PointTree source(points);
    const PointTree moved = std::move(source);
    EXPECT_EQ(moved.nearest(Vec3(0.9, 0, 0)), 1);
}

}  // namespace
}  // namespace bcid::geometry

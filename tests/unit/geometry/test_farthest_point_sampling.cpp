#include <bcid/geometry/farthest_point_sampling.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace bcid::geometry {
namespace {

// A dense cluster of 1000 points at the origin and 8 cube corners: the subset of 9 takes each
// corner once and one point of the cluster, first the corner farthest from the centroid.
TEST(FarthestPointSampling, SpreadsOverSparseAndDenseParts) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    MatX3 p(1008, 3);
    for (Index i = 0; i < 1000; ++i) p.row(i) << u(rng), u(rng), u(rng);
    for (int c = 0; c < 8; ++c)
        p.row(1000 + c) << (c & 1 ? 1 : -1), (c & 2 ? 1 : -1), (c & 4 ? 1.1 : -1);
    const std::vector<Index> s = farthest_point_sampling(p, 9);
    ASSERT_EQ(s.size(), 9u);
    EXPECT_GE(s.front(), 1004);  // a corner at z = 1.1, the farthest from the centroid
    const std::set<Index> chosen(s.begin(), s.end());
    EXPECT_EQ(chosen.size(), 9u);
    EXPECT_EQ(std::count_if(s.begin(), s.end(), [](Index i) { return i >= 1000; }), 8);
}

TEST(FarthestPointSampling, AllPointsOrNone) {
    const MatX3 p = MatX3::Random(5, 3);
    EXPECT_EQ(farthest_point_sampling(p, 5), (std::vector<Index>{0, 1, 2, 3, 4}));
    EXPECT_EQ(farthest_point_sampling(p, 50).size(), 5u);
    EXPECT_TRUE(farthest_point_sampling(p, 0).empty());
}

}  // namespace
}  // namespace bcid::geometry

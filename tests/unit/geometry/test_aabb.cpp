#include <bcid/geometry/aabb.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bcid::geometry {
namespace aabb_test {
namespace {

constexpr double kTol = 1e-15;

TEST(Aabb, DefaultIsEmptyAndInfinitelyFar) {
    const Aabb box;
    EXPECT_TRUE(box.empty());
    EXPECT_EQ(squared_distance(box, Vec3::Zero()), std::numeric_limits<double>::infinity());
}

TEST(Aabb, ExpandContainsPointsAndBoxes) {
    Aabb box;
    box.expand(Vec3(1, 2, 3));
    EXPECT_FALSE(box.empty());
    box.expand(Vec3(-1, 0, 5));
    Aabb other;
    other.expand(Vec3(0, 4, 4));
    box.expand(other);
    EXPECT_EQ(box.lower, Vec3(-1, 0, 3));
    EXPECT_EQ(box.upper, Vec3(1, 4, 5));
    EXPECT_EQ(box.center(), Vec3(0, 2, 4));
}

TEST(Aabb, SquaredDistanceIsZeroInsideAndEuclideanOutside) {
    Aabb box;
    box.expand(Vec3(0, 0, 0));
    box.expand(Vec3(1, 2, 3));
    EXPECT_EQ(squared_distance(box, Vec3(0.5, 1, 1)), 0.0);
    EXPECT_EQ(squared_distance(box, Vec3(1, 2, 3)), 0.0);
    EXPECT_NEAR(squared_distance(box, Vec3(2, 1, 1)), 1.0, kTol);          // face region
    EXPECT_NEAR(squared_distance(box, Vec3(2, 3, 1)), 2.0, kTol);          // edge region
    EXPECT_NEAR(squared_distance(box, Vec3(-1, -2, 5)), 1 + 4 + 4, kTol);  // corner region
}

}  // namespace
}  // namespace aabb_test
}  // namespace bcid::geometry

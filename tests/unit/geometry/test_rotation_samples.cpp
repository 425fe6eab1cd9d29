#include <bcid/geometry/rotation_samples.hpp>

#include "support/tiny_meshes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <numbers>
#include <random>

namespace bcid::geometry {
namespace rotation_samples_test {
namespace {

constexpr double kTolerance = 1e-12;

double angle_deg(const Mat3& a, const Mat3& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / std::numbers::pi;
}

void expect_proper(const Mat3& m) {
    EXPECT_LT((m.transpose() * m - Mat3::Identity()).norm(), kTolerance);
    EXPECT_NEAR(m.determinant(), 1.0, kTolerance);
}

// The 24 are proper, distinct, closed under composition, and begin with the identity.
TEST(RotationSamples, CubeGroup) {
    const std::vector<Mat3> g = cube_rotations();
    ASSERT_EQ(g.size(), 24u);
    EXPECT_EQ(g.front(), Mat3::Identity());
    for (size_t i = 0; i < g.size(); ++i) {
        expect_proper(g[i]);
        for (size_t j = 0; j < i; ++j) EXPECT_GT((g[i] - g[j]).norm(), 1.0);
        for (const Mat3& h : g) {
            const Mat3 product = g[i] * h;
            EXPECT_TRUE(std::any_of(g.begin(), g.end(), [&](const Mat3& k) {
                return (k - product).norm() < kTolerance;
            }));
        }
    }
}

// The spiral's rotations are proper and cover SO(3): no seeded random rotation is farther than
// 60 degrees from one of 72 of them (measured: 58; no 72 rotations can do better than 37).
TEST(RotationSamples, UniformSpiralCoversTheRotations) {
    EXPECT_TRUE(uniform_rotations(0).empty());
    const std::vector<Mat3> u = uniform_rotations(72);
    ASSERT_EQ(u.size(), 72u);
    for (const Mat3& m : u) expect_proper(m);
    std::mt19937 rng{0};
    double worst = 0.0;
    for (int trial = 0; trial < 2000; ++trial) {
        const Mat3 r = test::random_rotation(rng);
        double nearest = 180.0;
        for (const Mat3& m : u) nearest = std::min(nearest, angle_deg(m, r));
        worst = std::max(worst, nearest);
    }
    EXPECT_LT(worst, 60.0);
    EXPECT_EQ(uniform_rotations(72)[5], u[5]);  // deterministic
}

}  // namespace
}  // namespace rotation_samples_test
}  // namespace bcid::geometry

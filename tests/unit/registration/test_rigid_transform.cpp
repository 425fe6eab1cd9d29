#include <bcid/registration/rigid_transform.hpp>

#include "support/tiny_meshes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <numbers>
#include <random>

namespace bcid::registration {
namespace {

constexpr double kTolerance = 1e-12;

RigidTransform turn(double angle_deg, const Vec3& axis, const Vec3& translation = Vec3::Zero()) {
    return {Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180.0, axis.normalized())
                .toRotationMatrix(),
            translation};
}

TEST(RigidTransform, AppliesRowByRow) {
    const RigidTransform t = turn(90.0, Vec3::UnitZ(), Vec3(1, 2, 3));
    MatX3 p(2, 3);
    p << 1, 0, 0, 0, 1, 0;
    const MatX3 q = t.apply(p);
    EXPECT_LT((q.row(0) - Eigen::RowVector3d(1, 3, 3)).norm(), kTolerance);
    EXPECT_LT((q.row(1) - Eigen::RowVector3d(0, 2, 3)).norm(), kTolerance);
    EXPECT_LT((t.apply(Vec3(1, 0, 0)) - Vec3(1, 3, 3)).norm(), kTolerance);
}

TEST(RigidTransform, ComposesAndInverts) {
    std::mt19937 rng{0};
    const RigidTransform a{test::random_rotation(rng), Vec3(0.1, -0.2, 0.3)};
    const RigidTransform b{test::random_rotation(rng), Vec3(-1, 0.5, 2)};
    const Vec3 x(0.3, 0.7, -0.4);
    EXPECT_LT((b.after(a).apply(x) - b.apply(a.apply(x))).norm(), kTolerance);
    EXPECT_LT((a.inverse().apply(a.apply(x)) - x).norm(), kTolerance);
    EXPECT_LT((a.after(a.inverse()).rotation - Mat3::Identity()).norm(), kTolerance);
}

TEST(RigidTransform, AxisAngleAtZeroNinetyAndHalfTurn) {
    const RigidTransform identity;
    EXPECT_EQ(identity.angle_deg(), 0.0);
    EXPECT_EQ(identity.axis(), Vec3::UnitZ());
    for (const double angle : {0.5, 90.0, 179.0, 180.0}) {
        const Vec3 axis = Vec3(1, -2, 0.5).normalized();
        const RigidTransform t = turn(angle, axis);
        EXPECT_NEAR(t.angle_deg(), angle, 1e-9);
        // At 180 degrees the axis is defined up to its sign.
        EXPECT_NEAR(std::abs(t.axis().dot(axis)), 1.0, 1e-9) << angle;
        EXPECT_LT((turn(t.angle_deg(), t.axis()).rotation - t.rotation).norm(), 1e-9) << angle;
    }
    EXPECT_NEAR(turn(-30.0, Vec3::UnitX()).angle_deg(), 30.0, 1e-9);
}

TEST(RigidTransform, RotationDistance) {
    const Mat3 a = turn(20.0, Vec3::UnitY()).rotation, b = turn(70.0, Vec3::UnitY()).rotation;
    EXPECT_NEAR(rotation_distance_deg(a, b), 50.0, 1e-9);
    EXPECT_NEAR(rotation_distance_deg(b, a), 50.0, 1e-9);
    EXPECT_NEAR(rotation_distance_deg(a, a), 0.0, 1e-6);
}

// The best fit recovers a rigid motion exactly, from all rows or from a subset, and tolerates
// a deformation of the other rows.
TEST(RigidTransform, BestFitRecoversTheMotion) {
    MatX3 x(6, 3);
    x << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 1, 1, 1, 0.5, -1, 2;
    const RigidTransform t{Eigen::AngleAxisd(1.1, Vec3(1, -2, 0.5).normalized()).toRotationMatrix(), Vec3(0.3, -4, 2)};
    MatX3 y = t.apply(x);
    const RigidTransform all = best_fit(x, y);
    EXPECT_LT(rotation_distance_deg(all.rotation, t.rotation), 1e-9);
    EXPECT_LT((all.translation - t.translation).norm(), 1e-12);
    y.row(5) += Vec3(5, 5, 5).transpose();  // off the subset
    const RigidTransform some = best_fit(x, y, {0, 1, 2, 3});
    EXPECT_LT(rotation_distance_deg(some.rotation, t.rotation), 1e-9);
    EXPECT_NEAR(some.rotation.determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace bcid::registration

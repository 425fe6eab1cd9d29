#include <bcid/simulation/obstacles.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "support/finite_difference.hpp"

namespace bcid::simulation {
namespace obstacles_test {
namespace {

constexpr double kTol = 1e-14;

TEST(Obstacles, PlaneAndSphereDistances) {
    const Obstacle plane = PlaneObstacle{Vec3(0, -0.001, 0), Vec3::UnitY()};
    EXPECT_NEAR(signed_distance(plane, Vec3(3, 0.002, -1)).distance, 0.003, kTol);
    EXPECT_NEAR(signed_distance(plane, Vec3(3, -0.002, -1)).distance, -0.001, kTol);
    const Obstacle ball = SphereObstacle{Vec3(1, 1, 1), 0.5};
    const SignedDistance d = signed_distance(ball, Vec3(1, 1, 2));
    EXPECT_NEAR(d.distance, 0.5, kTol);
    EXPECT_LT((d.normal - Vec3::UnitZ()).norm(), kTol);
    EXPECT_NEAR(signed_distance(ball, Vec3(1, 1.2, 1)).distance, -0.3, kTol);
}

TEST(Obstacles, RotatedBoxFacesEdgesCornersAndInside) {
    BoxObstacle box;
    box.center = Vec3(0.1, 0.2, 0.3);
    box.rotation = Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    box.half_extents = Vec3(0.01, 0.02, 0.03);
    const auto world = [&](const Vec3& local) -> Vec3 { return box.center + box.rotation * local; };
    // Face: 0.005 beyond the +x face.
    SignedDistance d = signed_distance(box, world(Vec3(0.015, 0.0, 0.01)));
    EXPECT_NEAR(d.distance, 0.005, kTol);
    EXPECT_LT((d.normal - box.rotation.col(0)).norm(), 1e-12);
    // Corner: (0.003, 0.004, 0) beyond the +x +y edge.
    d = signed_distance(box, world(Vec3(0.013, 0.024, 0.0)));
    EXPECT_NEAR(d.distance, 0.005, kTol);
    // Inside: nearest is the -z face at 0.002.
    d = signed_distance(box, world(Vec3(0.0, 0.0, -0.028)));
    EXPECT_NEAR(d.distance, -0.002, kTol);
    EXPECT_LT((d.normal + box.rotation.col(2)).norm(), 1e-12);
}

// A box tilted about y, for the derivative checks.
BoxObstacle tilted_box() {
    BoxObstacle box;
    box.rotation = Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix();
    box.half_extents = Vec3(0.5, 0.4, 0.3);
    return box;
}

TEST(Obstacles, NormalIsTheGradientOfTheDistance) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const Obstacle& o : {Obstacle{tilted_box()}, Obstacle{SphereObstacle{Vec3(0.1, 0, 0), 0.4}}}) {
        for (int trial = 0; trial < 20; ++trial) {
            const VecX x = Vec3(u(rng), u(rng), u(rng));
            const auto f = [&](const VecX& y) { return VecX::Constant(1, signed_distance(o, Vec3(y)).distance); };
            const MatX fd = test::central_difference_jacobian(f, x, 1e-7);
            EXPECT_LT((fd.row(0).transpose() - signed_distance(o, Vec3(x)).normal).norm(), 1e-6);
        }
    }
}

// The curvature (Hessian) is the derivative of the normal: zero beyond a face and inside,
// cylindrical near a box edge, spherical near a corner and for a sphere.
TEST(Obstacles, HessianIsTheGradientOfTheNormal) {
    std::mt19937 rng{1};
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int curved = 0;
    for (const Obstacle& o : {Obstacle{tilted_box()}, Obstacle{SphereObstacle{Vec3(0.1, 0, 0), 0.4}},
                              Obstacle{PlaneObstacle{Vec3::Zero(), Vec3(0, 0.6, 0.8)}}}) {
        for (int trial = 0; trial < 30; ++trial) {
            const VecX x = Vec3(u(rng), u(rng), u(rng));
            const auto f = [&](const VecX& y) { return VecX(signed_distance(o, Vec3(y)).normal); };
            const MatX fd = test::central_difference_jacobian(f, x, 1e-7);
            const Mat3 H = signed_distance(o, Vec3(x)).hessian;
            EXPECT_LT((fd - MatX(H)).norm(), 1e-5 * (1.0 + H.norm())) << obstacle_kind(o) << " at " << x.transpose();
            EXPECT_LT((H - H.transpose()).norm(), 1e-12);
            curved += H.norm() > 1e-9 ? 1 : 0;
        }
    }
    EXPECT_GT(curved, 30);  // the sphere everywhere, and some box edges and corners
}

TEST(Obstacles, ImpossiblePosesAreErrors) {
    BoxObstacle box;
    box.rotation = Mat3::Identity();
    box.rotation(0, 0) = -1.0;  // a reflection
    EXPECT_THROW(check_obstacle(box, "obstacles[0]"), Error);
    box.rotation = 2.0 * Mat3::Identity();
    EXPECT_THROW(check_obstacle(box, "obstacles[0]"), Error);
    box.rotation = Mat3::Identity();
    box.half_extents = Vec3(1, 0, 1);
    EXPECT_THROW(check_obstacle(box, "obstacles[0]"), Error);
    EXPECT_THROW(check_obstacle(SphereObstacle{Vec3::Zero(), -1.0}, "obstacles[1]"), Error);
    EXPECT_THROW(check_obstacle(PlaneObstacle{Vec3::Zero(), Vec3::Zero()}, "obstacles[2]"), Error);
}

}  // namespace
}  // namespace obstacles_test
}  // namespace bcid::simulation

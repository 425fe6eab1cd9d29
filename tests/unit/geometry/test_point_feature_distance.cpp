// Point-plane and point-line distances: values against the closed forms, gradients and Hessians
// against finite differences over random poses.
#include <bcid/geometry/point_feature_distance.hpp>

#include <gtest/gtest.h>

#include <random>

#include "support/finite_difference.hpp"

namespace bcid::geometry {
namespace {

constexpr double kValueTol = 1e-14;
constexpr double kDerivativeTol = 1e-6;  // relative, central differences with step 1e-6
constexpr double kStep = 1e-6;

Vec3 random_vec(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return Vec3(u(rng), u(rng), u(rng));
}

TEST(PointFeatureDistance, PlaneValueGradientAndHessian) {
    std::mt19937 rng{0};
    for (int trial = 0; trial < 20; ++trial) {
        const Vec3 c = 2.0 * random_vec(rng), x0 = random_vec(rng), x1 = random_vec(rng), x2 = random_vec(rng);
        const FeatureDistance<3> d = point_plane_distance(c, x0, x1, x2);
        const Vec3 n = (x1 - x0).cross(x2 - x0).normalized();
        EXPECT_NEAR(d.value, std::abs(n.dot(c - x0)), kValueTol);
        const auto value = [&](const VecX& x) {
            return VecX::Constant(1, point_plane_distance(c, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6)).value);
        };
        const auto gradient = [&](const VecX& x) {
            return VecX(point_plane_distance(c, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6)).gradient);
        };
        VecX x(9);
        x << x0, x1, x2;
        EXPECT_LT(test::relative_difference(d.gradient.transpose(), test::central_difference_jacobian(value, x, kStep)),
                  kDerivativeTol);
        EXPECT_LT(test::relative_difference(d.hessian, test::central_difference_jacobian(gradient, x, kStep)),
                  kDerivativeTol);
        EXPECT_LT((d.hessian - d.hessian.transpose()).cwiseAbs().maxCoeff(), kValueTol * d.hessian.cwiseAbs().maxCoeff() * 100);
    }
}

TEST(PointFeatureDistance, LineValueGradientAndHessian) {
    std::mt19937 rng{1};
    for (int trial = 0; trial < 20; ++trial) {
        const Vec3 c = 2.0 * random_vec(rng), x0 = random_vec(rng), x1 = random_vec(rng);
        const FeatureDistance<2> d = point_line_distance(c, x0, x1);
        const Vec3 e = (x1 - x0).normalized();
        EXPECT_NEAR(d.value, ((c - x0) - (c - x0).dot(e) * e).norm(), kValueTol);
        const auto value = [&](const VecX& x) {
            return VecX::Constant(1, point_line_distance(c, x.segment<3>(0), x.segment<3>(3)).value);
        };
        const auto gradient = [&](const VecX& x) { return VecX(point_line_distance(c, x.segment<3>(0), x.segment<3>(3)).gradient); };
        VecX x(6);
        x << x0, x1;
        EXPECT_LT(test::relative_difference(d.gradient.transpose(), test::central_difference_jacobian(value, x, kStep)),
                  kDerivativeTol);
        EXPECT_LT(test::relative_difference(d.hessian, test::central_difference_jacobian(gradient, x, kStep)),
                  kDerivativeTol);
    }
}

TEST(PointFeatureDistance, TranslatingTheWholeFaceIsMovingThePointTheOtherWay) {
    // Moving x0, x1, x2 together by delta is moving c by -delta: the sum of the node blocks of the
    // Hessian is the point's own Hessian, (I - n n^T) / d for the line and 0 for the plane.
    const Vec3 c(0.2, 0.3, 0.5), x0(0, 0, 0), x1(1, 0, 0), x2(0, 1, 0);
    const FeatureDistance<3> plane = point_plane_distance(c, x0, x1, x2);
    Mat3 sum = Mat3::Zero();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) sum += plane.hessian.block<3, 3>(3 * a, 3 * b);
    EXPECT_LT(sum.cwiseAbs().maxCoeff(), kValueTol);
    const FeatureDistance<2> line = point_line_distance(c, x0, x1);
    Mat3 line_sum = Mat3::Zero();
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) line_sum += line.hessian.block<3, 3>(3 * a, 3 * b);
    const Vec3 n = Vec3(0, 0.3, 0.5).normalized();
    const Mat3 expected = (Mat3::Identity() - Vec3::UnitX() * Vec3::UnitX().transpose() - n * n.transpose()) / line.value;
    EXPECT_LT((line_sum - expected).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace bcid::geometry

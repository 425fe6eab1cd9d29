#include <bcid/fem/tet_shape.hpp>

#include <gtest/gtest.h>

namespace bcid::fem {
namespace {

TEST(TetShape, VolumeGradientsAndDeformationGradient) {
    const Vec3 X0(0, 0, 0), X1(2, 0, 0), X2(0, 3, 0), X3(0, 0, 4);
    const TetShape s = tet_shape(X0, X1, X2, X3);
    EXPECT_NEAR(s.rest_volume, 4.0, 1e-14);
    EXPECT_LT(s.grad.colwise().sum().norm(), 1e-14);  // partition of unity
    Mat3 A;
    A << 1.1, 0.2, 0.0, -0.1, 0.9, 0.3, 0.05, 0.0, 1.2;
    const Vec3 b(0.5, -0.2, 1.0);
    const Mat3 F = deformation_gradient(s, A * X0 + b, A * X1 + b, A * X2 + b, A * X3 + b);
    EXPECT_LT((F - A).norm(), 1e-14);
    Vec12 x;
    x << A * X0 + b, A * X1 + b, A * X2 + b, A * X3 + b;
    const Vec9 vecF = deformation_gradient_map(s) * x;
    EXPECT_LT((Eigen::Map<const Mat3>(vecF.data()) - A).norm(), 1e-14);
}

}  // namespace
}  // namespace bcid::fem

#include <bcid/fem/element_stiffness.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <random>

#include "support/finite_difference.hpp"
#include "support/tiny_meshes.hpp"

namespace bcid::fem {
namespace {

constexpr double kFdTol = 1e-6;
const Lame kLame = lame_parameters(Material{5000.0, 0.45, 1000.0});

struct Tet {
    TetShape shape;
    Vec12 rest;
};

Tet make_tet() {
    const Vec3 X0(0.0, 0.0, 0.0), X1(0.011, 0.001, 0.0), X2(0.002, 0.009, 0.001), X3(0.001, 0.002, 0.01);
    Tet t{tet_shape(X0, X1, X2, X3), Vec12()};
    t.rest << X0, X1, X2, X3;
    return t;
}

Vec12 force_at(const Tet& t, const VecX& x) {
    const Mat3 F = deformation_gradient(t.shape, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
    return element_force(t.shape, corotated_stress(F, kLame).first_piola);
}

TEST(ElementStiffness, LinearStiffnessIsSymmetricWithSixZeroModes) {
    const Tet t = make_tet();
    const Mat12 K = linear_element_stiffness(t.shape, kLame);
    EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
    const Eigen::SelfAdjointEigenSolver<Mat12> eig(K);
    const auto ev = eig.eigenvalues();
    for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev[i]), 1e-10 * ev[11]);
    EXPECT_GT(ev[6], 1e-4 * ev[11]);
}

TEST(ElementStiffness, RigidlyRotatedTetHasZeroForce) {
    const Tet t = make_tet();
    std::mt19937 rng{0};
    const Mat3 R = test::random_rotation(rng);
    VecX x(12);
    for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = R * t.rest.segment<3>(3 * a) + Vec3(0.3, -1, 2);
    EXPECT_LT(force_at(t, x).norm(), 1e-12 * kLame.mu * 1e-4);
}

TEST(ElementStiffness, ConsistentStiffnessIsMinusTheForceDerivative) {
    const Tet t = make_tet();
    std::mt19937 rng{1};
    std::uniform_real_distribution<double> u(-0.002, 0.002);
    const Mat3 R = test::random_rotation(rng);
    VecX x(12);
    for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = R * t.rest.segment<3>(3 * a) + Vec3(u(rng), u(rng), u(rng));
    const Mat3 F = deformation_gradient(t.shape, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
    const Mat12 K = element_stiffness(t.shape, corotated_tangent(corotated_stress(F, kLame), kLame, Tangent::Consistent));
    const MatX fd = test::central_difference_jacobian([&](const VecX& y) { return VecX(force_at(t, y)); }, x, 1e-8);
    EXPECT_LT(test::relative_difference(MatX(-K), fd), kFdTol);
}

TEST(ElementStiffness, ElementForcesBalance) {
    const Tet t = make_tet();
    VecX x = t.rest;
    x[4] += 0.001;
    x[9] -= 0.0005;
    const Vec12 f = force_at(t, x);
    Vec3 sum = Vec3::Zero();
    for (int a = 0; a < 4; ++a) sum += f.segment<3>(3 * a);
    EXPECT_LT(sum.norm(), 1e-14 * f.norm() + 1e-18);
}

}  // namespace
}  // namespace bcid::fem

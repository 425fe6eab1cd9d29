#include <bcid/fem/element_stiffness.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cstring>
#include <random>
#include <vector>

#include "support/finite_difference.hpp"
#include "support/tiny_meshes.hpp"

namespace bcid::fem {
namespace element_stiffness_test {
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


// Positions of the tet's nodes under a random rotation, a stretch of up to `stretch` and a
// translation.
VecX deformed(const Tet& t, std::mt19937& rng, double stretch) {
    std::uniform_real_distribution<double> u(-stretch, stretch);
    const Mat3 R = test::random_rotation(rng);
    Mat3 S;
    S << 1 + u(rng), u(rng), u(rng), 0, 1 + u(rng), u(rng), 0, 0, 1 + u(rng);
    S = 0.5 * (S + S.transpose()).eval();
    VecX x(12);
    for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = R * S * t.rest.segment<3>(3 * a) + Vec3(0.1, -0.2, 0.3);
    return x;
}

Mat3 gradient_of(const Tet& t, const VecX& x) {
    return deformation_gradient(t.shape, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
}

TEST(ElementStiffness, ClosedFormEqualsTheNineByNineTangent) {
    const Tet t = make_tet();
    std::mt19937 rng{7};
    for (int trial = 0; trial < 200; ++trial) {
        const VecX x = deformed(t, rng, trial < 100 ? 0.05 : 0.4);
        const CorotatedStress s = corotated_stress(gradient_of(t, x), kLame);
        for (const Tangent tangent : {Tangent::Consistent, Tangent::RotatedLinear, Tangent::Projected}) {
            bool fb_old = false, fb_new = false;
            const Mat12 reference = element_stiffness(t.shape, corotated_tangent(s, kLame, tangent, &fb_old));
            const Mat12 closed = corotated_element_stiffness(t.shape, s, kLame, tangent, &fb_new);
            EXPECT_LT((closed - reference).norm(), 1e-13 * reference.norm()) << "trial " << trial;
            EXPECT_EQ(fb_old, fb_new);
        }
    }
}

TEST(ElementStiffness, ClosedFormIsMinusTheForceDerivative) {
    const Tet t = make_tet();
    std::mt19937 rng{3};
    for (int trial = 0; trial < 5; ++trial) {
        const VecX x = deformed(t, rng, 0.2);
        const Mat12 K = corotated_element_stiffness(t.shape, corotated_stress(gradient_of(t, x), kLame), kLame,
                                                    Tangent::Consistent);
        const MatX fd = test::central_difference_jacobian([&](const VecX& y) { return VecX(force_at(t, y)); }, x, 1e-8);
        EXPECT_LT(test::relative_difference(MatX(-K), fd), kFdTol);
        EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
    }
}

TEST(ElementStiffness, ClosedFormFallsBackWhereTheTangentDoes) {
    // Flattened onto a plane and folded: two signed singular values cancel (tr(S) I - S singular).
    const Tet t = make_tet();
    const Mat3 F = Vec3(1.0, 0.5, -0.5).asDiagonal();  // signed singular values 1, 0.5, -0.5
    VecX x(12);
    for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = F * t.rest.segment<3>(3 * a);
    const CorotatedStress s = corotated_stress(gradient_of(t, x), kLame);
    bool fb_old = false, fb_new = false;
    const Mat12 reference = element_stiffness(t.shape, corotated_tangent(s, kLame, Tangent::Consistent, &fb_old));
    const Mat12 closed = corotated_element_stiffness(t.shape, s, kLame, Tangent::Consistent, &fb_new);
    EXPECT_TRUE(fb_new);
    EXPECT_EQ(fb_old, fb_new);
    EXPECT_LT((closed - reference).norm(), 1e-13 * reference.norm());
}

TEST(ElementStiffness, FourLanesGiveTheFunctionsDoublesBitForBit) {
    // The element loop assembles four tets' stiffnesses at once (corotated_element_stiffness_four);
    // each must be corotated_element_stiffness's matrix to the last bit, for tets of different
    // shapes and sizes, rest to strongly strained and rotated states, and folded tets that fall
    // back to the R K R^T tangent, mixed within a group.
    std::mt19937 rng{11};
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vec3 folded_scales(1.0, 0.5, -0.5);
    Index compared = 0, fallbacks = 0;
    bool computed = false;
    for (int group = 0; group < 3000; ++group) {
        TetShape shapes[4];
        CorotatedState kept[4];
        for (int l = 0; l < 4; ++l) {
            const double size = std::pow(10.0, -3.0 + 2.0 * (u(rng) + 1.0) / 2.0);
            Vec3 X[4];
            X[0] = Vec3::Zero();
            for (int a = 1; a < 4; ++a) X[a] = size * (Vec3::Unit(a - 1) + 0.3 * Vec3(u(rng), u(rng), u(rng)));
            shapes[l] = tet_shape(X[0], X[1], X[2], X[3]);
            const Mat3 turn = test::random_rotation(rng);
            const double amount = std::pow(10.0, -8.0 + 7.5 * (u(rng) + 1.0) / 2.0);
            Mat3 H;
            for (int e = 0; e < 9; ++e) H.data()[e] = amount * u(rng);
            Mat3 F = turn * (Mat3::Identity() + H);
            if ((group + l) % 17 == 0) F = turn * Mat3(folded_scales.asDiagonal());  // falls back
            if ((group + l) % 29 == 0) F = Mat3::Identity();
            const CorotatedStress s = corotated_stress(F, kLame);
            kept[l] = {s.polar.rotation, s.strain};
        }
        const TetShape* const shape_of[4] = {&shapes[0], &shapes[1], &shapes[2], &shapes[3]};
        const CorotatedState* const kept_of[4] = {&kept[0], &kept[1], &kept[2], &kept[3]};
        for (const Tangent tangent : {Tangent::Consistent, Tangent::RotatedLinear}) {
            StiffnessLanes lanes;
            bool fell_back[4];
            if (!corotated_element_stiffness_four(shape_of, kept_of, kLame, tangent, lanes, fell_back)) continue;
            computed = true;
            for (int l = 0; l < 4; ++l) {
                bool fb = false;
                const Mat12 K = corotated_element_stiffness(shapes[l], kept[l], kLame, tangent, &fb);
                EXPECT_EQ(fell_back[l], fb);
                fallbacks += fb;
                Index differing = 0;
                for (int e = 0; e < 144; ++e) differing += std::memcmp(&lanes.entry[e][l], K.data() + e, sizeof(double)) != 0;
                EXPECT_EQ(differing, 0) << "group " << group << " lane " << l << " tangent " << static_cast<int>(tangent);
                ++compared;
            }
        }
    }
    if (!computed) GTEST_SKIP() << "no AVX on this CPU: the element loop uses the one-element function";
    EXPECT_EQ(compared, 3000 * 4 * 2);
    EXPECT_GT(fallbacks, 100);
    // Projected goes through the 9x9 tangent: not taken.
    StiffnessLanes lanes;
    bool fell_back[4];
    TetShape shape = tet_shape(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ());
    CorotatedState rest{Mat3::Identity(), Mat3::Zero()};
    const TetShape* const shape_of[4] = {&shape, &shape, &shape, &shape};
    const CorotatedState* const kept_of[4] = {&rest, &rest, &rest, &rest};
    EXPECT_FALSE(corotated_element_stiffness_four(shape_of, kept_of, kLame, Tangent::Projected, lanes, fell_back));
}

}  // namespace
}  // namespace element_stiffness_test
}  // namespace bcid::fem

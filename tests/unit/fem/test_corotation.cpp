#include <bcid/fem/corotation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "support/tiny_meshes.hpp"

namespace bcid::fem {
namespace corotation_test {
namespace {

constexpr double kZeroTol = 1e-10;
constexpr double kFdStep = 1e-7;
constexpr double kFdTol = 1e-6;

const Lame kLame = lame_parameters(Material{5000.0, 0.45, 1000.0});

Mat3 stretched(std::mt19937& rng, double amount) {
    std::uniform_real_distribution<double> u(-amount, amount);
    Mat3 M = Mat3::Identity();
    for (int i = 0; i < 9; ++i) M.data()[i] += u(rng);
    return test::random_rotation(rng) * M;
}

Mat9 finite_difference_tangent(const Mat3& F) {
    Mat9 H;
    for (int m = 0; m < 9; ++m) {
        Mat3 Fp = F, Fm = F;
        Fp.data()[m] += kFdStep;
        Fm.data()[m] -= kFdStep;
        const Mat3 dP = (corotated_stress(Fp, kLame).first_piola -
                         corotated_stress(Fm, kLame).first_piola) / (2 * kFdStep);
        H.col(m) = Eigen::Map<const Vec9>(dP.data());
    }
    return H;
}

TEST(Corotation, RigidRotationGivesZeroStrainAndStress) {
    std::mt19937 rng{0};
    const Mat3 quarter_turn = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
    for (const Mat3& R : {quarter_turn, test::random_rotation(rng)}) {
        const CorotatedStress s = corotated_stress(R, kLame);
        EXPECT_LT(s.strain.norm(), kZeroTol);
        EXPECT_LT(s.first_piola.norm(), kZeroTol * kLame.mu);
        EXPECT_LT(von_mises(s.stress), kZeroTol * kLame.mu);
        EXPECT_LT((s.polar.rotation - R).norm(), kZeroTol);
    }
}

TEST(Corotation, FirstPiolaIsTheGradientOfTheEnergy) {
    std::mt19937 rng{1};
    for (int trial = 0; trial < 10; ++trial) {
        const Mat3 F = stretched(rng, 0.2);
        const CorotatedStress s = corotated_stress(F, kLame);
        Mat3 fd;
        for (int m = 0; m < 9; ++m) {
            Mat3 Fp = F, Fm = F;
            Fp.data()[m] += kFdStep;
            Fm.data()[m] -= kFdStep;
            fd.data()[m] = (corotated_stress(Fp, kLame).energy_density -
                            corotated_stress(Fm, kLame).energy_density) / (2 * kFdStep);
        }
        EXPECT_LT((s.first_piola - fd).norm(), kFdTol * s.first_piola.norm());
    }
}

TEST(Corotation, ConsistentTangentMatchesFiniteDifferences) {
    std::mt19937 rng{2};
    for (int trial = 0; trial < 20; ++trial) {
        const Mat3 F = stretched(rng, 0.25);
        const CorotatedStress s = corotated_stress(F, kLame);
        bool fell_back = false;
        const Mat9 H = corotated_tangent(s, kLame, Tangent::Consistent, &fell_back);
        EXPECT_FALSE(fell_back);
        const Mat9 fd = finite_difference_tangent(F);
        EXPECT_LT((H - fd).norm(), kFdTol * fd.norm());
        EXPECT_LT((H - H.transpose()).norm(), 1e-9 * H.norm());  // Hessian of psi
    }
}

TEST(Corotation, RotatedLinearTangentIsOnlyAnApproximationUnderStress) {
    std::mt19937 rng{3};
    const Mat3 F = stretched(rng, 0.2);
    const CorotatedStress s = corotated_stress(F, kLame);
    const Mat9 approx = corotated_tangent(s, kLame, Tangent::RotatedLinear);
    const Mat9 fd = finite_difference_tangent(F);
    EXPECT_GT((approx - fd).norm(), 1e-3 * fd.norm());
}

TEST(Corotation, TangentsAgreeAtRest) {
    const CorotatedStress s = corotated_stress(Mat3::Identity(), kLame);
    EXPECT_LT((corotated_tangent(s, kLame, Tangent::Consistent) -
               corotated_tangent(s, kLame, Tangent::RotatedLinear)).norm(), 1e-9 * kLame.lambda);
}

TEST(Corotation, DegenerateInversionFallsBackToRotatedLinear) {
    Mat3 F = Mat3::Identity();
    F(1, 1) = 0.5;
    F(2, 2) = -0.5;  // two signed singular values cancel: tr(S) I - S is singular
    const CorotatedStress s = corotated_stress(F, kLame);
    bool fell_back = false;
    const Mat9 H = corotated_tangent(s, kLame, Tangent::Consistent, &fell_back);
    EXPECT_TRUE(fell_back);
    EXPECT_TRUE(H.allFinite());
}

TEST(Corotation, VonMisesOfUniaxialStressIsItsMagnitude) {
    Mat3 sigma = Mat3::Zero();
    sigma(0, 0) = 123.0;
    EXPECT_NEAR(von_mises(sigma), 123.0, 1e-12);
    EXPECT_NEAR(von_mises(7.0 * Mat3::Identity()), 0.0, 1e-12);  // hydrostatic
    Mat3 shear = Mat3::Zero();
    shear(0, 1) = shear(1, 0) = 10.0;
    EXPECT_NEAR(von_mises(shear), std::sqrt(3.0) * 10.0, 1e-12);
}

}  // namespace
}  // namespace corotation_test
}  // namespace bcid::fem

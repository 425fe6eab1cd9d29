#include <bcid/linalg/polar_decomposition.hpp>

#include <gtest/gtest.h>

#include <random>

#include "support/tiny_meshes.hpp"

namespace bcid::linalg {
namespace polar_decomposition_test {
namespace {

constexpr double kTol = 1e-12;
constexpr double kFdTol = 1e-7;

Mat3 random_matrix(std::mt19937& rng, double noise) {
    std::uniform_real_distribution<double> u(-noise, noise);
    Mat3 M = Mat3::Identity();
    for (int i = 0; i < 9; ++i) M.data()[i] += u(rng);
    return test::random_rotation(rng) * M;
}

TEST(PolarDecomposition, ReconstructsWithProperRotationAndSymmetricStretch) {
    std::mt19937 rng{0};
    for (int trial = 0; trial < 50; ++trial) {
        const Mat3 F = random_matrix(rng, 0.4);
        const PolarDecomposition p = polar_decomposition(F);
        EXPECT_LT((p.rotation * p.stretch - F).norm(), kTol);
        EXPECT_LT((p.rotation.transpose() * p.rotation - Mat3::Identity()).norm(), kTol);
        EXPECT_NEAR(p.rotation.determinant(), 1.0, kTol);
        EXPECT_LT((p.stretch - p.stretch.transpose()).norm(), kTol);
    }
}

TEST(PolarDecomposition, InvertedMatrixStillGivesARotation) {
    Mat3 F = Mat3::Identity();
    F(2, 2) = -0.5;  // reflected element
    const PolarDecomposition p = polar_decomposition(F);
    EXPECT_NEAR(p.rotation.determinant(), 1.0, kTol);
    EXPECT_LT((p.rotation * p.stretch - F).norm(), kTol);
    EXPECT_LT(p.stretch.determinant(), 0.0);
}

TEST(PolarDecomposition, RotationDerivativeMatchesFiniteDifferences) {
    std::mt19937 rng{1};
    constexpr double h = 1e-6;
    for (int trial = 0; trial < 20; ++trial) {
        const Mat3 F = random_matrix(rng, 0.3);
        const PolarDecomposition p = polar_decomposition(F);
        Mat3 dF;
        for (int i = 0; i < 9; ++i) dF.data()[i] = std::uniform_real_distribution<double>(-1, 1)(rng);
        const Mat3 fd = (polar_decomposition(F + h * dF).rotation -
                         polar_decomposition(F - h * dF).rotation) / (2 * h);
        EXPECT_LT((polar_rotation_derivative(p, dF) - fd).norm(), kFdTol * (1.0 + fd.norm()));
    }
}

TEST(PolarDecomposition, NearIdentityKeepsTheDigitsOfTinyStrains) {
    Mat3 H;
    H << 3e-10, 1e-10, 0.0, 1e-10, -2e-10, 5e-11, 0.0, 5e-11, 1e-10;  // symmetric: R = I, S - I = H
    const PolarDecomposition p = polar_decomposition_near_identity(H);
    EXPECT_LT((p.strain - H).norm(), 1e-12 * H.norm());
    EXPECT_LT((p.rotation - Mat3::Identity()).norm(), 1e-20);
    // The SVD of I + H cannot do this: its S - I is only good to ~1e-16 absolute.
    const PolarDecomposition svd = polar_decomposition(Mat3::Identity() + H);
    EXPECT_GT((svd.strain - H).norm(), 1e-12 * H.norm());
}

TEST(PolarDecomposition, NearIdentityAgreesWithSvdForLargeMotions) {
    std::mt19937 rng{3};
    for (int trial = 0; trial < 20; ++trial) {
        const Mat3 F = random_matrix(rng, 0.3);
        const PolarDecomposition a = polar_decomposition(F);
        const PolarDecomposition b = polar_decomposition_near_identity(F - Mat3::Identity());
        EXPECT_LT((a.rotation - b.rotation).norm(), 1e-12);
        EXPECT_LT((a.stretch - b.stretch).norm(), 1e-12);
    }
    Mat3 inverted = Mat3::Identity();
    inverted(0, 0) = -0.3;
    EXPECT_NEAR(polar_decomposition_near_identity(inverted - Mat3::Identity()).rotation.determinant(), 1.0, kTol);
}

TEST(PolarDecomposition, AxialInvertsCrossMatrix) {
    const Vec3 w(0.3, -1.2, 2.5);
    EXPECT_LT((axial(cross_matrix(w)) - w).norm(), kTol);
    EXPECT_LT((cross_matrix(w) * Vec3(1, 2, 3) - w.cross(Vec3(1, 2, 3))).norm(), kTol);
}

}  // namespace
}  // namespace polar_decomposition_test
}  // namespace bcid::linalg

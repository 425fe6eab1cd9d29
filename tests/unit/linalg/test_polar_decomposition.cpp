#include <bcid/linalg/polar_decomposition.hpp>
#include <bcid/linalg/avx_lanes.inl>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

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

// The same doubles to the last bit; a NaN matches any NaN (the SVD of a matrix with a NaN, which
// both take, gives NaNs whose payloads are not part of its result).
bool same_bits(const Mat3& a, const Mat3& b) {
    for (int e = 0; e < 9; ++e) {
        const double x = a.data()[e], y = b.data()[e];
        if (std::isnan(x) && std::isnan(y)) continue;
        if (std::memcmp(&x, &y, sizeof(double)) != 0) return false;
    }
    return true;
}

// Gradients of every kind an element meets: rotations of small to large strains (1e-9 to 0.5),
// pure strains, zero, inverted and flat elements, NaN, in counts that leave remainders of the
// groups of four.
std::vector<Mat3> gradients(std::mt19937& rng, int count) {
    std::vector<Mat3> out;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < count; ++i) {
        const double noise = std::pow(10.0, -9.0 + 8.7 * unit(rng));
        const int kind = i % 23;
        Mat3 F = kind == 5 ? Mat3::Identity() + (random_matrix(rng, noise) - Mat3::Identity()) : random_matrix(rng, noise);
        if (kind == 7) F = Mat3::Identity();
        if (kind == 11) F.col(2) *= -1.0;                                        // inverted
        if (kind == 13) F.col(1) = F.col(0);                                     // flat
        if (kind == 17) F(1, 2) = std::numeric_limits<double>::quiet_NaN();      // not finite
        if (kind == 19) F = 3.0 * test::random_rotation(rng);                    // far from a rotation
        out.push_back(F - Mat3::Identity());
    }
    return out;
}

TEST(PolarDecomposition, BatchGivesTheScalarFunctionsDoublesBitForBit) {
    // polar_decompositions_near_identity runs four gradients' iterations side by side (AVX);
    // each must give the scalar function's rotation, strain and stretch to the last bit, since the
    // element loop uses the batch and the scalar function is the reference everywhere else.
    std::mt19937 rng{7};
    for (const int count : {100003, 1, 2, 3, 5}) {
        const std::vector<Mat3> H = gradients(rng, count);
        std::vector<PolarDecomposition> batch(H.size());
        polar_decompositions_near_identity(H.data(), batch.data(), static_cast<Index>(H.size()));
        Index differing = 0;
        for (size_t i = 0; i < H.size(); ++i) {
            const PolarDecomposition scalar = polar_decomposition_near_identity(H[i]);
            const bool same = same_bits(scalar.rotation, batch[i].rotation) && same_bits(scalar.strain, batch[i].strain) &&
                              same_bits(scalar.stretch, batch[i].stretch);
            if (!same && differing++ < 3) ADD_FAILURE() << "gradient " << i << " of " << count << ":\n" << H[i];
        }
        EXPECT_EQ(differing, 0) << count << " gradients";
    }
}

#if BCID_AVX_LANES
// The lane helpers on four matrices; squared norms in sq, inverses in inv (lane l: matrix l).
__attribute__((target("avx"))) void lane_helpers(const Mat3 (&M)[4], double (&sq)[4], Mat3 (&inv)[4]) {
    avx::Lanes A[3][3], I[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) A[i][j] = _mm256_setr_pd(M[0](i, j), M[1](i, j), M[2](i, j), M[3](i, j));
    _mm256_storeu_pd(sq, avx::squared_norm(A));
    avx::inverse(A, I);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double lanes[4];
            _mm256_storeu_pd(lanes, I[i][j]);
            for (int l = 0; l < 4; ++l) inv[l](i, j) = lanes[l];
        }
}

TEST(AvxLanes, SquaredNormAndInverseAreEigensBitForBit) {
    // The batched kernels' norms only decide convergence and fallbacks, which a wrong order
    // rarely flips: the helpers are held to Eigen's own results directly.
    if (!avx::cpu_has_avx()) GTEST_SKIP() << "no AVX on this CPU";
    std::mt19937 rng{5};
    std::normal_distribution<double> n(0.0, 1.0);
    Index differing = 0;
    for (int group = 0; group < 20000; ++group) {
        Mat3 M[4], inv[4];
        double sq[4];
        for (Mat3& m : M)
            for (int e = 0; e < 9; ++e) m.data()[e] = n(rng) * std::exp(3.0 * n(rng));
        lane_helpers(M, sq, inv);
        for (int l = 0; l < 4; ++l) {
            const double eigen_sq = M[l].squaredNorm();
            differing += std::memcmp(&sq[l], &eigen_sq, sizeof(double)) != 0;
            differing += !same_bits(inv[l], Mat3(M[l].inverse()));
        }
    }
    EXPECT_EQ(differing, 0);
}
#endif

TEST(PolarDecomposition, NonFiniteMatrixGivesNaNThroughout) {
    // Eigen's SVD of a matrix with a NaN left finite numbers (a zero rotation, a strain of -I),
    // which made finite forces from a NaN gradient.
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        Mat3 H = 0.1 * Mat3::Identity();
        H(1, 2) = bad;
        for (const PolarDecomposition& p : {polar_decomposition(Mat3::Identity() + H), polar_decomposition_near_identity(H)})
            for (const Mat3* m : {&p.rotation, &p.strain, &p.stretch}) EXPECT_TRUE(m->array().isNaN().all()) << *m;
    }
}

TEST(PolarDecomposition, BatchOfRotatedSmallStrainsIsAccurate) {
    // Independent of the bit comparison: the batch's R is a rotation and R S reproduces F.
    std::mt19937 rng{3};
    std::vector<Mat3> H;
    for (int i = 0; i < 101; ++i) H.push_back(random_matrix(rng, 0.2) - Mat3::Identity());
    std::vector<PolarDecomposition> p(H.size());
    polar_decompositions_near_identity(H.data(), p.data(), static_cast<Index>(H.size()));
    for (size_t i = 0; i < H.size(); ++i) {
        EXPECT_LT((p[i].rotation * p[i].stretch - (Mat3::Identity() + H[i])).norm(), kTol);
        EXPECT_LT((p[i].rotation.transpose() * p[i].rotation - Mat3::Identity()).norm(), kTol);
        EXPECT_LT((p[i].stretch - p[i].stretch.transpose()).norm(), kTol);
    }
}

}  // namespace
}  // namespace polar_decomposition_test
}  // namespace bcid::linalg

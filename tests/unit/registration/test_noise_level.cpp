// The noise level of a target (the regularised identification's sigma when none is given):
// Gaussian noise put on known surfaces is found back; a coarse curved surface is not taken for
// noise when the estimate is against its noise-free counterpart (the registration's binding
// carried to the FE surface at rest), as it is by the plain estimate.
#include <bcid/registration/regularised.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace bcid::registration {
namespace {

constexpr double kRadius = 0.03;  // m

// `n` points spread evenly over a sphere (a Fibonacci lattice) and their outward normals.
std::pair<MatX3, MatX3> sphere(Index n) {
    MatX3 points(n, 3), normals(n, 3);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (Index i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
        const double r = std::sqrt(1.0 - z * z), phi = golden * static_cast<double>(i);
        normals.row(i) = Vec3(r * std::cos(phi), r * std::sin(phi), z).transpose();
        points.row(i) = kRadius * normals.row(i);
    }
    return {points, normals};
}

// A smooth deformation of the sphere: stretched, bent and moved (several millimetres), with the
// normals it carries (the inverse transpose of its gradient).
std::pair<MatX3, MatX3> deformed(const MatX3& X, const MatX3& N) {
    MatX3 x(X.rows(), 3), n(X.rows(), 3);
    for (Index i = 0; i < X.rows(); ++i) {
        const Vec3 p = X.row(i).transpose();
        const double bend = 4.0;  // 1/m
        x.row(i) = Vec3(1.1 * p.x() + 0.002, 0.95 * p.y() + bend * p.x() * p.x(), p.z() - 0.004).transpose();
        Mat3 F;
        F << 1.1, 0.0, 0.0, 2.0 * bend * p.x(), 0.95, 0.0, 0.0, 0.0, 1.0;
        n.row(i) = (F.inverse().transpose() * Vec3(N.row(i).transpose())).normalized().transpose();
    }
    return {x, n};
}

MatX3 with_normal_noise(const MatX3& x, const MatX3& n, double sigma, unsigned seed) {
    std::mt19937 rng{seed};
    std::normal_distribution<double> noise(0.0, sigma);
    MatX3 out = x;
    for (Index i = 0; i < x.rows(); ++i) out.row(i) += noise(rng) * n.row(i);
    return out;
}

TEST(NoiseLevel, DenseSphereNoiseIsFoundBack) {
    const auto [X, N] = sphere(20000);
    for (const double sigma : {1e-5, 5e-5}) {
        const double estimate = estimate_noise_level(with_normal_noise(X, N, sigma, 1), N);
        EXPECT_NEAR(estimate / sigma, 1.0, 0.15) << sigma;
    }
}

TEST(NoiseLevel, CoarseSurfaceIsNotNoiseAgainstItsReference) {
    // 300 points on a 3 cm sphere: 20 neighbours span a cap of about 15 degrees, where the
    // sphere is no quadric over its tangent plane to tens of micrometres.
    const auto [X, N] = sphere(300);
    const auto [x, n] = deformed(X, N);
    const double plain = estimate_noise_level(x, n);
    const double referenced = estimate_noise_level(x, n, X, N);
    EXPECT_GT(plain, 3e-5);              // the plain estimate takes the curvature for noise (58 um)
    EXPECT_LT(referenced, 0.1 * plain);  // against the reference it is nearly gone (2.8 um)
    // Noise put on the coarse target is found back against the reference, and not by the plain
    // estimate, which adds the curvature to it.
    const double sigma = 1e-5;
    const MatX3 noisy = with_normal_noise(x, n, sigma, 2);
    EXPECT_NEAR(estimate_noise_level(noisy, n, X, N) / sigma, 1.0, 0.25);
    EXPECT_GT(estimate_noise_level(noisy, n) / sigma, 3.0);
}

TEST(NoiseLevel, PointsWithoutCounterpartTakeNoPart) {
    const auto [X, N] = sphere(2000);
    const auto [x, n] = deformed(X, N);
    const double sigma = 2e-5;
    const MatX3 noisy = with_normal_noise(x, n, sigma, 3);
    MatX3 reference = X, reference_normals = N;
    for (Index i = 0; i < X.rows(); i += 7) {
        reference.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
        reference_normals.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    const double estimate = estimate_noise_level(noisy, n, reference, reference_normals);
    ASSERT_TRUE(std::isfinite(estimate));
    EXPECT_NEAR(estimate / sigma, 1.0, 0.2);
}

TEST(NoiseLevel, ReferenceOfAnotherSizeIsAnError) {
    const auto [X, N] = sphere(100);
    EXPECT_THROW(estimate_noise_level(X, N, X.topRows(50), N.topRows(50)), Error);
}

}  // namespace
}  // namespace bcid::registration

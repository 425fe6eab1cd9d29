#include <bcid/constraints/gauss_seidel.hpp>

#include <gtest/gtest.h>

#include <random>

namespace bcid::constraints {
namespace {

constexpr double kTol = 1e-12;

TEST(GaussSeidel, SingleBilateralRowGivesTheExactMultiplier) {
    MatX W(1, 1);
    W << 0.25;
    const VecX b = (VecX(1) << -0.5).finished();
    const auto r = projected_gauss_seidel(W, b, {ConstraintKind::Bilateral}, {}, {});
    EXPECT_TRUE(r.report.converged);
    EXPECT_NEAR(r.lambda[0], 2.0, kTol);
}

TEST(GaussSeidel, UnilateralRowsActivateOnlyWhenViolated) {
    MatX W = MatX::Identity(2, 2);
    W(0, 1) = W(1, 0) = 0.2;
    // Row 0 is violated (b < 0) and must push; row 1 is separated and must stay at zero.
    const VecX b = (VecX(2) << -1.0, 0.5).finished();
    const auto r = projected_gauss_seidel(W, b, {ConstraintKind::Unilateral, ConstraintKind::Unilateral}, {}, {});
    EXPECT_TRUE(r.report.converged);
    EXPECT_NEAR(r.lambda[0], 1.0, kTol);
    EXPECT_EQ(r.lambda[1], 0.0);
    const VecX gap = W * r.lambda + b;
    EXPECT_NEAR(gap[0], 0.0, kTol);
    EXPECT_GT(gap[1], 0.0);
}

TEST(GaussSeidel, MixedRowsOnARandomSpdSystemMeetComplementarity) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    const Index m = 60;
    MatX A(m, m);
    for (Index i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
    const MatX W = A * A.transpose() / m + 0.1 * MatX::Identity(m, m);
    VecX b(m);
    std::vector<ConstraintKind> kinds;
    for (Index i = 0; i < m; ++i) {
        b[i] = n(rng);
        kinds.push_back(i % 3 == 0 ? ConstraintKind::Bilateral : ConstraintKind::Unilateral);
    }
    GaussSeidelOptions opt;
    opt.violation_tolerance = 1e-10;
    opt.relative_tolerance = 0.0;
    const auto r = projected_gauss_seidel(W, b, kinds, {}, opt);
    ASSERT_TRUE(r.report.converged);
    EXPECT_LE(complementarity_violation(W, b, r.lambda, kinds, {}), 1e-10);
    const VecX gap = W * r.lambda + b;
    for (Index i = 0; i < m; ++i)
        if (kinds[static_cast<size_t>(i)] == ConstraintKind::Unilateral) {
            EXPECT_GE(r.lambda[i], 0.0);
            EXPECT_GE(gap[i], -1e-10);
            EXPECT_LE(std::abs(gap[i] * r.lambda[i]), 1e-9);
        }
}

TEST(GaussSeidel, CompliantRowSolvesTheRegularisedEquation) {
    MatX W(1, 1);
    W << 1.0;
    const VecX b = (VecX(1) << -3.0).finished();
    const VecX c = (VecX(1) << 0.5).finished();
    const auto r = projected_gauss_seidel(W, b, {ConstraintKind::Bilateral}, c, {});
    EXPECT_NEAR(r.lambda[0], 2.0, kTol);  // (1 + 0.5) lambda = 3
}

TEST(GaussSeidel, ReportsNonConvergenceWithinTheCap) {
    MatX W = MatX::Ones(2, 2);  // singular: rows conflict
    W(0, 0) = W(1, 1) = 1.0;
    const VecX b = (VecX(2) << -1.0, 1.0).finished();
    GaussSeidelOptions opt;
    opt.max_iterations = 50;
    opt.relative_tolerance = 0.0;
    const auto r = projected_gauss_seidel(W, b, {ConstraintKind::Bilateral, ConstraintKind::Bilateral}, {}, opt);
    EXPECT_FALSE(r.report.converged);
    EXPECT_EQ(r.report.iterations, 50);
}

}  // namespace
}  // namespace bcid::constraints

#include <bcid/constraints/gauss_seidel.hpp>

#include <gtest/gtest.h>

#include <iostream>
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

// Two released augmented rows update as lambda = rho w, that is Gauss-Seidel on I - rho W,
// which is indefinite when rho exceeds 1 / eig_max(W) = 1 / 1.5: the multipliers grow without
// bound. That is not convergence (std::max passes over a NaN, which once read as violation 0).
TEST(GaussSeidel, ADivergingIterationIsNotReportedConverged) {
    MatX W(2, 2);
    W << 1.0, 0.5, 0.5, 1.0;
    const VecX b = (VecX(2) << 1.0, 1.0).finished();
    const auto r = projected_gauss_seidel(W, b, {ConstraintKind::Unilateral, ConstraintKind::Unilateral}, {},
                                          GaussSeidelOptions{}, VecX(), VecX::Constant(2, 0.9));
    EXPECT_FALSE(r.report.converged);
    EXPECT_FALSE(r.lambda.allFinite());
    EXPECT_LT(r.report.iterations, GaussSeidelOptions{}.max_iterations);  // it stops where it diverged
}

// One contact (normal row 0, friction rows 1 and 2) with W = I: lambda_n = -b_0, and the sticking
// tangential force -b_t if it lies in the Coulomb disk, else mu lambda_n along it (slipping, the
// tangential residual then points against the force).
TEST(GaussSeidel, FrictionSticksInsideTheDiskAndSlipsOnItsRim) {
    const MatX W = MatX::Identity(3, 3);
    const VecX b = (VecX(3) << -1.0, 0.3, -0.4).finished();  // |b_t| = 0.5
    const std::vector<ConstraintKind> kinds{ConstraintKind::Unilateral, ConstraintKind::Friction,
                                            ConstraintKind::Friction};
    const std::vector<Index> normal{-1, 0, 0};
    for (const double mu : {0.6, 0.2}) {
        const VecX friction = (VecX(3) << 0.0, mu, mu).finished();
        const auto r = projected_gauss_seidel(W, b, kinds, {}, {}, {}, {}, normal, friction);
        ASSERT_TRUE(r.report.converged) << "mu " << mu;
        EXPECT_NEAR(r.lambda[0], 1.0, kTol);
        const Vec3 expected = mu > 0.5 ? Vec3(1.0, -0.3, 0.4) : Vec3(1.0, -0.3 * 0.4, 0.4 * 0.4);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.lambda[k], expected[k], kTol) << "mu " << mu << " row " << k;
        const VecX w = W * r.lambda + b;
        EXPECT_NEAR(w[0], 0.0, kTol);
        if (mu > 0.5) {
            EXPECT_NEAR(w.tail(2).norm(), 0.0, kTol);  // sticks
        } else {
            EXPECT_NEAR(r.lambda.tail(2).norm(), mu * r.lambda[0], kTol);  // on the rim
            EXPECT_LT(w.tail(2).dot(r.lambda.tail(2)), 0.0);              // slips against the force
            EXPECT_LE(friction_violation(r.lambda.tail(2), mu * r.lambda[0], w.tail(2)), kTol);
        }
    }
}

// The Coulomb residual: sticking contacts must not move, slipping ones move against their force,
// and an open contact with rounding-level forces is unloaded (the stagnation this once caused).
TEST(GaussSeidel, FrictionViolationOfStickingSlippingAndOpenContacts) {
    const VecX still = (VecX(2) << 0.0, 0.0).finished(), moved = (VecX(2) << 3e-6, -4e-6).finished();
    EXPECT_EQ(friction_violation((VecX(2) << 0.1, 0.0).finished(), 0.5, still), 0.0);  // sticks
    EXPECT_NEAR(friction_violation((VecX(2) << 0.1, 0.0).finished(), 0.5, moved), 4e-6, 1e-18);
    // On the rim, slipping exactly against the force: fine; along it: its slip is the residual.
    EXPECT_NEAR(friction_violation((VecX(2) << -0.3, 0.4).finished(), 0.5, moved), 0.0, 1e-18);
    EXPECT_NEAR(friction_violation((VecX(2) << 0.3, -0.4).finished(), 0.5, moved), 5e-6, 1e-18);
    // Open contact: zero bound, a 1e-16 N tangential force left by rounding.
    const VecX rounding = (VecX(2) << 1e-16, -2e-16).finished();
    EXPECT_GT(friction_violation(rounding, 0.0, moved), 0.0);          // without a force scale
    EXPECT_EQ(friction_violation(rounding, 0.0, moved, 1e-12), 0.0);   // unloaded at 1e-12 N
}

// Several coupled contacts, some separated: every group ends in its disk, sticking or slipping
// against its force, and the normal rows meet complementarity.
TEST(GaussSeidel, CoupledFrictionalContactsMeetCoulombAndComplementarity) {
    std::mt19937 rng{3};
    std::normal_distribution<double> n(0.0, 1.0);
    const Index contacts = 12, m = 3 * contacts;
    MatX A(m, m);
    for (Index i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
    const MatX W = A * A.transpose() / m + 0.5 * MatX::Identity(m, m);
    VecX b(m), friction = VecX::Zero(m);
    std::vector<ConstraintKind> kinds;
    std::vector<Index> normal;
    for (Index c = 0; c < contacts; ++c) {
        kinds.insert(kinds.end(), {ConstraintKind::Unilateral, ConstraintKind::Friction, ConstraintKind::Friction});
        normal.insert(normal.end(), {-1, 3 * c, 3 * c});
        b[3 * c] = c % 4 == 3 ? 0.5 : -1.0;  // every fourth contact is open
        b[3 * c + 1] = 0.5 * n(rng);
        b[3 * c + 2] = 0.5 * n(rng);
        friction[3 * c + 1] = friction[3 * c + 2] = 0.3;
    }
    GaussSeidelOptions opt;
    opt.violation_tolerance = 1e-10;
    opt.relative_tolerance = 1e-10;
    const auto r = projected_gauss_seidel(W, b, kinds, {}, opt, {}, {}, normal, friction);
    ASSERT_TRUE(r.report.converged) << r.report.iterations << " sweeps, violation " << r.report.violation;
    const VecX w = W * r.lambda + b;
    Index sticking = 0, slipping = 0;
    for (Index c = 0; c < contacts; ++c) {
        const double ln = r.lambda[3 * c];
        EXPECT_GE(ln, 0.0);
        EXPECT_GE(w[3 * c], -1e-10);
        EXPECT_LE(std::abs(ln * w[3 * c]), 1e-9);
        const VecX lt = r.lambda.segment(3 * c + 1, 2);
        EXPECT_LE(lt.norm(), 0.3 * ln + 1e-12) << "contact " << c;
        EXPECT_LE(friction_violation(lt, 0.3 * ln, w.segment(3 * c + 1, 2)), 1e-9) << "contact " << c;
        if (ln > 0.0) ++(lt.norm() < 0.3 * ln * (1 - 1e-9) ? sticking : slipping);
    }
    EXPECT_GT(sticking + slipping, 0);
    // The frictionless active-set polish stays out of it (its equations ignore friction): the
    // same solution whenever it would have run.
    opt.polish_after = 2;
    const auto early = projected_gauss_seidel(W, b, kinds, {}, opt, {}, {}, normal, friction);
    ASSERT_TRUE(early.report.converged);
    EXPECT_LT((early.lambda - r.lambda).cwiseAbs().maxCoeff(), 1e-8);
    // Open contacts whose tangential multipliers are zero but for rounding are unloaded, not
    // slipping: they must not hold the sweeps back.
    for (Index c = 0; c < contacts; ++c)
        if (r.lambda[3 * c] == 0.0) {
            EXPECT_LE(r.lambda.segment(3 * c + 1, 2).norm(), 1e-12);
        }
    std::cout << "coupled contacts: " << sticking << " sticking, " << slipping << " slipping, "
              << r.report.iterations << " sweeps\n";
}

}  // namespace
}  // namespace bcid::constraints

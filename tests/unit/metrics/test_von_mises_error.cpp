// Tests of von_mises_error: zero for identical fields, a known perturbation, zero-stress nodes.
#include <bcid/metrics/von_mises_error.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace bcid::metrics {
namespace von_mises_error_test {
namespace {

constexpr double kTolerance = 1e-12;

VecX random_stress(Index n) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(10.0, 1000.0);  // Pa
    VecX s(n);
    for (Index i = 0; i < n; ++i) s[i] = u(rng);
    return s;
}

TEST(VonMisesError, IdenticalFieldsGiveZero) {
    const VecX s = random_stress(50);
    const VonMisesError e = von_mises_error(s, s);
    EXPECT_EQ(e.summary.n, 50);
    EXPECT_EQ(e.summary.max, 0.0);
    EXPECT_EQ(e.summary.mean, 0.0);
    EXPECT_EQ(e.summary.outliers, 0);
    EXPECT_EQ(e.zero_truth_nodes, 0);
}

TEST(VonMisesError, TenPercentTooHighIsTenPercentEverywhere) {
    const VecX s = random_stress(40);
    const VonMisesError e = von_mises_error(s, 1.1 * s);
    EXPECT_NEAR(e.summary.min, 0.1, kTolerance);
    EXPECT_NEAR(e.summary.max, 0.1, kTolerance);
    EXPECT_NEAR(e.summary.median, 0.1, kTolerance);
    EXPECT_NEAR((e.relative.array() - 0.1).abs().maxCoeff(), 0.0, kTolerance);
    // Too low by the same amount gives the same magnitude.
    EXPECT_NEAR(von_mises_error(s, 0.9 * s).summary.mean, 0.1, kTolerance);
}

TEST(VonMisesError, HandComputedSample) {
    // e = |r - t| / t = 0.5, 0, 1, 0.25, 3 -> sorted 0 0.25 0.5 1 3: q1 0.25, median 0.5, q3 1,
    // threshold 1 + 1.5 * 0.75 = 2.125, one outlier (3).
    VecX t(5), r(5);
    t << 2, 4, 1, 8, 1;
    r << 3, 4, 2, 6, 4;
    const VonMisesError e = von_mises_error(t, r);
    EXPECT_NEAR(e.relative[0], 0.5, kTolerance);
    EXPECT_NEAR(e.relative[3], 0.25, kTolerance);
    EXPECT_NEAR(e.summary.q1, 0.25, kTolerance);
    EXPECT_NEAR(e.summary.median, 0.5, kTolerance);
    EXPECT_NEAR(e.summary.q3, 1.0, kTolerance);
    EXPECT_NEAR(e.summary.outlier_threshold, 2.125, kTolerance);
    EXPECT_EQ(e.summary.outliers, 1);
    EXPECT_NEAR(e.summary.mean, 4.75 / 5.0, kTolerance);
}

TEST(VonMisesError, ZeroTruthNodesAreCountedApart) {
    VecX t(4), r(4);
    t << 0, 2, 0, 4;
    r << 5, 3, 0, 4;
    const VonMisesError e = von_mises_error(t, r);
    EXPECT_EQ(e.zero_truth_nodes, 2);
    EXPECT_EQ(e.summary.n, 2);
    EXPECT_TRUE(std::isnan(e.relative[0]));
    EXPECT_TRUE(std::isnan(e.relative[2]));
    EXPECT_NEAR(e.relative[1], 0.5, kTolerance);
    EXPECT_NEAR(e.summary.max, 0.5, kTolerance);
}

// Rounding-level truth stress (a node whose elements are all held) is zero too.
TEST(VonMisesError, RoundingLevelTruthStressCountsAsZero) {
    VecX t(4), r(4);
    t << 2.3e-18, 100, 1e-6, 50;
    r << 1.0, 110, 2e-6, 50;
    const VonMisesError e = von_mises_error(t, r);
    EXPECT_EQ(e.zero_truth_nodes, 1);
    EXPECT_TRUE(std::isnan(e.relative[0]));
    EXPECT_NEAR(e.relative[2], 1.0, kTolerance);  // 1e-8 of the largest: a real stress
    EXPECT_NEAR(e.summary.max, 1.0, kTolerance);
    EXPECT_NEAR(e.summary.mean, (0.1 + 1.0 + 0.0) / 3.0, kTolerance);
}

TEST(VonMisesError, ZeroStressEverywhereThrows) {
    try {
        von_mises_error(VecX::Zero(7), VecX::Ones(7));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("zero at every node"), std::string::npos) << e.what();
    }
}

TEST(VonMisesError, BadInputThrows) {
    EXPECT_THROW(von_mises_error(VecX::Ones(3), VecX::Ones(4)), Error);
    VecX bad = VecX::Ones(3);
    bad[1] = -1.0;
    EXPECT_THROW(von_mises_error(VecX::Ones(3), bad), Error);
    bad[1] = std::nan("");
    EXPECT_THROW(von_mises_error(bad, VecX::Ones(3)), Error);
}

}  // namespace
}  // namespace von_mises_error_test
}  // namespace bcid::metrics

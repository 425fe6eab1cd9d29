// Tests of force_localisation: the significance threshold and precision, recall and F1 by hand.
#include <bcid/metrics/force_localisation.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace force_localisation_test {
namespace {

constexpr double kTolerance = 1e-12;

// Nodes on the x axis, `spacing` (m) apart.
MatX3 line_of_nodes(Index n, double spacing = 0.001) {
    MatX3 x = MatX3::Zero(n, 3);
    for (Index i = 0; i < n; ++i) x(i, 0) = spacing * static_cast<double>(i);
    return x;
}

TEST(ForceLocalisation, ThresholdIsAFractionOfTheLargestForce) {
    MatX3 f = MatX3::Zero(5, 3);
    f(1, 1) = 1.0;    // the largest: threshold 0.05 N
    f(2, 0) = 0.04;   // below
    f(3, 2) = -0.05;  // on the threshold: significant
    f(4, 0) = 0.3;
    f(4, 1) = 0.4;  // 0.5 N
    EXPECT_EQ(significant_nodes(f, 0.05), (std::vector<Index>{1, 3, 4}));
    EXPECT_EQ(significant_nodes(f, 0.0), (std::vector<Index>{1, 2, 3, 4}));  // every loaded node
    EXPECT_EQ(significant_nodes(f, 1.0), (std::vector<Index>{1}));
    EXPECT_TRUE(significant_nodes(MatX3::Zero(4, 3), 0.05).empty());
    EXPECT_THROW(significant_nodes(f, 1.5), Error);
    EXPECT_THROW(significant_nodes(f, -0.1), Error);
}

TEST(ForceLocalisation, HandComputedScores) {
    const MatX3 x = line_of_nodes(8, 1.0);  // 1 m apart: distances are exact integers
    const std::vector<Index> truth{0, 1, 2}, identified{2, 3, 6};
    // Within 1 m (a node exactly at the distance counts): identified 2 (itself) and 3 (next to
    // 2) are found, 6 is not; true 1 and 2 are recalled (2 is 1 m from 1), 0 is not (2 m from 2).
    LocalisationScores s = localisation_scores(x, truth, identified, 1.0);
    EXPECT_EQ(s.matched, 2);
    EXPECT_EQ(s.recalled, 2);
    EXPECT_NEAR(s.precision, 2.0 / 3.0, kTolerance);
    EXPECT_NEAR(s.recall, 2.0 / 3.0, kTolerance);
    EXPECT_NEAR(s.f1, 2.0 / 3.0, kTolerance);
    // Exact matching: only node 2 is common.
    s = localisation_scores(x, truth, identified, 0.0);
    EXPECT_NEAR(s.precision, 1.0 / 3.0, kTolerance);
    EXPECT_NEAR(s.recall, 1.0 / 3.0, kTolerance);
    // Precision and recall differ: F1 is their harmonic mean.
    s = localisation_scores(x, {0, 1, 2, 3}, {1}, 0.0);
    EXPECT_NEAR(s.precision, 1.0, kTolerance);
    EXPECT_NEAR(s.recall, 0.25, kTolerance);
    EXPECT_NEAR(s.f1, 0.4, kTolerance);
}

TEST(ForceLocalisation, IdenticalSetsScoreOneAndDisjointFarSetsZero) {
    const MatX3 x = line_of_nodes(10);
    const LocalisationScores same = localisation_scores(x, {1, 4, 7}, {1, 4, 7}, 0.0);
    EXPECT_EQ(same.precision, 1.0);
    EXPECT_EQ(same.recall, 1.0);
    EXPECT_EQ(same.f1, 1.0);
    const LocalisationScores far = localisation_scores(x, {0, 1}, {8, 9}, 0.002);
    EXPECT_EQ(far.precision, 0.0);
    EXPECT_EQ(far.recall, 0.0);
    EXPECT_EQ(far.f1, 0.0);
}

TEST(ForceLocalisation, EmptySets) {
    const MatX3 x = line_of_nodes(3);
    // Nothing identified: precision undefined, recall and F1 zero.
    LocalisationScores s = localisation_scores(x, {0}, {}, 0.002);
    EXPECT_TRUE(std::isnan(s.precision));
    EXPECT_EQ(s.recall, 0.0);
    EXPECT_EQ(s.f1, 0.0);
    // Nothing to find: recall undefined; with something identified precision is zero.
    s = localisation_scores(x, {}, {1}, 0.002);
    EXPECT_EQ(s.precision, 0.0);
    EXPECT_TRUE(std::isnan(s.recall));
    EXPECT_EQ(s.f1, 0.0);
    s = localisation_scores(x, {}, {}, 0.002);
    EXPECT_TRUE(std::isnan(s.precision));
    EXPECT_TRUE(std::isnan(s.recall));
    EXPECT_TRUE(std::isnan(s.f1));
    EXPECT_THROW(localisation_scores(x, {0}, {5}, 0.002), Error);
    EXPECT_THROW(localisation_scores(x, {0}, {1}, -1.0), Error);
}

}  // namespace
}  // namespace force_localisation_test
}  // namespace bcid::metrics

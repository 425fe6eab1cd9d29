// Tests of statistics: quantiles against numpy.quantile, box-plot summary of hand-made samples.
#include <bcid/metrics/statistics.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace bcid::metrics {
namespace statistics_test {
namespace {

constexpr double kTolerance = 1e-12;

TEST(Statistics, QuantilesMatchNumpyLinear) {
    // numpy.quantile(x, p) with the default method "linear".
    const std::vector<double> seven{1, 2, 3, 4, 7, 10, 100};
    EXPECT_NEAR(quantile_of_sorted(seven, 0.0), 1.0, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(seven, 0.1), 1.6, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(seven, 0.25), 2.5, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(seven, 0.5), 4.0, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(seven, 0.75), 8.5, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(seven, 0.9), 46.0, 1e-10);
    EXPECT_NEAR(quantile_of_sorted(seven, 1.0), 100.0, kTolerance);
    const std::vector<double> four{1, 2, 3, 4};
    EXPECT_NEAR(quantile_of_sorted(four, 0.25), 1.75, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(four, 0.5), 2.5, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(four, 0.75), 3.25, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(four, 0.9), 3.7, kTolerance);
    EXPECT_EQ(quantile_of_sorted({5.0}, 0.3), 5.0);
    // numpy.round(default_rng(0).lognormal(0, 1, 11), 3), sorted.
    std::vector<double> x{1.134, 0.876, 1.897, 1.111, 0.585, 1.436,
                          3.684, 2.578, 0.495, 0.282, 0.536};
    std::sort(x.begin(), x.end());
    EXPECT_NEAR(quantile_of_sorted(x, 0.25), 0.5605, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(x, 0.5), 1.111, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(x, 0.75), 1.6665, kTolerance);
    EXPECT_NEAR(quantile_of_sorted(x, 0.9), 2.578, kTolerance);
}

TEST(Statistics, SummaryOfAHandComputedSample) {
    // Sorted: 1 2 3 4 7 10 100; q1 = 2.5, q3 = 8.5, IQR = 6, fences -6.5 and 17.5.
    const SampleSummary s = summarize({7, 1, 3, 10, 2, 100, 4});
    EXPECT_EQ(s.n, 7);
    EXPECT_NEAR(s.mean, 127.0 / 7.0, kTolerance);
    EXPECT_NEAR(s.median, 4.0, kTolerance);
    EXPECT_NEAR(s.q1, 2.5, kTolerance);
    EXPECT_NEAR(s.q3, 8.5, kTolerance);
    EXPECT_NEAR(s.lower_fence, -6.5, kTolerance);
    EXPECT_NEAR(s.outlier_threshold, 17.5, kTolerance);
    EXPECT_EQ(s.outliers, 1);
    EXPECT_EQ(s.outliers_below, 0);
    EXPECT_EQ(s.min, 1.0);
    EXPECT_EQ(s.max, 100.0);
    EXPECT_EQ(s.whisker_low, 1.0);
    EXPECT_EQ(s.whisker_high, 10.0);
}

TEST(Statistics, OutliersOnBothSidesAndAValueOnTheFenceIsNotOne) {
    // Sorted: -50 0 1 2 3 4 5 6 20; q1 = 1, q3 = 5, IQR = 4, fences -5 and 11.
    SampleSummary s = summarize({0, 1, 2, 3, 4, 5, 6, -50, 20});
    EXPECT_NEAR(s.q1, 1.0, kTolerance);
    EXPECT_NEAR(s.q3, 5.0, kTolerance);
    EXPECT_EQ(s.outliers, 1);
    EXPECT_EQ(s.outliers_below, 1);
    EXPECT_EQ(s.whisker_low, 0.0);
    EXPECT_EQ(s.whisker_high, 6.0);
    // 11 is exactly q3 + 1.5 IQR: not above the threshold, so not an outlier.
    s = summarize({0, 1, 2, 3, 4, 5, 6, -50, 11});
    EXPECT_NEAR(s.outlier_threshold, 11.0, kTolerance);
    EXPECT_EQ(s.outliers, 0);
    EXPECT_EQ(s.whisker_high, 11.0);
}

TEST(Statistics, ConstantSampleHasNoOutliers) {
    const SampleSummary s = summarize(std::vector<double>(10, 0.25));
    EXPECT_EQ(s.q1, 0.25);
    EXPECT_EQ(s.q3, 0.25);
    EXPECT_EQ(s.outlier_threshold, 0.25);
    EXPECT_EQ(s.outliers, 0);
}

TEST(Statistics, OrderDoesNotMatter) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> x(101);
    for (double& v : x) v = u(rng);
    const SampleSummary a = summarize(x);
    std::shuffle(x.begin(), x.end(), rng);
    const SampleSummary b = summarize(x);
    EXPECT_EQ(a.q1, b.q1);
    EXPECT_EQ(a.median, b.median);
    EXPECT_EQ(a.q3, b.q3);
    EXPECT_NEAR(a.mean, b.mean, kTolerance);
}

TEST(Statistics, EmptyOrNonFiniteSampleThrows) {
    EXPECT_THROW(summarize({}), Error);
    try {
        summarize({1.0, std::numeric_limits<double>::quiet_NaN()});
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("value 1"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace statistics_test
}  // namespace bcid::metrics

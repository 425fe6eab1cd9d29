// Tests of axis_ticks: 1-2-5 steps covering the range, labels with the step's decimals.
#include <bcid/metrics/axis_ticks.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace {

constexpr double kTolerance = 1e-12;

TEST(FigureAxisTicks, CoverTheRangeWithRoundSteps) {
    std::vector<double> t = nice_ticks(0.0, 15.2, 8);
    ASSERT_EQ(t.size(), 9u);  // 0, 2, ..., 16
    EXPECT_EQ(t.front(), 0.0);
    EXPECT_NEAR(t.back(), 16.0, kTolerance);
    t = nice_ticks(0.0, 1013.0, 6);
    EXPECT_NEAR(t[1] - t[0], 200.0, kTolerance);
    EXPECT_NEAR(t.back(), 1200.0, kTolerance);
    t = nice_ticks(0.0, 30.0, 6);  // a bound on a tick adds no interval
    EXPECT_NEAR(t.back(), 30.0, kTolerance);
    EXPECT_EQ(t.size(), 7u);
    t = nice_ticks(-0.013, 0.027, 4);
    EXPECT_LE(t.front(), -0.013);
    EXPECT_GE(t.back(), 0.027);
    EXPECT_NEAR(t[1] - t[0], 0.01, kTolerance);
    t = nice_ticks(2.0, 2.0, 5);  // a single value still gets an interval around it
    EXPECT_LE(t.front(), 2.0);
    EXPECT_GE(t.back(), 2.0);
    EXPECT_GE(t.size(), 2u);
}

TEST(FigureAxisTicks, LabelsUseTheDecimalsOfTheStep) {
    EXPECT_EQ(format_tick(0.0, 0.5), "0");
    EXPECT_EQ(format_tick(200.0, 200.0), "200");
    EXPECT_EQ(format_tick(1.5, 0.5), "1.5");
    EXPECT_EQ(format_tick(0.02, 0.01), "0.02");
    EXPECT_EQ(format_tick(0.005, 0.005), "0.005");
    EXPECT_EQ(format_tick(2e-5, 1e-5), "2e-05");
    EXPECT_EQ(format_tick(3e6, 1e6), "3e+06");
}

}  // namespace
}  // namespace bcid::metrics

// Tests of box_plot: a well-formed SVG of the expected size, one mark per outlier, the labels.
#include <bcid/metrics/box_plot.hpp>

#include <bcid/core/error.hpp>

#include "figure_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::metrics {
namespace {

BoxPlotLabels labels() {
    return {.title = "Nodal von Mises stress error",
            .subtitle = "e = |s_r - s_t| / s_t",
            .y_label = "relative error e (%)",
            .category = "nodes",
            .unit = "%"};
}

TEST(FigureBoxPlot, IsAWellFormedSvgOfTheExpectedSize) {
    const std::string svg = box_plot_svg({7, 1, 3, 10, 2, 100, 4}, labels());
    test::expect_svg_of_size(svg, kBoxPlotWidth, kBoxPlotHeight);
    EXPECT_NE(svg.find("relative error e (%)"), std::string::npos);
    EXPECT_NE(svg.find("Nodal von Mises stress error"), std::string::npos);
}

TEST(FigureBoxPlot, MarksEachOutlierOnce) {
    // q1 2.5, q3 8.5, threshold 17.5: one outlier (100); the key has one more circle.
    EXPECT_EQ(test::count(box_plot_svg({7, 1, 3, 10, 2, 100, 4}, labels()), "<circle"), 2);
    // Two above, one below (-50): -50 0 1 2 3 4 5 6 20 30 -> q1 1.25, q3 5.75.
    EXPECT_EQ(test::count(box_plot_svg({0, 1, 2, 3, 4, 5, 6, -50, 20, 30}, labels()), "<circle"),
              4);
    EXPECT_EQ(test::count(box_plot_svg({1, 2, 3, 4}, labels()), "<circle"), 1);
}

TEST(FigureBoxPlot, ListsTheStatistics) {
    const std::string svg = box_plot_svg({7, 1, 3, 10, 2, 100, 4}, labels());
    EXPECT_NE(svg.find(">2.50 %<"), std::string::npos);  // q1
    EXPECT_NE(svg.find(">8.50 %<"), std::string::npos);  // q3
    EXPECT_NE(svg.find(">17.5 %<"), std::string::npos);  // outlier threshold
    EXPECT_NE(svg.find(">4.00 %<"), std::string::npos);  // median
}

TEST(FigureBoxPlot, EmptySampleThrows) {
    EXPECT_THROW(box_plot_svg({}, labels()), Error);
}

}  // namespace
}  // namespace bcid::metrics

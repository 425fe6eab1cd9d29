// The box-and-whisker plot of a sample as SVG (the paper's figures 3c and 4c): box from q1 to
// q3, median, Tukey whiskers, values beyond the fences marked one by one.
#pragma once

#include <string>
#include <vector>

namespace bcid::metrics {

inline constexpr int kBoxPlotWidth = 720;   ///< pixels
inline constexpr int kBoxPlotHeight = 600;  ///< pixels

/// Texts of a box plot.
struct BoxPlotLabels {
    std::string title;
    std::string subtitle;  ///< under the title (what is plotted, n, excluded nodes)
    std::string y_label;   ///< with its unit
    std::string category;  ///< under the box
    std::string unit;      ///< appended to the values listed beside the plot ("%")
};

/// SVG (kBoxPlotWidth x kBoxPlotHeight) of the box plot of `values` (finite, not empty) on a
/// linear axis from 0 (or the minimum if negative) up, with summarize()'s statistics listed
/// beside it; throws bcid::Error for an empty or non-finite sample.
std::string box_plot_svg(const std::vector<double>& values, const BoxPlotLabels& labels);

}  // namespace bcid::metrics

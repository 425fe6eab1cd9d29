// Box plot drawn as SVG markup.
#include <bcid/metrics/box_plot.hpp>

#include <bcid/metrics/axis_ticks.hpp>
#include <bcid/metrics/statistics.hpp>
#include <bcid/metrics/svg_document.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace bcid::metrics {

namespace {

// Plot frame (pixels).
constexpr double kLeft = 100.0, kRight = 380.0, kTop = 90.0, kBottom = 530.0;
constexpr double kBoxCentre = 0.5 * (kLeft + kRight), kBoxHalfWidth = 55.0;
constexpr const char* kBoxFill = "#9ecae1";
constexpr const char* kOutlierColour = "#d62728";

}  // namespace

std::string box_plot_svg(const std::vector<double>& values, const BoxPlotLabels& labels) {
    const SampleSummary s = summarize(values);
    const std::vector<double> ticks = nice_ticks(std::min(0.0, s.min), s.max, 8);
    const double lo = ticks.front(), hi = ticks.back();
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    const auto y = [&](double v) { return kBottom - (v - lo) / (hi - lo) * (kBottom - kTop); };

    SvgDocument svg(kBoxPlotWidth, kBoxPlotHeight);
    svg.text(kBoxPlotWidth / 2.0, 32, labels.title, 20, "middle", R"(font-weight="bold")");
    svg.text(kBoxPlotWidth / 2.0, 58, labels.subtitle, 14, "middle");
    // Axis, ticks and grid.
    for (const double t : ticks) {
        svg.line(kLeft, y(t), kRight, y(t), R"(stroke="#e0e0e0" stroke-width="1")");
        svg.line(kLeft - 6, y(t), kLeft, y(t), R"(stroke="black" stroke-width="1")");
        svg.text(kLeft - 10, y(t) + 5, format_tick(t, step), 13, "end");
    }
    svg.line(kLeft, kTop, kLeft, kBottom, R"(stroke="black" stroke-width="1.5")");
    svg.line(kLeft, kBottom, kRight, kBottom, R"(stroke="black" stroke-width="1.5")");
    svg.text(38, 0.5 * (kTop + kBottom), labels.y_label, 15, "middle", "", -90.0);
    svg.text(kBoxCentre, kBottom + 26, labels.category, 14, "middle");

    // Fence, whiskers, box, median, mean.
    const std::string black = R"(stroke="black" stroke-width="1.5")";
    svg.line(kLeft, y(s.outlier_threshold), kRight, y(s.outlier_threshold),
             R"(stroke="#d62728" stroke-width="1" stroke-dasharray="6,4")");
    svg.text(kLeft + 4, y(s.outlier_threshold) - 18, "outlier threshold", 11, "start",
             R"(fill="#d62728")");
    svg.text(kLeft + 4, y(s.outlier_threshold) - 5, "q3 + 1.5 IQR", 11, "start",
             R"(fill="#d62728")");
    svg.line(kBoxCentre, y(s.q3), kBoxCentre, y(s.whisker_high), black);
    svg.line(kBoxCentre, y(s.q1), kBoxCentre, y(s.whisker_low), black);
    for (const double w : {s.whisker_low, s.whisker_high})
        svg.line(kBoxCentre - 0.5 * kBoxHalfWidth, y(w), kBoxCentre + 0.5 * kBoxHalfWidth, y(w),
                 black);
    svg.rect(kBoxCentre - kBoxHalfWidth, y(s.q3), 2 * kBoxHalfWidth,
             std::max(0.5, y(s.q1) - y(s.q3)),
             fmt::format(R"(fill="{}" stroke="black" stroke-width="1.5")", kBoxFill));
    svg.line(kBoxCentre - kBoxHalfWidth, y(s.median), kBoxCentre + kBoxHalfWidth, y(s.median),
             R"(stroke="#08306b" stroke-width="3")");
    svg.add(fmt::format(R"(<path d="M {:.2f} {:.2f} l 6 6 l -6 6 l -6 -6 z" fill="black"/>)",
                        kBoxCentre, y(s.mean) - 6));
    // Outliers, spread sideways by a fixed low-discrepancy sequence so that they do not stack.
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    int k = 0;
    for (const double v : sorted) {
        if (v >= s.lower_fence && v <= s.outlier_threshold) continue;
        const double jitter = (std::fmod(0.6180339887 * ++k, 1.0) - 0.5) * 1.2 * kBoxHalfWidth;
        svg.add(fmt::format(
            R"(<circle cx="{:.2f}" cy="{:.2f}" r="3.5" fill="none" stroke="{}" stroke-width="1.2"/>)",
            kBoxCentre + jitter, y(v), kOutlierColour));
    }

    // Statistics beside the plot, and the key of the marks.
    const double tx = kRight + 30;
    double ty = kTop + 10;
    svg.text(tx, ty, "Statistics", 15, "start", R"(font-weight="bold")");
    const auto row = [&](const std::string& name, const std::string& value) {
        ty += 22;
        svg.text(tx, ty, name, 13);
        svg.text(kBoxPlotWidth - 20, ty, value, 13, "end");
    };
    const auto val = [&](double v) { return fmt::format("{:#.3g} {}", v, labels.unit); };
    row("nodes n", fmt::format("{}", s.n));
    row("mean", val(s.mean));
    row("median", val(s.median));
    row("q1 (25 %)", val(s.q1));
    row("q3 (75 %)", val(s.q3));
    row("min", val(s.min));
    row("max", val(s.max));
    row("outlier threshold", val(s.outlier_threshold));
    row("outliers (above)", fmt::format("{}", s.outliers));
    ty += 40;
    svg.text(tx, ty, "Key", 15, "start", R"(font-weight="bold")");
    ty += 24;
    svg.rect(tx, ty - 12, 22, 14, fmt::format(R"(fill="{}" stroke="black")", kBoxFill));
    svg.text(tx + 30, ty, "box: q1 to q3", 13);
    ty += 22;
    svg.line(tx, ty - 5, tx + 22, ty - 5, R"(stroke="#08306b" stroke-width="3")");
    svg.text(tx + 30, ty, "median", 13);
    ty += 22;
    svg.add(fmt::format(R"(<path d="M {:.2f} {:.2f} l 6 6 l -6 6 l -6 -6 z" fill="black"/>)",
                        tx + 11, ty - 11));
    svg.text(tx + 30, ty, "mean", 13);
    ty += 22;
    svg.line(tx + 11, ty - 12, tx + 11, ty + 2, black);
    svg.text(tx + 30, ty, "whiskers: extreme values", 13);
    svg.text(tx + 30, ty + 16, "within 1.5 IQR of the box", 13);
    ty += 38;
    svg.add(fmt::format(
        R"(<circle cx="{:.2f}" cy="{:.2f}" r="3.5" fill="none" stroke="{}" stroke-width="1.2"/>)",
        tx + 11, ty - 5, kOutlierColour));
    svg.text(tx + 30, ty, "outlier (beyond 1.5 IQR)", 13);
    return svg.str();
}

}  // namespace bcid::metrics

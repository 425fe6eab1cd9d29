// Quantiles and box-plot summaries of samples.
#include <bcid/metrics/statistics.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bcid::metrics {

double quantile_of_sorted(const std::vector<double>& sorted, double p) {
    BCID_ASSERT(!sorted.empty(), "quantile of an empty sample");
    BCID_ASSERT(p >= 0.0 && p <= 1.0, "quantile level outside [0, 1]");
    const double h = static_cast<double>(sorted.size() - 1) * p;
    const auto j = static_cast<size_t>(std::floor(h));
    if (j + 1 >= sorted.size()) return sorted.back();
    return sorted[j] + (h - static_cast<double>(j)) * (sorted[j + 1] - sorted[j]);
}

SampleSummary summarize(std::vector<double> values) {
    if (values.empty()) fail("cannot summarise an empty sample");
    for (size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i])) fail("sample value {} is not finite ({})", i, values[i]);
    std::sort(values.begin(), values.end());
    SampleSummary s;
    s.n = static_cast<Index>(values.size());
    s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
    s.min = values.front();
    s.max = values.back();
    s.median = quantile_of_sorted(values, 0.5);
    s.q1 = quantile_of_sorted(values, 0.25);
    s.q3 = quantile_of_sorted(values, 0.75);
    const double iqr = s.q3 - s.q1;
    s.lower_fence = s.q1 - 1.5 * iqr;
    s.outlier_threshold = s.q3 + 1.5 * iqr;
    s.whisker_low = s.max;
    s.whisker_high = s.min;
    for (const double v : values) {
        if (v > s.outlier_threshold)
            ++s.outliers;
        else if (v < s.lower_fence)
            ++s.outliers_below;
        else {
            s.whisker_low = std::min(s.whisker_low, v);
            s.whisker_high = std::max(s.whisker_high, v);
        }
    }
    return s;
}

}  // namespace bcid::metrics

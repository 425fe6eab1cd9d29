// Order statistics of a sample: quantiles by linear interpolation (Hyndman and Fan 1996, type 7,
// numpy's default) and the Tukey box-plot summary (fences at 1.5 interquartile ranges).
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// Quantile p in [0, 1] of an ascending, non-empty sample x_0 <= ... <= x_{n-1}: with
/// h = (n - 1) p and j = floor(h), x_j + (h - j) (x_{j+1} - x_j) (numpy.quantile, "linear").
double quantile_of_sorted(const std::vector<double>& sorted, double p);

/// Summary of a sample in its own unit; fences and whiskers as in Tukey's box plot.
struct SampleSummary {
    Index n = 0;
    double mean = 0.0;
    double median = 0.0;
    double min = 0.0;
    double max = 0.0;
    double q1 = 0.0;                 ///< quantile 0.25
    double q3 = 0.0;                 ///< quantile 0.75
    double lower_fence = 0.0;        ///< q1 - 1.5 (q3 - q1)
    double outlier_threshold = 0.0;  ///< upper fence q3 + 1.5 (q3 - q1)
    Index outliers = 0;              ///< values > outlier_threshold
    Index outliers_below = 0;        ///< values < lower_fence
    double whisker_low = 0.0;        ///< smallest value >= lower_fence
    double whisker_high = 0.0;       ///< largest value <= outlier_threshold
};

/// Summary of `values` (any order); throws bcid::Error if it is empty or holds a non-finite
/// value (index named).
SampleSummary summarize(std::vector<double> values);

}  // namespace bcid::metrics

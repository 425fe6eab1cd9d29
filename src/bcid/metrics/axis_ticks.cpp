// Nice tick steps (1-2-5 series) and their labels.
#include <bcid/metrics/axis_ticks.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace bcid::metrics {

std::vector<double> nice_ticks(double lo, double hi, int target) {
    if (hi < lo) std::swap(lo, hi);
    if (hi == lo) {
        const double pad = lo == 0.0 ? 1.0 : 0.5 * std::abs(lo);
        lo -= pad;
        hi += pad;
    }
    const double raw = (hi - lo) / std::max(1, target);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    const double fraction = raw / magnitude;
    const double step = (fraction <= 1.0   ? 1.0
                         : fraction <= 2.0 ? 2.0
                         : fraction <= 5.0 ? 5.0
                                           : 10.0) *
                        magnitude;
    // Small tolerance so that a bound already on a tick does not add an interval.
    const double first = std::floor(lo / step + 1e-9) * step;
    const double last = std::ceil(hi / step - 1e-9) * step;
    std::vector<double> ticks;
    for (int k = 0; first + k * step <= last + 0.5 * step; ++k) {
        const double v = first + k * step;
        ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    }
    return ticks;
}

std::string format_tick(double value, double step) {
    if (value == 0.0) return "0";
    const double a = std::abs(step);
    if (a < 1e-3 || a >= 1e6 || std::abs(value) >= 1e6) return fmt::format("{:.3g}", value);
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(a) - 1e-9)));
    return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace bcid::metrics

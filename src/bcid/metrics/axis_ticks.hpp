// Tick positions and labels of the figures' axes and colour bar.
#pragma once

#include <string>
#include <vector>

namespace bcid::metrics {

/// Round tick values (1, 2 or 5 times a power of ten apart) covering [lo, hi] with about
/// `target` intervals: the first tick <= lo, the last >= hi. lo == hi gives one interval
/// around it.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

/// Label of a tick value for ticks `step` apart: fixed notation with the decimals the step
/// needs, scientific ("2e-05") for |value| or step outside [1e-3, 1e6); "0" for zero.
std::string format_tick(double value, double step);

}  // namespace bcid::metrics

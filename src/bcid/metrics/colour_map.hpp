// The colour map of the stress figure: viridis (perceptually uniform, readable in grey scale).
#pragma once

#include <bcid/metrics/raster_image.hpp>

namespace bcid::metrics {

/// Viridis colour of t in [0, 1] (clamped; NaN gives grey), piecewise linear between nine
/// samples of matplotlib's table.
Rgb viridis(double t);

}  // namespace bcid::metrics

// The von Mises figure: a surface coloured by a nodal stress, rendered by a small software
// rasteriser (z-buffer, Gouraud-interpolated stress, viridis) with a colour bar in Pa.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/metrics/figure_view.hpp>
#include <bcid/metrics/raster_image.hpp>

#include <string>
#include <vector>

namespace bcid::metrics {

inline constexpr int kStressFigureWidth = 1200;  ///< pixels
inline constexpr int kStressFigureHeight = 860;  ///< pixels

/// One view of the surface in the figure.
struct StressPanel {
    View view;
    std::string caption;  ///< drawn at the panel's top left ("seen from above")
};

/// What the stress figure shows.
struct StressFigureInput {
    mesh::SurfaceMesh surface;        ///< (m)
    VecX stress;                      ///< (#V of surface) nodal von Mises stress (Pa), >= 0
    std::vector<StressPanel> panels;  ///< stacked from top to bottom (1 or more)
    std::string title;
    std::string subtitle;
};

/// RGB image (kStressFigureWidth x kStressFigureHeight): the panels, each the surface with
/// stress interpolated over the triangles and mildly shaded, rendered at twice the size and
/// box-filtered; a colour bar from 0 to the stress maximum (rounded up to a tick) with labelled
/// ticks in Pa; title and world axes. Throws bcid::Error if the stress has the wrong length,
/// is negative or not finite, or there is no panel.
RgbImage stress_figure(const StressFigureInput& input);

}  // namespace bcid::metrics

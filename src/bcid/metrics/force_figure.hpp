// The force figure (the paper's figures 3b and 4b): the surface seen from a chosen angle, true
// nodal forces as red arrows and identified ones as green arrows, as SVG.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/metrics/figure_view.hpp>

#include <string>

namespace bcid::metrics {

inline constexpr int kForceFigureWidth = 1000;  ///< pixels
inline constexpr int kForceFigureHeight = 720;  ///< pixels

/// What the force figure shows.
struct ForceFigureInput {
    mesh::SurfaceMesh surface;  ///< drawn translucent (m)
    MatX3 truth_points;         ///< (#A x 3) where the true forces act (m)
    MatX3 truth_forces;         ///< (#A x 3) true nodal forces (N), drawn red
    MatX3 identified_points;    ///< (#B x 3) where the identified forces act (m)
    MatX3 identified_forces;    ///< (#B x 3) identified nodal forces (N), drawn green
    View view;                  ///< orthographic camera
    std::string title;
    std::string subtitle;
};

/// SVG (kForceFigureWidth x kForceFigureHeight): the surface as depth-sorted translucent
/// triangles, an arrow from each point along its force with one length scale (N per pixel,
/// shown by a scale arrow) for both fields, a legend, world axes and a length scale bar (mm).
std::string force_figure_svg(const ForceFigureInput& input);

}  // namespace bcid::metrics

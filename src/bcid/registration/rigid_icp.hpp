// Local rigid fit of points onto a surface: trimmed point-to-plane ICP, solved by damped
// Gauss-Newton (Levenberg-Marquardt) on the point-to-surface distances.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/registration/rigid_transform.hpp>

namespace bcid::registration {

/// Controls of refine_rigidly.
struct IcpOptions {
    /// Largest number of closest-point passes (each tried step costs one).
    Index max_iterations = 100;
    /// Share of the points, closest first, that the fit and its score use (trimmed ICP, for
    /// points off the source: outliers, or where a rough pose leaves them); 1: all.
    double keep_fraction = 1.0;
    /// Converged when a step changes the trimmed RMS distance by at most this fraction of
    /// `size`, or moves no point by more than it.
    double tolerance = 1e-10;
};

/// Outcome of refine_rigidly.
struct IcpResult {
    RigidTransform transform;  ///< moves the points onto the surface
    double rms = 0.0;          ///< RMS distance (m) of the kept points at transform
    Index iterations = 0;      ///< closest-point passes made
    bool converged = false;    ///< stopped by the tolerance, not by max_iterations
};

/// The rigid motion near `start` that minimises the sum of the squared distances (m) of the
/// closest keep_fraction of the moved points (#P x 3, m) to `surface`; `size` (m, > 0) is the
/// surface's length scale. Each accepted step lowers that sum, so the fit cannot diverge.
/// Throws bcid::Error for no points or size <= 0.
IcpResult refine_rigidly(const MatX3& points, const geometry::PnSurface& surface,
                         const RigidTransform& start, double size, const IcpOptions& options = {});

/// Trimmed RMS distance (m) of the points (#P x 3, m) to `surface`: the RMS over the
/// closest ceil(keep_fraction #P) of them. Throws bcid::Error for no points.
double trimmed_rms_distance(const MatX3& points, const geometry::PnSurface& surface,
                            double keep_fraction);

}  // namespace bcid::registration

// Closest points on a triangle (Ericson, "Real-Time Collision Detection", 2005, section 5.1.5)
// and on a PN patch (projected Newton on the barycentric coordinates, kept inside the triangle).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/geometry/pn_triangle.hpp>

namespace bcid::geometry {

/// Closest point on one triangle: weights (w0, w1, w2) of p0, p1, p2 (sum 1, exact zeros on
/// the edges and vertices), the point (m) and its squared distance to the query (m^2).
struct TriangleClosestPoint {
    Vec3 barycentric;
    Vec3 point;
    double squared_distance = 0.0;
};

/// Closest point of q on the non-degenerate triangle p0, p1, p2 (all m).
TriangleClosestPoint closest_point_on_triangle(const Vec3& q, const Vec3& p0, const Vec3& p1,
                                               const Vec3& p2);

/// Controls of the patch Newton.
struct PatchNewtonOptions {
    int max_iterations = 30;        ///< Newton iterations before the fallback
    double step_tolerance = 1e-12;  ///< converged when a step moves w by less (dimensionless)
    int fallback_divisions = 8;     ///< fallback samples w = (i, j, k) / n, i + j + k = n
    int fallback_iterations = 100;  ///< Newton iterations of the fallback's restart
};

/// Closest point on one patch, with the solver's account.
struct PatchClosestPoint {
    Vec3 barycentric;               ///< (w0, w1, w2), sum 1, exact zeros on edges and vertices
    Vec3 point;                     ///< patch position at barycentric (m)
    double squared_distance = 0.0;  ///< |point - q|^2 (m^2)
    int iterations = 0;             ///< Newton iterations, fallback included
    bool converged = false;         ///< a constrained stationary point was reached
    bool used_fallback = false;     ///< Newton alone did not converge from `start`
};

/// Closest point of q (m) on the patch: minimises |P(w) - q|^2 over the triangle by Newton on
/// (u, v) = (w1, w2) from `start` (barycentric, e.g. the flat triangle's closest point), with a
/// backtracking line search; a step leaving the triangle is clamped onto the edge or vertex it
/// hits and the search continues there (1-D Newton along the edge), leaving it again when the
/// gradient points inward. If Newton has not converged after options.max_iterations, it is
/// restarted from the best of a grid of samples; the result is never worse than `start` or
/// any sample. The minimum is local to the patch: unique for queries within the patch's
/// focal distance.
PatchClosestPoint closest_point_on_patch(const PnPatch& patch, const Vec3& q, const Vec3& start,
                                         const PatchNewtonOptions& options = {});

}  // namespace bcid::geometry

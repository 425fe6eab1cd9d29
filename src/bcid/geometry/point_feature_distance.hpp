// Distance of a fixed point to the plane of a moving triangle and to the line of a moving edge,
// with first and second derivatives in the nodes: the curvature of a contact between a sphere
// and a face or edge that it touches between the nodes.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::geometry {

/// A distance (m) and its derivatives in N stacked node positions (3N).
template <int N>
struct FeatureDistance {
    double value = 0.0;
    Eigen::Matrix<double, 3 * N, 1> gradient = Eigen::Matrix<double, 3 * N, 1>::Zero();
    Eigen::Matrix<double, 3 * N, 3 * N> hessian = Eigen::Matrix<double, 3 * N, 3 * N>::Zero();
};

/// Unsigned distance (m) from the fixed point c to the plane through x0, x1, x2 (a
/// non-degenerate triangle), with its gradient (9) and Hessian (9 x 9, 1/m) in (x0, x1, x2).
FeatureDistance<3> point_plane_distance(const Vec3& c, const Vec3& x0, const Vec3& x1, const Vec3& x2);

/// Distance (m) from the fixed point c to the line through x0 and x1 (distinct), with its gradient
/// (6) and Hessian (6 x 6, 1/m) in (x0, x1).
FeatureDistance<2> point_line_distance(const Vec3& c, const Vec3& x0, const Vec3& x1);

}  // namespace bcid::geometry

// Degenerate triangles: zero area, repeated or out-of-range vertices, non-finite coordinates.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::geometry {

/// A triangle whose area is at most this fraction of its longest edge squared is degenerate
/// (its height is below ~2e-12 of its longest edge: no well-defined normal or patch).
inline constexpr double kDegenerateAreaRatio = 1e-12;

/// Area (m^2) of the triangle p0, p1, p2 (m).
double triangle_area(const Vec3& p0, const Vec3& p1, const Vec3& p2);

/// True if the triangle p0, p1, p2 (m) has (relatively) zero area or a non-finite coordinate.
bool is_degenerate_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2);

/// Throws bcid::Error naming the triangle if `faces` (#F x 3) is empty or a triangle has a
/// vertex index outside `positions` (#V x 3, m), a repeated vertex, a non-finite coordinate or
/// zero area. Only the vertices used by a face are read.
void check_triangles(const MatX3& positions, const MatX3i& faces);

}  // namespace bcid::geometry

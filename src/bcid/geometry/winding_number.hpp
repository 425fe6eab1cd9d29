// Winding number of a closed triangle surface about a point: the sum of the solid angles its
// triangles subtend there over 4 pi (Van Oosterom and Strackee 1983 for the solid angle; Jacobson
// et al. 2013 for the generalised winding number). 1 inside a closed outward surface, 0 outside.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::geometry {

/// Signed solid angle (sr, in [-2 pi, 2 pi]) that the triangle p0, p1, p2 (m) subtends at q (m):
/// positive when q lies behind it (on the side opposite its normal (p1 - p0) x (p2 - p0)).
double solid_angle(const Vec3& q, const Vec3& p0, const Vec3& p1, const Vec3& p2);

/// Winding number of the surface (positions #V x 3 in m, faces #F x 3 outward) about q (m):
/// 1 inside a closed surface, 0 outside, fractional near an open one or on the surface itself.
double winding_number(const Vec3& q, const MatX3& positions, const MatX3i& faces);

/// True when q (m) lies inside the closed outward surface (winding number above 1/2).
bool inside_closed_surface(const Vec3& q, const MatX3& positions, const MatX3i& faces);

}  // namespace bcid::geometry

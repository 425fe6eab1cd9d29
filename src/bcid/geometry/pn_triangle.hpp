// Curved PN triangle: a cubic triangular Bezier patch from three vertices and their normals
// (Vlachos, Peters, Boyd and Mitchell, "Curved PN Triangles", I3D 2001, section 3).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/geometry/aabb.hpp>

#include <array>

namespace bcid::geometry {

/// Control net b_ijk (m) of a cubic patch P(w) = sum 3!/(i!j!k!) w0^i w1^j w2^k b_ijk, with
/// (w0, w1, w2) the barycentric weights of p0, p1, p2 (sum 1).
struct PnPatch {
    /// Order: b300 b030 b003 (= p0 p1 p2), b210 b120 b021 b012 b102 b201 (edges), b111.
    std::array<Vec3, 10> control;
};

/// Position and its first and second derivatives (m) with respect to (u, v) = (w1, w2),
/// w0 = 1 - u - v.
struct PatchJet {
    Vec3 position;
    Vec3 du, dv;
    Vec3 duu, duv, dvv;
};

/// PN patch of the triangle p0, p1, p2 (m) with unit vertex normals n0, n1, n2: it interpolates
/// the vertices, is tangent to the planes normal to n_a there, and its edge curves depend only
/// on the edge's two vertices and normals (so neighbouring patches meet, C0). Throws
/// bcid::Error for a zero-area triangle or a normal that is not of unit length.
PnPatch pn_patch(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0, const Vec3& n1,
                 const Vec3& n2);

/// Position (m) on the patch at barycentric weights w (sum 1).
Vec3 patch_position(const PnPatch& patch, const Vec3& w);

/// Position and its (u, v) derivatives (m) at barycentric weights w.
PatchJet patch_jet(const PnPatch& patch, const Vec3& w);

/// Unit true normal P_u x P_v / |P_u x P_v| of the cubic patch at w (outward for a
/// counter-clockwise triangle), or the zero vector where the patch is singular (P_u x P_v ~ 0).
Vec3 patch_normal(const PnPatch& patch, const Vec3& w);

/// Unit PN quadratic normal field at w (Vlachos et al. 2001, section 3.2), from the triangle
/// p0, p1, p2 (m) and unit vertex normals n0, n1, n2; continuous across edges, but not the
/// normal of the cubic patch. The zero vector where the field vanishes.
Vec3 pn_quadratic_normal(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0,
                         const Vec3& n1, const Vec3& n2, const Vec3& w);

/// Weights W0, W1, W2 (3 x 3 each, dimensionless) with patch_position(pn_patch(p, n), w) =
/// W0 p0 + W1 p1 + W2 p2 for any vertex positions p and fixed normals n: with the normals held
/// fixed the control points are linear in the vertex positions. W0 + W1 + W2 = I.
std::array<Mat3, 3> pn_position_weights(const Vec3& n0, const Vec3& n1, const Vec3& n2,
                                        const Vec3& w);

/// Upper bound (m) on |P(w) - (w0 p0 + w1 p1 + w2 p2)| over the triangle: the largest distance
/// of a control point from the degree-elevated flat triangle's (convex-hull property).
double patch_bulge(const PnPatch& patch);

/// Box (m) of the control net, which contains the whole patch (convex-hull property).
Aabb patch_bounding_box(const PnPatch& patch);

}  // namespace bcid::geometry

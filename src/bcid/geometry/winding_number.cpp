// Solid angles and winding numbers of triangle surfaces.
#include <bcid/geometry/winding_number.hpp>

#include <cmath>
#include <numbers>

namespace bcid::geometry {

double solid_angle(const Vec3& q, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3 a = p0 - q, b = p1 - q, c = p2 - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    // tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (b.c)|a| + (c.a)|b|); atan2 keeps the
    // half-angle's quadrant, so a triangle seen at more than a hemisphere is right too.
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    return 2.0 * std::atan2(numerator, denominator);
}

double winding_number(const Vec3& q, const MatX3& positions, const MatX3i& faces) {
    double total = 0.0;
    for (Index f = 0; f < faces.rows(); ++f)
        total += solid_angle(q, positions.row(faces(f, 0)), positions.row(faces(f, 1)), positions.row(faces(f, 2)));
    return total / (4.0 * std::numbers::pi);
}

bool inside_closed_surface(const Vec3& q, const MatX3& positions, const MatX3i& faces) {
    return winding_number(q, positions, faces) > 0.5;
}

}  // namespace bcid::geometry

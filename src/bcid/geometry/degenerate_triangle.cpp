// Degenerate-triangle checks, shared by the vertex normals, the PN patches and the PN surface.
#include <bcid/geometry/degenerate_triangle.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::geometry {

double triangle_area(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    return 0.5 * (p1 - p0).cross(p2 - p0).norm();
}

bool is_degenerate_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    if (!p0.allFinite() || !p1.allFinite() || !p2.allFinite()) return true;
    const double longest_sq =
        std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
    // Also true for three coincident points (area 0 <= 0).
    return triangle_area(p0, p1, p2) <= kDegenerateAreaRatio * longest_sq;
}

void check_triangles(const MatX3& positions, const MatX3i& faces) {
    if (faces.rows() == 0) fail("surface has no triangles");
    const Index num_vertices = positions.rows();
    for (Index f = 0; f < faces.rows(); ++f) {
        for (int a = 0; a < 3; ++a) {
            const int v = faces(f, a);
            if (v < 0 || v >= num_vertices)
                fail("triangle {} has vertex index {} outside [0, {})", f, v, num_vertices);
            if (!positions.row(v).allFinite())
                fail("triangle {}: vertex {} has a non-finite coordinate ({}, {}, {})", f, v,
                     positions(v, 0), positions(v, 1), positions(v, 2));
        }
        const int i = faces(f, 0), j = faces(f, 1), k = faces(f, 2);
        if (i == j || j == k || k == i)
            fail("triangle {} is degenerate: vertices ({}, {}, {}) repeat an index", f, i, j, k);
        const Vec3 p0 = positions.row(i), p1 = positions.row(j), p2 = positions.row(k);
        if (is_degenerate_triangle(p0, p1, p2))
            fail(
                "triangle {} (vertices {}, {}, {}) has zero area ({:.3g} m^2, longest edge "
                "{:.3g} m)",
                f, i, j, k, triangle_area(p0, p1, p2),
                std::max({(p1 - p0).norm(), (p2 - p1).norm(), (p0 - p2).norm()}));
    }
}

}  // namespace bcid::geometry

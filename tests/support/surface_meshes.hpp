// Closed triangle surfaces built in code for the geometry tests: icosphere, ellipsoid, torus and
// capped cylinder.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace bcid::test {

/// Icosahedron subdivided `levels` times (20 4^levels faces), vertices on the sphere of radius
/// `radius` (m) about the origin, faces outward.
inline mesh::SurfaceMesh icosphere(int levels, double radius = 1.0) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                           {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                           {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<int, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (Vec3& p : v) p.normalize();
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<int, int>, int> midpoints;
        const auto midpoint = [&](int a, int b) {
            const std::pair<int, int> key(std::min(a, b), std::max(a, b));
            const auto it = midpoints.find(key);
            if (it != midpoints.end()) return it->second;
            v.push_back((v[static_cast<size_t>(a)] + v[static_cast<size_t>(b)]).normalized());
            const int m = static_cast<int>(v.size()) - 1;
            midpoints.emplace(key, m);
            return m;
        };
        std::vector<std::array<int, 3>> refined;
        for (const auto& [a, b, c] : f) {
            const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            refined.push_back({a, ab, ca});
            refined.push_back({b, bc, ab});
            refined.push_back({c, ca, bc});
            refined.push_back({ab, bc, ca});
        }
        f = std::move(refined);
    }
    mesh::SurfaceMesh s;
    s.positions.resize(static_cast<Index>(v.size()), 3);
    for (size_t i = 0; i < v.size(); ++i) s.positions.row(static_cast<Index>(i)) = radius * v[i];
    s.faces.resize(static_cast<Index>(f.size()), 3);
    for (size_t i = 0; i < f.size(); ++i)
        for (int a = 0; a < 3; ++a)
            s.faces(static_cast<Index>(i), a) = f[i][static_cast<size_t>(a)];
    return s;
}

/// The icosphere of `levels` scaled to the ellipsoid of semi-axes `semi` (m) about the origin
/// (a flat one stands for a thin organ), and its exact outward unit normals at the vertices.
inline std::pair<mesh::SurfaceMesh, MatX3> ellipsoid(int levels, const Vec3& semi) {
    mesh::SurfaceMesh e = icosphere(levels, 1.0);
    MatX3 normals(e.positions.rows(), 3);
    for (Index i = 0; i < e.positions.rows(); ++i) {
        e.positions.row(i) = e.positions.row(i).cwiseProduct(semi.transpose());
        normals.row(i) = e.positions.row(i).cwiseQuotient(semi.cwiseProduct(semi).transpose()).normalized();
    }
    return {e, normals};
}

/// Torus about the z axis, tube centre radius `major` and tube radius `minor` (m), n_major x
/// n_minor quads split into 2 n_major n_minor outward faces.
inline mesh::SurfaceMesh torus(int n_major, int n_minor, double major, double minor) {
    mesh::SurfaceMesh s;
    s.positions.resize(static_cast<Index>(n_major) * n_minor, 3);
    s.faces.resize(2 * static_cast<Index>(n_major) * n_minor, 3);
    const auto id = [&](int i, int j) { return (i % n_major) * n_minor + (j % n_minor); };
    for (int i = 0; i < n_major; ++i)
        for (int j = 0; j < n_minor; ++j) {
            const double a = 2 * std::numbers::pi * i / n_major;
            const double b = 2 * std::numbers::pi * j / n_minor;
            s.positions.row(id(i, j)) << (major + minor * std::cos(b)) * std::cos(a),
                (major + minor * std::cos(b)) * std::sin(a), minor * std::sin(b);
            const Index q = 2 * static_cast<Index>(id(i, j));
            s.faces.row(q) << id(i, j), id(i + 1, j), id(i + 1, j + 1);
            s.faces.row(q + 1) << id(i, j), id(i + 1, j + 1), id(i, j + 1);
        }
    return s;
}

/// Cylinder about the z axis, radius `radius`, from z = 0 to z = `height` (m), `n_around`
/// vertices per ring and `n_rings` rings, closed by flat caps (a fan about a centre vertex at
/// each end): sharp rim edges (90 degrees) between a curved side and flat caps. Outward faces.
inline mesh::SurfaceMesh capped_cylinder(int n_around, int n_rings, double radius, double height) {
    mesh::SurfaceMesh s;
    const Index ring_vertices = static_cast<Index>(n_around) * n_rings;
    s.positions.resize(ring_vertices + 2, 3);
    const auto id = [&](int i, int j) { return static_cast<int>(j * n_around + (i % n_around)); };
    for (int j = 0; j < n_rings; ++j)
        for (int i = 0; i < n_around; ++i) {
            const double a = 2 * std::numbers::pi * i / n_around;
            s.positions.row(id(i, j)) << radius * std::cos(a), radius * std::sin(a), height * j / (n_rings - 1);
        }
    const int bottom = static_cast<int>(ring_vertices), top = bottom + 1;
    s.positions.row(bottom) << 0, 0, 0;
    s.positions.row(top) << 0, 0, height;
    std::vector<std::array<int, 3>> f;
    for (int j = 0; j + 1 < n_rings; ++j)
        for (int i = 0; i < n_around; ++i) {
            f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    for (int i = 0; i < n_around; ++i) {
        f.push_back({bottom, id(i + 1, 0), id(i, 0)});
        f.push_back({top, id(i, n_rings - 1), id(i + 1, n_rings - 1)});
    }
    s.faces.resize(static_cast<Index>(f.size()), 3);
    for (size_t k = 0; k < f.size(); ++k)
        for (int a = 0; a < 3; ++a) s.faces(static_cast<Index>(k), a) = f[k][static_cast<size_t>(a)];
    return s;
}

}  // namespace bcid::test

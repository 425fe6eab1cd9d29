// Closed triangle surfaces built in code for the geometry tests: icosphere and torus.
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

}  // namespace bcid::test

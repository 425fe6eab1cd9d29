// Angle-weighted vertex normals.
#include <bcid/geometry/vertex_normals.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/degenerate_triangle.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace bcid::geometry {

namespace {
// A weighted normal sum shorter than this (the weights are angles, up to ~2 pi) has no direction.
constexpr double kCancelledNormal = 1e-10;
}  // namespace

Vec3 face_normal(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    return (p1 - p0).cross(p2 - p0).normalized();
}

std::vector<Vec3> face_normals(const MatX3& positions, const MatX3i& faces) {
    check_triangles(positions, faces);
    std::vector<Vec3> normals(static_cast<size_t>(faces.rows()));
    for (Index f = 0; f < faces.rows(); ++f)
        normals[static_cast<size_t>(f)] = face_normal(
            positions.row(faces(f, 0)), positions.row(faces(f, 1)), positions.row(faces(f, 2)));
    return normals;
}

std::vector<std::vector<Vec3>> incident_face_normals(const MatX3& positions, const MatX3i& faces) {
    const std::vector<Vec3> normals = face_normals(positions, faces);
    std::vector<std::vector<Vec3>> out(static_cast<size_t>(positions.rows()));
    for (Index f = 0; f < faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) out[static_cast<size_t>(faces(f, a))].push_back(normals[static_cast<size_t>(f)]);
    return out;
}

CornerSectors corner_sectors(const MatX3i& faces, Index num_vertices, const std::vector<Vec3>& face_normals,
                             double crease_cosine) {
    const auto nv = static_cast<size_t>(num_vertices);
    std::vector<std::vector<Index>> incident(nv);
    std::map<std::pair<Index, Index>, std::vector<Index>> edge_faces;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            incident[static_cast<size_t>(faces(f, a))].push_back(f);
            const Index u = faces(f, a), w = faces(f, (a + 1) % 3);
            edge_faces[{std::min(u, w), std::max(u, w)}].push_back(f);
        }
    const auto smooth = [&](const std::vector<Index>& fs) {
        return fs.size() == 2 &&
               face_normals[static_cast<size_t>(fs[0])].dot(face_normals[static_cast<size_t>(fs[1])]) >= crease_cosine;
    };
    CornerSectors out;
    out.sector.assign(static_cast<size_t>(faces.rows()), {0, 0, 0});
    out.count.assign(nv, 0);
    for (Index v = 0; v < num_vertices; ++v) {
        // The faces around v, joined across their smooth edges at v (union-find).
        const std::vector<Index>& fan = incident[static_cast<size_t>(v)];
        std::vector<size_t> group(fan.size());
        for (size_t i = 0; i < fan.size(); ++i) group[i] = i;
        const auto root = [&](size_t i) {
            while (group[i] != i) i = group[i] = group[group[i]];
            return i;
        };
        for (size_t i = 0; i < fan.size(); ++i)
            for (int a = 0; a < 3; ++a) {
                const Index w = faces(fan[i], a);
                if (w == v) continue;
                const auto& fs = edge_faces[{std::min(v, w), std::max(v, w)}];
                if (!smooth(fs)) continue;
                for (const Index g : fs) {
                    const auto it = std::find(fan.begin(), fan.end(), g);
                    if (it != fan.end()) group[root(i)] = root(static_cast<size_t>(it - fan.begin()));
                }
            }
        // Sectors numbered in the order of their roots.
        std::map<size_t, int> number;
        for (size_t i = 0; i < fan.size(); ++i) number.try_emplace(root(i), 0);
        int next = 0;
        for (auto& [r, k] : number) k = next++;
        out.count[static_cast<size_t>(v)] = next;
        for (size_t i = 0; i < fan.size(); ++i) {
            const Index f = fan[i];
            for (int a = 0; a < 3; ++a)
                if (faces(f, a) == v) out.sector[static_cast<size_t>(f)][static_cast<size_t>(a)] = number[root(i)];
        }
    }
    return out;
}

MatX3 vertex_normals(const MatX3& positions, const MatX3i& faces) {
    check_triangles(positions, faces);
    MatX3 normals = MatX3::Zero(positions.rows(), 3);
    std::vector<char> used(static_cast<size_t>(positions.rows()), 0);
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 p[3] = {positions.row(faces(f, 0)), positions.row(faces(f, 1)),
                           positions.row(faces(f, 2))};
        const Vec3 cross = (p[1] - p[0]).cross(p[2] - p[0]);
        const double twice_area = cross.norm();
        const Vec3 n = cross / twice_area;
        for (int a = 0; a < 3; ++a) {
            const Vec3 e1 = p[(a + 1) % 3] - p[a], e2 = p[(a + 2) % 3] - p[a];
            // atan2 keeps its digits for angles near 0 and pi, unlike acos of a cosine.
            const double angle = std::atan2(twice_area, e1.dot(e2));
            normals.row(faces(f, a)) += angle * n.transpose();
            used[static_cast<size_t>(faces(f, a))] = 1;
        }
    }
    for (Index v = 0; v < normals.rows(); ++v) {
        if (!used[static_cast<size_t>(v)]) continue;
        const double length = normals.row(v).norm();
        if (!(length > kCancelledNormal))
            fail("vertex {} has no normal: its angle-weighted face normals cancel (|sum| = {:.3g})",
                 v, length);
        normals.row(v) /= length;
    }
    return normals;
}

}  // namespace bcid::geometry

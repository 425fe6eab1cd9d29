// PN surface: patches and tree over the faces, closest points with edge and vertex normals,
// binding rows, batch queries (TBB).
#include <bcid/geometry/pn_surface.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/degenerate_triangle.hpp>
#include <bcid/geometry/vertex_normals.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace bcid::geometry {

namespace {

// Neighbour across each edge; edge k of a face is opposite its local vertex k (where w_k = 0).
std::vector<std::array<int, 3>> edge_neighbours(const MatX3i& faces) {
    // (edge key from its two vertices, 3 face + k), sorted so that an edge's faces are adjacent.
    std::vector<std::pair<std::uint64_t, Index>> edges;
    edges.reserve(static_cast<size_t>(faces.rows()) * 3);
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const auto a = static_cast<std::uint32_t>(faces(f, (k + 1) % 3));
            const auto b = static_cast<std::uint32_t>(faces(f, (k + 2) % 3));
            const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
            edges.emplace_back(key, 3 * f + k);
        }
    std::sort(edges.begin(), edges.end());
    std::vector<std::array<int, 3>> neighbours(static_cast<size_t>(faces.rows()), {-1, -1, -1});
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j].first == edges[i].first) ++j;
        if (j - i == 2) {  // open (1) and non-manifold (> 2) edges keep -1
            const Index e0 = edges[i].second, e1 = edges[i + 1].second;
            neighbours[static_cast<size_t>(e0 / 3)][static_cast<size_t>(e0 % 3)] =
                static_cast<int>(e1 / 3);
            neighbours[static_cast<size_t>(e1 / 3)][static_cast<size_t>(e1 % 3)] =
                static_cast<int>(e0 / 3);
        }
        i = j;
    }
    return neighbours;
}

}  // namespace

Vec3 MappingRow::apply(const MatX3& positions) const {
    Vec3 x = Vec3::Zero();
    for (int a = 0; a < 3; ++a)
        x += weights.block<3, 3>(0, 3 * a) *
             positions.row(vertices[static_cast<size_t>(a)]).transpose();
    return x;
}

PnSurface::PnSurface(const MatX3& positions, const MatX3i& faces, const PnSurfaceOptions& options)
    : m_faces(faces), m_options(options) {
    check_triangles(positions, faces);
    m_neighbours = edge_neighbours(faces);
    recompute(positions);
    m_bvh = Bvh(m_boxes);
}

void PnSurface::update(const MatX3& positions) {
    if (positions.rows() != m_positions.rows())
        fail("PN surface update: {} positions given for a surface over {}", positions.rows(),
             m_positions.rows());
    check_triangles(positions, m_faces);
    recompute(positions);
    m_bvh.refit(m_boxes);
}

void PnSurface::recompute(const MatX3& positions) {
    MatX3 normals = geometry::vertex_normals(positions, m_faces);  // may throw: nothing set yet
    m_positions = positions;
    m_vertex_normals = std::move(normals);
    const auto num = static_cast<size_t>(m_faces.rows());
    m_face_normals.resize(num);
    m_boxes.resize(num);
    const bool pn = m_options.kind == SurfaceKind::Pn;
    m_patches.resize(pn ? num : 0);
    m_bulge.resize(pn ? num : 0);
    for (size_t f = 0; f < num; ++f) {
        const auto face = static_cast<Index>(f);
        m_face_normals[f] = face_normal(corner(face, 0), corner(face, 1), corner(face, 2));
    }
    if (pn) compute_corner_normals();
    for (size_t f = 0; f < num; ++f) {
        const auto face = static_cast<Index>(f);
        const Vec3 p0 = corner(face, 0), p1 = corner(face, 1), p2 = corner(face, 2);
        if (pn) {
            const auto& n = m_corner_normals[f];
            m_patches[f] = pn_patch(p0, p1, p2, n[0], n[1], n[2]);
            m_bulge[f] = patch_bulge(m_patches[f]);
            m_boxes[f] = patch_bounding_box(m_patches[f]);
        } else {
            m_boxes[f] = Aabb{};
            for (const Vec3& p : {p0, p1, p2}) m_boxes[f].expand(p);
        }
    }
}

Vec3 PnSurface::corner(Index face, int a) const {
    return m_positions.row(m_faces(face, a));
}

void PnSurface::compute_corner_normals() {
    const auto num = static_cast<size_t>(m_faces.rows());
    m_corner_normals.resize(num);
    for (size_t f = 0; f < num; ++f)
        for (int a = 0; a < 3; ++a) m_corner_normals[f][static_cast<size_t>(a)] = m_vertex_normals.row(m_faces(static_cast<Index>(f), a));
    if (!(m_options.crease_angle_deg > 0.0)) return;
    // A corner takes the angle-weighted normal of its sector (the faces reached around the
    // vertex without crossing a crease); a vertex with one sector keeps its vertex normal.
    const CornerSectors sectors = corner_sectors(
        m_faces, m_positions.rows(), m_face_normals, std::cos(m_options.crease_angle_deg * 3.14159265358979323846 / 180.0));
    std::vector<std::vector<Vec3>> sums(static_cast<size_t>(m_positions.rows()));
    for (size_t v = 0; v < sums.size(); ++v)
        if (sectors.count[v] > 1) sums[v].assign(static_cast<size_t>(sectors.count[v]), Vec3::Zero());
    for (Index f = 0; f < m_faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            auto& vertex_sums = sums[static_cast<size_t>(m_faces(f, a))];
            if (vertex_sums.empty()) continue;
            const Vec3 p = corner(f, a), e1 = corner(f, (a + 1) % 3) - p, e2 = corner(f, (a + 2) % 3) - p;
            vertex_sums[static_cast<size_t>(sectors.sector[static_cast<size_t>(f)][static_cast<size_t>(a)])] +=
                std::atan2(e1.cross(e2).norm(), e1.dot(e2)) * m_face_normals[static_cast<size_t>(f)];
        }
    for (Index f = 0; f < m_faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            const auto& vertex_sums = sums[static_cast<size_t>(m_faces(f, a))];
            if (!vertex_sums.empty())
                m_corner_normals[static_cast<size_t>(f)][static_cast<size_t>(a)] =
                    vertex_sums[static_cast<size_t>(sectors.sector[static_cast<size_t>(f)][static_cast<size_t>(a)])].normalized();
        }
}

ClosestPoint PnSurface::closest_point(const Vec3& q) const {
    return closest_point_where(q, [](Index) { return true; });
}

ClosestPoint PnSurface::closest_point(const Vec3& q, const Vec3& normal,
                                      double min_cosine) const {
    return closest_point_where(q, [&](Index f) {
        return m_face_normals[static_cast<size_t>(f)].dot(normal) >= min_cosine;
    });
}

ClosestPoint PnSurface::closest_point(const Vec3& q, const std::vector<Vec3>& normals,
                                      double min_cosine) const {
    if (normals.empty()) return closest_point(q);
    return closest_point_where(q, [&](Index f) {
        const Vec3& nf = m_face_normals[static_cast<size_t>(f)];
        for (const Vec3& n : normals)
            if (nf.dot(n) >= min_cosine) return true;
        return false;
    });
}

template <typename Accept>
ClosestPoint PnSurface::closest_point_where(const Vec3& q, const Accept& accept) const {
    if (!q.allFinite()) fail("closest point: query ({}, {}, {}) is not finite", q[0], q[1], q[2]);
    const bool pn = m_options.kind == SurfaceKind::Pn;
    Index best_face = -1;
    Vec3 best_w = Vec3::Zero(), best_point = Vec3::Zero();
    const auto record = [&](Index f, const Vec3& w, const Vec3& x) {
        best_face = f;
        best_w = w;
        best_point = x;
    };
    m_bvh.nearest(q, [&](Index f, double& best_sq) {
        const auto fi = static_cast<size_t>(f);
        if (!accept(f)) return;
        if (!pn) {
            const TriangleClosestPoint flat =
                closest_point_on_triangle(q, corner(f, 0), corner(f, 1), corner(f, 2));
            if (flat.squared_distance < best_sq) {
                best_sq = flat.squared_distance;
                record(f, flat.barycentric, flat.point);
            }
            return;
        }
        const PnPatch& patch = m_patches[fi];  // its first three control points are p0, p1, p2
        const TriangleClosestPoint flat =
            closest_point_on_triangle(q, patch.control[0], patch.control[1], patch.control[2]);
        // |q - P(w)| >= |q - L(w)| - |P(w) - L(w)| >= flat distance - bulge: a lower bound.
        const double lower = std::sqrt(flat.squared_distance) - m_bulge[fi];
        if (lower > 0 && lower * lower >= best_sq) return;
        const PatchClosestPoint c =
            closest_point_on_patch(patch, q, flat.barycentric, m_options.newton);
        if (c.squared_distance < best_sq) {
            best_sq = c.squared_distance;
            record(f, c.barycentric, c.point);
        }
    });
    ClosestPoint out;
    if (best_face < 0) return out;  // no face accepted (face = -1)
    out.face = best_face;
    out.barycentric = best_w;
    out.point = best_point;
    const int zeros = static_cast<int>((best_w.array() == 0.0).count());
    if (zeros >= 2) {
        int a = 0;
        best_w.maxCoeff(&a);
        out.feature = Feature::Vertex;
        out.normal = m_vertex_normals.row(m_faces(best_face, a));
    } else if (zeros == 1) {
        int k = 0;
        best_w.minCoeff(&k);
        out.feature = Feature::Edge;
        out.normal = normal(best_face, best_w);
        const int g = neighbour(best_face, k);
        if (g >= 0) {
            // The same edge point in the neighbour's barycentric coordinates.
            Vec3 wg = Vec3::Zero();
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    if (m_faces(g, b) == m_faces(best_face, a)) wg[b] = best_w[a];
            const Vec3 sum = out.normal + normal(g, wg);
            if (sum.norm() > 0.0) out.normal = sum.normalized();
        }
    } else {
        out.normal = normal(best_face, best_w);
    }
    const Vec3 offset = q - best_point;
    const double distance = offset.norm();
    out.signed_distance = offset.dot(out.normal) < 0 ? -distance : distance;
    return out;
}

std::vector<ClosestPoint> PnSurface::closest_points(const MatX3& queries) const {
    return closest_points(queries, MatX3(), -2.0);
}

std::vector<ClosestPoint> PnSurface::closest_points(const MatX3& queries, const MatX3& normals,
                                                    double min_cosine) const {
    for (Index i = 0; i < queries.rows(); ++i)
        if (!queries.row(i).allFinite()) fail("closest points: query {} is not finite", i);
    const bool filtered = normals.rows() == queries.rows();
    std::vector<ClosestPoint> out(static_cast<size_t>(queries.rows()));
    tbb::parallel_for(tbb::blocked_range<Index>(0, queries.rows(), 64),
                      [&](const tbb::blocked_range<Index>& range) {
                          for (Index i = range.begin(); i != range.end(); ++i)
                              out[static_cast<size_t>(i)] =
                                  filtered ? closest_point(queries.row(i), normals.row(i), min_cosine)
                                           : closest_point(queries.row(i));
                      });
    return out;
}

std::vector<ClosestPoint> PnSurface::closest_points(const MatX3& queries,
                                                    const std::vector<std::vector<Vec3>>& normals,
                                                    double min_cosine) const {
    if (normals.size() != static_cast<size_t>(queries.rows()))
        fail("closest points: {} normal sets for {} queries", normals.size(), queries.rows());
    for (Index i = 0; i < queries.rows(); ++i)
        if (!queries.row(i).allFinite()) fail("closest points: query {} is not finite", i);
    std::vector<ClosestPoint> out(static_cast<size_t>(queries.rows()));
    tbb::parallel_for(tbb::blocked_range<Index>(0, queries.rows(), 64),
                      [&](const tbb::blocked_range<Index>& range) {
                          for (Index i = range.begin(); i != range.end(); ++i)
                              out[static_cast<size_t>(i)] =
                                  closest_point(queries.row(i), normals[static_cast<size_t>(i)], min_cosine);
                      });
    return out;
}

MappingRow PnSurface::mapping_row(const ClosestPoint& closest) const {
    const Index f = closest.face;
    if (f < 0 || f >= num_faces()) fail("mapping row: face {} outside [0, {})", f, num_faces());
    MappingRow row;
    for (int a = 0; a < 3; ++a) row.vertices[static_cast<size_t>(a)] = m_faces(f, a);
    const Vec3& w = closest.barycentric;
    if (m_options.kind == SurfaceKind::Flat) {
        for (int a = 0; a < 3; ++a) row.weights.block<3, 3>(0, 3 * a) = w[a] * Mat3::Identity();
        return row;
    }
    const auto& n = m_corner_normals[static_cast<size_t>(f)];
    const std::array<Mat3, 3> W = pn_position_weights(n[0], n[1], n[2], w);
    for (int a = 0; a < 3; ++a) row.weights.block<3, 3>(0, 3 * a) = W[static_cast<size_t>(a)];
    return row;
}

Vec3 PnSurface::position(Index face, const Vec3& w) const {
    if (m_options.kind == SurfaceKind::Pn)
        return patch_position(m_patches[static_cast<size_t>(face)], w);
    return w[0] * corner(face, 0) + w[1] * corner(face, 1) + w[2] * corner(face, 2);
}

Vec3 PnSurface::normal(Index face, const Vec3& w) const {
    const auto f = static_cast<size_t>(face);
    if (m_options.kind == SurfaceKind::Flat) return m_face_normals[f];
    Vec3 n = Vec3::Zero();
    if (m_options.normal_field == NormalField::Cubic) n = patch_normal(m_patches[f], w);
    // A singular point of the cubic patch falls back to the quadratic field, then to the face.
    if (n.isZero(0.0))
        n = pn_quadratic_normal(corner(face, 0), corner(face, 1), corner(face, 2), m_corner_normals[f][0],
                                m_corner_normals[f][1], m_corner_normals[f][2], w);
    if (n.isZero(0.0)) n = m_face_normals[f];
    return n;
}

}  // namespace bcid::geometry

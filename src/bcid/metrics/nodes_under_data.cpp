// Distances to a target's data (points and flat triangles) and the nodes within a tolerance.
#include <bcid/metrics/nodes_under_data.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/degenerate_triangle.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/point_tree.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::metrics {

namespace {

// The faces that make a flat triangle (no repeated vertex, non-zero area).
MatX3i proper_faces(const MatX3& positions, const MatX3i& faces) {
    MatX3i out(faces.rows(), 3);
    Index n = 0;
    for (Index f = 0; f < faces.rows(); ++f) {
        for (int k = 0; k < 3; ++k)
            if (faces(f, k) < 0 || faces(f, k) >= positions.rows())
                fail("data face {} has vertex {} outside 0..{}", f, faces(f, k),
                     positions.rows() - 1);
        const int a = faces(f, 0), b = faces(f, 1), c = faces(f, 2);
        if (a == b || b == c || a == c) continue;
        if (geometry::is_degenerate_triangle(positions.row(a), positions.row(b), positions.row(c)))
            continue;
        out.row(n++) = faces.row(f);
    }
    out.conservativeResize(n, 3);
    return out;
}

}  // namespace

VecX distance_to_data(const MatX3& queries, const MatX3& data_positions, const MatX3i& data_faces) {
    if (data_positions.rows() == 0) fail("the data has no points");
    for (Index i = 0; i < data_positions.rows(); ++i)
        if (!data_positions.row(i).allFinite()) fail("data point {} is not finite", i);
    const MatX3i faces = proper_faces(data_positions, data_faces);
    // A surface's points are the vertices of its faces (as for PnSurface); a cloud's, all.
    std::vector<char> used(static_cast<size_t>(data_positions.rows()), data_faces.rows() == 0);
    for (Index f = 0; f < data_faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) used[static_cast<size_t>(data_faces(f, k))] = 1;
    MatX3 points(std::count(used.begin(), used.end(), 1), 3);
    Index n = 0;
    for (Index i = 0; i < data_positions.rows(); ++i)
        if (used[static_cast<size_t>(i)]) points.row(n++) = data_positions.row(i);
    const geometry::PointTree tree(points);
    VecX distance(queries.rows());
    for (Index q = 0; q < queries.rows(); ++q) {
        const Vec3 x = queries.row(q);
        distance[q] = (points.row(tree.nearest(x)) - queries.row(q)).norm();
    }
    if (faces.rows() == 0) return distance;
    geometry::PnSurfaceOptions options;
    options.kind = geometry::SurfaceKind::Flat;  // the triangles themselves
    const geometry::PnSurface surface(data_positions, faces, options);
    const std::vector<geometry::ClosestPoint> closest = surface.closest_points(queries);
    for (Index q = 0; q < queries.rows(); ++q)
        distance[q] =
            std::min(distance[q], std::abs(closest[static_cast<size_t>(q)].signed_distance));
    return distance;
}

std::vector<Index> nodes_under_data(const MatX3& positions, const std::vector<Index>& nodes,
                                    const MatX3& data_positions, const MatX3i& data_faces,
                                    double tolerance) {
    if (!(tolerance >= 0.0)) fail("data tolerance {} m is negative", tolerance);
    MatX3 queries(static_cast<Index>(nodes.size()), 3);
    for (size_t k = 0; k < nodes.size(); ++k) {
        if (nodes[k] < 0 || nodes[k] >= positions.rows())
            fail("node {} is outside 0..{}", nodes[k], positions.rows() - 1);
        queries.row(static_cast<Index>(k)) = positions.row(nodes[k]);
    }
    const VecX distance = distance_to_data(queries, data_positions, data_faces);
    std::vector<Index> kept;
    for (size_t k = 0; k < nodes.size(); ++k)
        if (distance[static_cast<Index>(k)] <= tolerance) kept.push_back(nodes[k]);
    return kept;
}

}  // namespace bcid::metrics

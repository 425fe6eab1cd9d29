// Vertex-to-surface distances over flat PN surfaces (exact point-triangle closest points).
#include <bcid/metrics/surface_distance.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/pn_surface.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::metrics {

DirectedDistance directed_surface_distance(const mesh::SurfaceMesh& from,
                                           const mesh::SurfaceMesh& to) {
    if (from.num_faces() == 0 || to.num_faces() == 0)
        fail("surface distance between surfaces without triangles ({} and {} faces)",
             from.num_faces(), to.num_faces());
    // Only vertices of faces are surface samples (a compact boundary has no others).
    std::vector<char> used(static_cast<size_t>(from.num_vertices()), 0);
    for (Index f = 0; f < from.num_faces(); ++f)
        for (int k = 0; k < 3; ++k) used[static_cast<size_t>(from.faces(f, k))] = 1;
    MatX3 queries(std::count(used.begin(), used.end(), 1), 3);
    Index q = 0;
    for (Index v = 0; v < from.num_vertices(); ++v)
        if (used[static_cast<size_t>(v)]) queries.row(q++) = from.positions.row(v);
    geometry::PnSurfaceOptions options;
    options.kind = geometry::SurfaceKind::Flat;  // the triangles themselves
    const geometry::PnSurface surface(to.positions, to.faces, options);
    const std::vector<geometry::ClosestPoint> closest = surface.closest_points(queries);
    DirectedDistance out;
    out.distance.resize(queries.rows());
    for (Index i = 0; i < queries.rows(); ++i)
        out.distance[i] = std::abs(closest[static_cast<size_t>(i)].signed_distance);
    out.mean = out.distance.mean();
    out.max = out.distance.maxCoeff();
    return out;
}

SurfaceDistance surface_distance(const mesh::SurfaceMesh& truth,
                                 const mesh::SurfaceMesh& registered) {
    SurfaceDistance out;
    out.truth_to_registered = directed_surface_distance(truth, registered);
    out.registered_to_truth = directed_surface_distance(registered, truth);
    const auto& a = out.truth_to_registered.distance;
    const auto& b = out.registered_to_truth.distance;
    out.mean = (a.sum() + b.sum()) / static_cast<double>(a.size() + b.size());
    out.hausdorff = std::max(out.truth_to_registered.max, out.registered_to_truth.max);
    return out;
}

}  // namespace bcid::metrics

// Nodal force densities and their connected regions.
#include <bcid/registration/force_identification.hpp>

#include <bcid/geometry/vertex_normals.hpp>

#include <algorithm>
#include <numeric>

namespace bcid::registration {

SurfaceForces surface_forces(const MatX3& positions, const MatX3i& faces, const MatX3& nodal_force) {
    SurfaceForces out;
    const Index nv = positions.rows();
    out.force = nodal_force;
    out.area = VecX::Zero(nv);
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 p0 = positions.row(faces(f, 0)), p1 = positions.row(faces(f, 1)), p2 = positions.row(faces(f, 2));
        const double a = 0.5 * (p1 - p0).cross(p2 - p0).norm();
        for (int k = 0; k < 3; ++k) out.area[faces(f, k)] += a / 3.0;
    }
    out.normal = geometry::vertex_normals(positions, faces);
    out.force_density = MatX3::Zero(nv, 3);
    for (Index i = 0; i < nv; ++i)
        if (out.area[i] > 0.0) out.force_density.row(i) = nodal_force.row(i) / out.area[i];
    return out;
}

std::vector<char> significant_nodes(const SurfaceForces& forces, const RegionOptions& options) {
    const VecX magnitude = forces.force_density.rowwise().norm();
    const double threshold =
        std::max(options.absolute_threshold, options.relative_threshold * (magnitude.size() ? magnitude.maxCoeff() : 0.0));
    std::vector<char> out(static_cast<size_t>(magnitude.size()), 0);
    for (Index i = 0; i < magnitude.size(); ++i)
        out[static_cast<size_t>(i)] = forces.area[i] > 0.0 && magnitude[i] > 0.0 && magnitude[i] >= threshold;
    return out;
}

std::vector<BoundaryRegion> identify_regions(const SurfaceForces& forces, const MatX3& positions,
                                             const MatX3i& faces, const RegionOptions& options) {
    const Index nv = positions.rows();
    const std::vector<char> significant = significant_nodes(forces, options);
    // Union-find over boundary edges joining two significant nodes.
    std::vector<Index> parent(static_cast<size_t>(nv));
    std::iota(parent.begin(), parent.end(), Index{0});
    const auto find = [&](Index i) {
        while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
        return i;
    };
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const Index a = faces(f, k), b = faces(f, (k + 1) % 3);
            if (significant[static_cast<size_t>(a)] && significant[static_cast<size_t>(b)])
                parent[static_cast<size_t>(find(a))] = find(b);
        }
    std::vector<Index> region_of(static_cast<size_t>(nv), -1);
    std::vector<BoundaryRegion> regions;
    for (Index i = 0; i < nv; ++i) {
        if (!significant[static_cast<size_t>(i)]) continue;
        const Index root = find(i);
        if (region_of[static_cast<size_t>(root)] < 0) {
            region_of[static_cast<size_t>(root)] = static_cast<Index>(regions.size());
            regions.emplace_back();
        }
        regions[static_cast<size_t>(region_of[static_cast<size_t>(root)])].nodes.push_back(i);
    }
    for (BoundaryRegion& r : regions) {
        double push = 0.0, pull = 0.0, normal_force = 0.0;
        for (const Index i : r.nodes) {
            const double a = forces.area[i];
            r.area += a;
            r.centroid += a * Vec3(positions.row(i));
            const Vec3 F = forces.force.row(i);
            r.resultant += F;
            const double fn = F.dot(Vec3(forces.normal.row(i)));
            normal_force += fn;
            (fn < 0.0 ? push : pull) += F.norm();
        }
        r.centroid /= r.area;
        r.mean_pressure = -normal_force / r.area;
        const double total = push + pull;
        r.kind = push >= options.kind_fraction * total ? "push"
                 : pull >= options.kind_fraction * total ? "pull" : "mixed";
    }
    std::sort(regions.begin(), regions.end(), [](const BoundaryRegion& a, const BoundaryRegion& b) {
        return a.resultant.norm() > b.resultant.norm();
    });
    return regions;
}

}  // namespace bcid::registration

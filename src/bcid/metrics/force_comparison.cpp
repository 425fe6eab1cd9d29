// Resultants, moments and the assembled force comparison.
#include <bcid/metrics/force_comparison.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bcid::metrics {

namespace {

constexpr double kComparisonNaN = std::numeric_limits<double>::quiet_NaN();

double relative(double error, double reference) {
    return reference > 0.0 ? error / reference : kComparisonNaN;
}

}  // namespace

ForceResultant force_resultant(const MatX3& positions, const MatX3& forces, const Vec3& centre) {
    BCID_ASSERT(positions.rows() == forces.rows(), "one force per node");
    ForceResultant r;
    for (Index i = 0; i < forces.rows(); ++i) {
        const Vec3 f = forces.row(i);
        r.force += f;
        r.moment += (Vec3(positions.row(i)) - centre).cross(f);
    }
    return r;
}

Vec3 surface_centroid(const MatX3& positions, const MatX3i& faces) {
    Vec3 sum = Vec3::Zero();
    double area = 0.0;
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 p0 = positions.row(faces(f, 0)), p1 = positions.row(faces(f, 1)),
                   p2 = positions.row(faces(f, 2));
        const double a = 0.5 * (p1 - p0).cross(p2 - p0).norm();
        sum += a * (p0 + p1 + p2) / 3.0;
        area += a;
    }
    if (!(area > 0.0)) fail("the surface ({} triangles) has zero area", faces.rows());
    return sum / area;
}

ForceComparison compare_forces(const MatX3& truth_positions, const MatX3i& truth_faces,
                               const MatX3& truth_forces, const MatX3& registered_positions,
                               const MatX3& identified_forces,
                               const ForceComparisonOptions& options) {
    const Index nv = truth_positions.rows();
    if (truth_forces.rows() != nv || registered_positions.rows() != nv ||
        identified_forces.rows() != nv)
        fail(
            "force comparison needs one row per node: {} truth positions, {} truth forces, {} "
            "registered positions, {} identified forces",
            nv, truth_forces.rows(), registered_positions.rows(), identified_forces.rows());
    if (!(options.spread_radius >= 0.0))
        fail("spread radius {} m is negative", options.spread_radius);
    ForceComparison c;
    c.centre = surface_centroid(truth_positions, truth_faces);
    c.truth = force_resultant(truth_positions, truth_forces, c.centre);
    c.identified = force_resultant(registered_positions, identified_forces, c.centre);
    c.resultant_rel_error =
        relative((c.identified.force - c.truth.force).norm(), c.truth.force.norm());
    const double moment_error = (c.identified.moment - c.truth.moment).norm();
    c.moment_rel_error = relative(moment_error, c.truth.moment.norm());
    double moment_scale = 0.0;  // what the moment would be if no arm cancelled another
    for (Index i = 0; i < nv; ++i)
        moment_scale +=
            (Vec3(truth_positions.row(i)) - c.centre).norm() * truth_forces.row(i).norm();
    c.moment_error_scaled = relative(moment_error, moment_scale);

    c.truth_significant = significant_nodes(truth_forces, options.threshold_fraction);
    c.identified_significant = significant_nodes(identified_forces, options.threshold_fraction);
    c.truth_threshold = options.threshold_fraction * truth_forces.rowwise().norm().maxCoeff();
    c.identified_threshold =
        options.threshold_fraction * identified_forces.rowwise().norm().maxCoeff();
    c.localisation = localisation_scores(truth_positions, c.truth_significant,
                                         c.identified_significant, options.match_distance);

    std::vector<Index> surface_nodes(truth_faces.data(), truth_faces.data() + truth_faces.size());
    std::sort(surface_nodes.begin(), surface_nodes.end());
    surface_nodes.erase(std::unique(surface_nodes.begin(), surface_nodes.end()),
                        surface_nodes.end());
    c.direction =
        compare_directions(truth_positions, surface_nodes, truth_forces, identified_forces,
                           options.spread_radius, options.threshold_fraction);
    return c;
}

}  // namespace bcid::metrics

// Spreading of nodal forces over surface neighbourhoods and the angles between two fields.
#include <bcid/metrics/force_direction.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/force_localisation.hpp>
#include <bcid/metrics/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>

namespace bcid::metrics {

MatX3 spread_forces(const MatX3& positions, const std::vector<Index>& nodes, const MatX3& forces,
                    double radius) {
    if (!(radius >= 0.0)) fail("spread radius {} m is negative", radius);
    BCID_ASSERT(positions.rows() == forces.rows(), "one force per node");
    MatX3 out = MatX3::Zero(forces.rows(), 3);
    const double r2 = radius * radius;
    const double two_sigma2 = 2.0 * (0.5 * radius) * (0.5 * radius);
    // Brute force over the surface nodes: a few thousand at most, and no hidden state.
    for (const Index i : nodes) {
        Vec3 sum = Vec3::Zero();
        double weights = 0.0;
        for (const Index j : nodes) {
            const double d2 = (positions.row(i) - positions.row(j)).squaredNorm();
            if (j != i && d2 > r2) continue;
            const double w = j == i ? 1.0 : std::exp(-d2 / two_sigma2);
            sum += w * Vec3(forces.row(j));
            weights += w;
        }
        out.row(i) = sum / weights;
    }
    return out;
}

DirectionComparison compare_directions(const MatX3& positions, const std::vector<Index>& nodes,
                                       const MatX3& truth, const MatX3& identified, double radius,
                                       double fraction) {
    const MatX3 t = spread_forces(positions, nodes, truth, radius);
    const MatX3 r = spread_forces(positions, nodes, identified, radius);
    const std::vector<Index> st = significant_nodes(t, fraction);
    const std::vector<Index> sr = significant_nodes(r, fraction);
    DirectionComparison out;
    std::set_intersection(st.begin(), st.end(), sr.begin(), sr.end(),
                          std::back_inserter(out.nodes));
    out.angle_deg.resize(static_cast<Index>(out.nodes.size()));
    for (size_t k = 0; k < out.nodes.size(); ++k) {
        const Vec3 a = t.row(out.nodes[k]).normalized();
        const Vec3 b = r.row(out.nodes[k]).normalized();
        // atan2 of |a x b| and a . b keeps small angles accurate (acos does not).
        out.angle_deg[static_cast<Index>(k)] =
            std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
    }
    if (out.nodes.empty()) {
        out.mean_angle_deg = out.median_angle_deg = std::numeric_limits<double>::quiet_NaN();
    } else {
        const SampleSummary s =
            summarize({out.angle_deg.data(), out.angle_deg.data() + out.angle_deg.size()});
        out.mean_angle_deg = s.mean;
        out.median_angle_deg = s.median;
    }
    return out;
}

}  // namespace bcid::metrics

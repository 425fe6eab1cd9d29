// Identified force magnitude within a distance of the true constraint nodes.
#include <bcid/metrics/force_near_truth.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/nearest_node.hpp>

#include <limits>

namespace bcid::metrics {

ForceNearTruth force_near_truth(const MatX3& positions, const std::vector<Index>& truth_nodes,
                                const MatX3& identified_forces, double distance) {
    if (identified_forces.rows() != positions.rows())
        fail("{} identified forces for {} nodes: one force per node", identified_forces.rows(),
             positions.rows());
    const std::vector<Index> nearest = nearest_nodes_within(positions, truth_nodes, distance);
    ForceNearTruth out;
    out.distance = distance;
    out.truth_nodes = static_cast<Index>(truth_nodes.size());
    for (Index i = 0; i < positions.rows(); ++i) {
        const double magnitude = identified_forces.row(i).norm();
        if (!(magnitude > 0.0)) continue;
        ++out.loaded_nodes;
        out.total_force += magnitude;
        if (nearest[static_cast<size_t>(i)] >= 0) {
            ++out.near_nodes;
            out.near_force += magnitude;
        }
    }
    out.fraction = out.total_force > 0.0 ? out.near_force / out.total_force
                                         : std::numeric_limits<double>::quiet_NaN();
    return out;
}

}  // namespace bcid::metrics

// How much of the identified force lies near the true constraint nodes: the fraction of the
// identified nodal force magnitude within a distance of them (docs/metrics.md, "near_truth").
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// Identified force magnitude near the true constraint nodes.
struct ForceNearTruth {
    double distance = 0.0;     ///< d (m)
    Index truth_nodes = 0;     ///< true constraint nodes searched around
    Index loaded_nodes = 0;    ///< nodes with |F_i| > 0 in the identification
    Index near_nodes = 0;      ///< of those, the ones within d of a true node
    double total_force = 0.0;  ///< sum_i |F_i| over every node (N)
    double near_force = 0.0;   ///< sum_i |F_i| over the nodes within d of a true node (N)
    double fraction = 0.0;     ///< near_force / total_force; NaN if total_force = 0
};

/// Fraction of the identified nodal force magnitude (sum_i |F_i|, forces #V x 3, N) carried by
/// nodes within `distance` (m, <=) of a node of `truth_nodes` (indices into positions, #V x 3,
/// m; the truth's positions, where both fields are compared). A node of the truth is within any
/// distance of itself. Throws bcid::Error for shapes that differ, a negative distance or an
/// index out of range.
ForceNearTruth force_near_truth(const MatX3& positions, const std::vector<Index>& truth_nodes,
                                const MatX3& identified_forces, double distance);

}  // namespace bcid::metrics

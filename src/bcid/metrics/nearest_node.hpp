// The nearest node of a node set within a distance, for every node of a mesh: which true
// constraint node an identified force is counted for (docs/metrics.md, "near the truth").
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// For every node i of positions (#V x 3, m), the node of `targets` (indices into positions)
/// nearest to it if it lies within `distance` (m, Euclidean, <=), else -1 (#V entries). Ties
/// go to either node. A k-d tree over the targets (geometry::PointTree): O(#V log #targets).
/// Throws bcid::Error for a negative distance or a target index out of range.
std::vector<Index> nearest_nodes_within(const MatX3& positions, const std::vector<Index>& targets,
                                        double distance);

}  // namespace bcid::metrics

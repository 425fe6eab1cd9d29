// Directions of two nodal force fields compared after spreading each over its surface
// neighbourhood, so that a force carried by a node and one carried by its neighbour compare.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// Gaussian-weighted mean of nodal forces (#V x 3, N) over the surface nodes `nodes` (indices
/// into positions, #V x 3, m) within `radius` (m, Euclidean) of each surface node:
/// F~_i = sum_j w_ij F_j / sum_j w_ij, w_ij = exp(-d_ij^2 / (2 sigma^2)), sigma = radius / 2.
/// Rows of nodes not in `nodes` are zero; radius 0 returns the forces of `nodes` unchanged.
MatX3 spread_forces(const MatX3& positions, const std::vector<Index>& nodes, const MatX3& forces,
                    double radius);

/// Angles between two spread force fields.
struct DirectionComparison {
    std::vector<Index> nodes;       ///< nodes where both spread fields are significant
    VecX angle_deg;                 ///< (nodes) angle between the two spread forces (degrees)
    double mean_angle_deg = 0.0;    ///< NaN if `nodes` is empty
    double median_angle_deg = 0.0;  ///< NaN if `nodes` is empty
};

/// Spreads both nodal force fields (#V x 3, N) over the surface nodes (spread_forces with
/// `radius`), keeps the nodes where each spread field is significant (significant_nodes with
/// `fraction` of its own maximum) and returns the angles between the two there.
DirectionComparison compare_directions(const MatX3& positions, const std::vector<Index>& nodes,
                                       const MatX3& truth, const MatX3& identified, double radius,
                                       double fraction);

}  // namespace bcid::metrics

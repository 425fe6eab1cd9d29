// Fixed nodes as bilateral constraint rows: three rows per node, g = x_i - target_i.
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::constraints {

/// Nodes held at target positions (m).
struct FixedNodes {
    std::vector<Index> nodes;
    MatX3 targets;  ///< (#nodes x 3)
};

/// Three bilateral rows (x, y, z) per fixed node, g = x_i - target_i (m); lambda is the
/// reaction force (N) along each axis. The rows have `num_dofs` columns (<= 0: 3#V).
ConstraintSet fixed_node_constraints(const FixedNodes& fixed, const MatX3& positions,
                                     Index num_dofs = 0);

}  // namespace bcid::constraints

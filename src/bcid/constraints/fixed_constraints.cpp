// Fixed-node constraint rows.
#include <bcid/constraints/fixed_constraints.hpp>

namespace bcid::constraints {

ConstraintSet fixed_node_constraints(const FixedNodes& fixed, const MatX3& positions,
                                     Index num_dofs) {
    ConstraintSetBuilder builder(num_dofs > 0 ? num_dofs : 3 * positions.rows());
    for (size_t k = 0; k < fixed.nodes.size(); ++k) {
        const Index i = fixed.nodes[k];
        for (int axis = 0; axis < 3; ++axis)
            builder.add_node_row(i, Vec3::Unit(axis),
                                 positions(i, axis) - fixed.targets(static_cast<Index>(k), axis),
                                 constraints::ConstraintKind::Bilateral);
    }
    return builder.build();
}

}  // namespace bcid::constraints

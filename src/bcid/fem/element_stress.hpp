// Von Mises stress per element (co-rotational strain, linear law) and per node.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::fem {

/// Von Mises stresses (Pa): per element from sigma = C : (sym(R^T F) - I), and per node as the
/// rest-volume-weighted mean of the elements around it.
struct VonMisesField {
    VecX element;  ///< (#T)
    VecX nodal;    ///< (#V)
};

/// Nodal mean sum_e V_e s_e / sum_e V_e over the tets incident to each node (#V).
VecX volume_weighted_nodal_mean(const MatX4i& tets, const VecX& rest_volumes,
                                const VecX& element_values, Index num_nodes);

}  // namespace bcid::fem

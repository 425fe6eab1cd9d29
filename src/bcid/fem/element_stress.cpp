// Nodal averaging of element stresses.
#include <bcid/fem/element_stress.hpp>

namespace bcid::fem {

VecX volume_weighted_nodal_mean(const MatX4i& tets, const VecX& rest_volumes,
                                const VecX& element_values, Index num_nodes) {
    VecX sum = VecX::Zero(num_nodes);
    VecX weight = VecX::Zero(num_nodes);
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) {
            sum[tets(t, a)] += rest_volumes[t] * element_values[t];
            weight[tets(t, a)] += rest_volumes[t];
        }
    for (Index i = 0; i < num_nodes; ++i)
        if (weight[i] > 0.0) sum[i] /= weight[i];
    return sum;
}

}  // namespace bcid::fem

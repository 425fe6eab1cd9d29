// Nodal position errors.
#include <bcid/metrics/displacement_error.hpp>

#include <bcid/core/error.hpp>

#include <cmath>

namespace bcid::metrics {

DisplacementError displacement_error(const MatX3& truth_positions,
                                     const MatX3& registered_positions) {
    if (truth_positions.rows() != registered_positions.rows())
        fail("the truth has {} nodes and the registration {}: the meshes must share their nodes",
             truth_positions.rows(), registered_positions.rows());
    if (truth_positions.rows() == 0) fail("cannot compare meshes without nodes");
    DisplacementError out;
    out.distance = (registered_positions - truth_positions).rowwise().norm();
    out.mean = out.distance.mean();
    out.rms = std::sqrt(out.distance.squaredNorm() / static_cast<double>(out.distance.size()));
    out.max = out.distance.maxCoeff(&out.max_node);
    return out;
}

}  // namespace bcid::metrics

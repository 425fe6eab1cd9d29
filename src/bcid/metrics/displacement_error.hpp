// Nodal position error of a registration against the truth, on meshes that share their nodes.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::metrics {

/// Euclidean nodal position errors and their mean and maximum.
struct DisplacementError {
    VecX distance;        ///< (#V) |x_r,i - x_t,i| (m)
    double mean = 0.0;    ///< m
    double rms = 0.0;     ///< root mean square (m)
    double max = 0.0;     ///< m
    Index max_node = -1;  ///< node where `max` is reached
};

/// Errors of registered positions (#V x 3, m) against truth positions (#V x 3, m); since both
/// share their rest positions this is also the error of the displacements. Throws bcid::Error if
/// the shapes differ or the meshes are empty.
DisplacementError displacement_error(const MatX3& truth_positions,
                                     const MatX3& registered_positions);

}  // namespace bcid::metrics

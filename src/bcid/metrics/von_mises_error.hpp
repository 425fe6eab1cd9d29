// Nodal relative error of the von Mises stress of a registration against the truth, as in the
// paper's figures 3c and 4c: e_i = |s_r,i - s_t,i| / s_t,i.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/metrics/statistics.hpp>

namespace bcid::metrics {

/// Relative von Mises errors and their summary.
struct VonMisesError {
    VecX relative;               ///< (#V) |s_r - s_t| / s_t (dimensionless); NaN where s_t is zero
    Index zero_truth_nodes = 0;  ///< nodes where s_t is zero, left out of `summary`
    SampleSummary summary;       ///< over the other nodes (dimensionless)
};

/// The truth stress counts as zero at or below this fraction of its largest value: a node whose
/// incident elements are all held still computes ~1e-18 Pa from rounding, which no relative
/// error can be taken against.
inline constexpr double kZeroStressFraction = 1e-9;

/// Relative errors of the registered nodal von Mises stress (#V, Pa) against the truth (#V,
/// Pa). Throws bcid::Error if the lengths differ, a value is negative or not finite (node
/// named), or the truth is zero at every node.
VonMisesError von_mises_error(const VecX& truth, const VecX& registered);

}  // namespace bcid::metrics

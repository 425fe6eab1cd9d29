// The Delassus operator W = J K^-1 J^T (compliance seen by the constraints) and the
// corrective motion K^-1 J^T lambda, from a factorisation already held.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/linalg/sparse_solver.hpp>

namespace bcid::constraints {

/// Dense (m x m) W = J K^-1 J^T (m/N), K^-1 applied by `solver` to blocks of `block_size`
/// columns of J^T at once (one multi-right-hand-side solve per block); symmetrised.
MatX delassus_operator(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       Index block_size = 128);

/// Corrective motion K^-1 J^T lambda (3#V, m).
VecX corrective_motion(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       const VecX& lambda);

}  // namespace bcid::constraints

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

/// Dense W = J K^-1 J^T for rows that each act on the three dofs of a single node (contacts,
/// fixed nodes), without one solve per row: each constrained node's frame is rotated so that
/// its rows span its first dofs, those dofs are ordered last and W is read off the inverse of
/// the trailing block of the Cholesky factor of the rotated K (linalg::inverse_block). K is
/// (3#V x 3#V, symmetric positive definite, both triangles). Throws bcid::Error if a row acts on
/// more than one node or if the build has no CHOLMOD.
MatX delassus_operator_node_rows(const SparseMatrix& K, const SparseRowMatrix& jacobian);

/// True when every row of J acts on the dofs of one node only.
bool rows_act_on_single_nodes(const SparseRowMatrix& jacobian);

/// Corrective motion K^-1 J^T lambda (3#V, m).
VecX corrective_motion(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       const VecX& lambda);

}  // namespace bcid::constraints

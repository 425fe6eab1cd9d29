// A dense block of the inverse of a sparse SPD matrix, read off a Cholesky factor whose
// trailing block is the Schur complement of the requested dofs.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::linalg {

/// (A^-1)_SS (#S x #S, in the order of `dofs`) of a symmetric positive definite A (both
/// triangles stored, the lower one read). A is factorised with the dofs S ordered last (CAMD with
/// constraint sets), so its trailing factor block L22 satisfies L22 L22^T = A_SS - A_SI A_II^-1
/// A_IS and (A^-1)_SS = (L22 L22^T)^-1: two dense triangular operations of #S^3 / 3 flops
/// instead of #S solves with the whole factor. Needs CHOLMOD (BCID_WITH_CHOLMOD); throws
/// bcid::Error otherwise, or if A is not positive definite.
MatX inverse_block(const SparseMatrix& A, const std::vector<Index>& dofs);

/// True when inverse_block is available in this build.
bool inverse_block_available();

}  // namespace bcid::linalg

// Blocked multi-right-hand-side construction of the Delassus operator.
#include <bcid/constraints/delassus.hpp>

#include <algorithm>

namespace bcid::constraints {

MatX delassus_operator(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       Index block_size) {
    const Index m = jacobian.rows();
    const Index n = jacobian.cols();
    MatX W(m, m);
    const SparseMatrix Jt = jacobian.transpose();  // (n x m), column-major: columns are rows of J
    for (Index start = 0; start < m; start += block_size) {
        const Index width = std::min(block_size, m - start);
        const MatX rhs = MatX(Jt.middleCols(start, width));
        const MatX X = solver.solve(rhs);  // K^-1 J^T for this block (n x width)
        W.middleCols(start, width) = jacobian * X;
    }
    (void)n;
    return 0.5 * (W + W.transpose());
}

VecX corrective_motion(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       const VecX& lambda) {
    return solver.solve(VecX(jacobian.transpose() * lambda));
}

}  // namespace bcid::constraints

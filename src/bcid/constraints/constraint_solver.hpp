// One linearised constrained step by the Schur complement (method.md, steps 1-5): free motion,
// violations, Delassus operator, multipliers, corrective motion.
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/constraints/gauss_seidel.hpp>
#include <bcid/core/types.hpp>
#include <bcid/linalg/sparse_solver.hpp>

#include <limits>

namespace bcid::constraints {

/// How the multipliers are found. Assembled: W built densely (delassus_operator) and solved by
/// projected Gauss-Seidel (any rows). MatrixFree: conjugate gradients on (W + C) lambda = -g
/// with one K^-1 solve per product (bilateral rows only, any number of them). Folded: every
/// row bilateral with a compliance c > 0 (a penalty): the rows enter the stiffness as
/// J^T C^-1 J and the right-hand side as -J^T C^-1 g, and lambda = -(g + J dx) / c, which solves
/// the same equations exactly with one factorisation and no W (for rows whose compliances spread
/// over orders of magnitude, where conjugate gradients on W + C converge badly and an assembled
/// W costs rows^2 memory). Auto picks MatrixFree when every row is bilateral, else Assembled.
enum class ConstraintStrategy { Auto, Assembled, MatrixFree, Folded };

/// Options of constrained_step.
struct ConstraintSolverOptions {
    ConstraintStrategy strategy = ConstraintStrategy::Auto;
    /// rho = augmentation * mean(diag K): bilateral rows add rho J^T J to K (rho <= 0.5 / c on
    /// rows of compliance c), which keeps K positive definite when the constraints remove its
    /// rigid modes and makes W well conditioned; the solution is the same (augmented
    /// Lagrangian identity). 0 disables it.
    double augmentation = 1000.0;
    /// The same for unilateral rows without compliance whose gap g is below augmentation_gap:
    /// their multiplier becomes lambda_true + rho w, and Gauss-Seidel projects lambda_true (exact
    /// for any rho). It keeps K positive definite where only contacts hold a body (a resting
    /// rigid body, a beam lying on a plane) and conditions W. 0 disables it.
    double unilateral_augmentation = 1.0;
    double augmentation_gap = std::numeric_limits<double>::infinity();  ///< m
    GaussSeidelOptions gauss_seidel;
    Index cg_max_iterations = 500;
    Index delassus_block = 128;
    /// From this many rows, all on single nodes, W comes from the trailing block of a factor
    /// (delassus_operator_node_rows) rather than from one solve per row.
    Index trailing_block_rows = 1000;
    /// Rows that fix one dof each (rigid bilateral rows of a single entry a on a dof that no
    /// other row touches: fixed nodes, held nodes) are eliminated rather than solved for: their
    /// dof moves by dx = -g / a, its row and column of K are zeroed but for the diagonal (the
    /// pattern, and so the factorisation's analysis, stays the same), and their multipliers are
    /// read from the dof's equilibrium. The other rows are solved on the rest as before. The
    /// solution is the same as with the rows solved for (up to rounding); off, every row goes to
    /// the constraint solver.
    bool eliminate_fixed_dofs = true;
    /// A step left with no rows (none, or only eliminated ones) is first solved by conjugate
    /// gradients on K preconditioned with the solver's last factorisation (a nearby K of the
    /// same pattern), to |K dx - r| <= reuse_factor_tolerance |r| within reuse_factor_iterations;
    /// only if that fails is K factorised. 0: K is factorised every step.
    double reuse_factor_tolerance = 0.0;
    Index reuse_factor_iterations = 12;
};

/// Result of one constrained step.
struct ConstrainedStep {
    VecX dx;       ///< (3#V) dx_free + K^-1 J^T lambda (m)
    VecX lambda;   ///< (m) physical multipliers lambda_true (N for unit rows)
    ConstraintSolveReport report;
    linalg::FactorReport factor;
    bool matrix_free = false;
    /// Solved with the last factorisation as a preconditioner (reuse_factor_tolerance), in this
    /// many conjugate-gradient iterations; 0: K was factorised.
    Index reused_factor_iterations = 0;
};

/// Solves K dx = r + J^T lambda with g + J dx (+ C lambda) = 0 on bilateral rows and
/// 0 <= lambda _|_ g + J dx >= 0 on unilateral rows. K (3#V x 3#V, symmetric, both triangles)
/// receives the augmentation rho J_b^T J_b in place (no copy) and is factorised into `solver`
/// (kept for later use, e.g. Delassus benchmarks). When the factorisation fails (K not positive
/// definite) the step is returned with factor.success false.
ConstrainedStep constrained_step(SparseMatrix& K, const VecX& r, const ConstraintSet& set,
                                 linalg::SparseSolver& solver,
                                 const ConstraintSolverOptions& options = {},
                                 const VecX& lambda_warm_start = {});

}  // namespace bcid::constraints

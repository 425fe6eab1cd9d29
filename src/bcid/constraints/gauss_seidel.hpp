// Projected Gauss-Seidel on W lambda + b = 0 with bilateral and unilateral rows (method.md,
// step 4; Duriez et al. 2006).
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::constraints {

/// Stopping rules of the Gauss-Seidel iteration.
struct GaussSeidelOptions {
    Index max_iterations = 10000;
    /// After this many sweeps without convergence, the active set Gauss-Seidel found is solved
    /// exactly (dense LU of the rows' equations), corrected where it breaks complementarity
    /// (primal-dual active-set updates), and Gauss-Seidel resumes only if that fails. 0: never.
    Index polish_after = 30;
    double relative_tolerance = 1e-12;   ///< on |lambda_k - lambda_k-1|_inf / |lambda_k|_inf
    double violation_tolerance = 1e-12;  ///< on the row residuals (m)
};

/// Outcome of an iterative constraint solve.
struct ConstraintSolveReport {
    bool converged = false;
    Index iterations = 0;
    double violation = 0.0;        ///< max over rows of the residual after the last sweep (m)
    double relative_change = 0.0;  ///< last |d lambda|_inf / |lambda|_inf
};

/// Result of projected Gauss-Seidel.
struct GaussSeidelResult {
    VecX lambda;
    std::vector<char> active;  ///< per row: 0 for a unilateral row left inactive (lambda_true = 0)
    ConstraintSolveReport report;
};

/// Row residual violation of lambda: bilateral |r|, unilateral max(0, -r) if lambda = 0 else |r|,
/// where r = (W lambda + b + c lambda)_i; also counts a negative unilateral lambda as violation.
/// Friction rows are not judged here (friction_violation judges a friction group).
double complementarity_violation(const MatX& W, const VecX& b, const VecX& lambda,
                                 const std::vector<ConstraintKind>& kinds, const VecX& compliance);

/// Solves W lambda + b + C lambda = 0 (bilateral rows) and 0 <= lambda _|_ W lambda + b + C
/// lambda >= 0 (unilateral rows) by projected Gauss-Seidel, one row at a time, from `lambda0`
/// (empty: zero). Converged when the violation and the relative change of lambda are both below
/// their tolerances. Does not throw on non-convergence: see the report. An iteration whose
/// multipliers stop being finite (a divergence) stops there, not converged.
/// `augmentation` (empty: none) gives rho_i >= 0 for unilateral rows whose rho J_i^T J_i was
/// added to K (see constrained_step): their variable is lambda_i = lambda_true + rho_i w_i, and
/// the projection keeps lambda_true >= 0 _|_ w >= 0 (exact for any rho_i where it converges;
/// released rows couple through I - rho W, and the iteration can diverge: constrained_step then
/// solves the rows without the augmentation).
/// Friction rows (`friction_normal`, `friction`: as in ConstraintSet; empty: none) are updated a
/// group at a time: the group's sticking solution (its block of W solved exactly), kept if it
/// lies in the Coulomb disk of radius mu lambda_n (lambda_n the normal row's physical
/// multiplier), else returned radially onto the rim (slipping). They may be augmented like
/// unilateral rows (lambda_t,true = lambda - rho w). With friction rows the active-set polish is
/// not used (its equations are those of frictionless contacts); the group updates converge in
/// about a hundred sweeps on the paper's scenario 2.
GaussSeidelResult projected_gauss_seidel(const MatX& W, const VecX& b,
                                         const std::vector<ConstraintKind>& kinds,
                                         const VecX& compliance, const GaussSeidelOptions& options,
                                         const VecX& lambda0 = {}, const VecX& augmentation = {},
                                         const std::vector<Index>& friction_normal = {},
                                         const VecX& friction = {});

}  // namespace bcid::constraints

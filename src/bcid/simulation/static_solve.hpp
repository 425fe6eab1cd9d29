// Quasi-static Newton solve of f_int(x) + f_ext + J^T lambda = 0 with constraints (method.md).
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/constraints/constraint_solver.hpp>
#include <bcid/core/log.hpp>
#include <bcid/core/types.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/linalg/sparse_solver.hpp>

#include <functional>
#include <string>
#include <vector>

namespace bcid::simulation {

/// Options of the Newton solve.
struct StaticOptions {
    Index max_iterations = 50;
    /// Converged when |f_int + f_ext + J^T lambda|_2 <= relative_tolerance * load, the load being
    /// the sum of the nodal external force magnitudes (the total weight under gravity).
    double relative_tolerance = 1e-10;
    /// Converged also needs every constraint violation below this (m); <= 0: 1e-12 of the
    /// bounding-box diagonal.
    double violation_tolerance = 0.0;
    fem::Tangent tangent = fem::Tangent::Consistent;
    /// Backtracking (Armijo) line search on the merit Pi(u + a dx) - (1 - a) lambda^T g, Pi the
    /// potential energy and g the constraint values, linearised along the step. Off by default:
    /// on the paper's beams the full Newton step converges in fewer iterations.
    bool line_search = false;
    linalg::SparseBackend backend = linalg::default_sparse_backend();
    constraints::ConstraintSolverOptions constraints;
};

/// One Newton iteration's figures.
struct IterationRecord {
    Index iteration = 0;
    double residual = 0.0;       ///< |f_int + f_ext + J^T lambda|_2 before the step (N)
    double violation = 0.0;      ///< max constraint violation before the step (m)
    double step = 0.0;           ///< |dx|_inf of the step taken (m)
    double step_length = 1.0;    ///< line-search factor applied to the Newton step
    Index constraint_iterations = 0;
    bool fell_back_to_rkr = false;  ///< the consistent tangent was not positive definite
};

/// Outcome of solve_static.
struct StaticResult {
    bool converged = false;
    std::string message;          ///< why it did not converge
    Index iterations = 0;         ///< Newton steps taken
    double residual = 0.0;        ///< final |f_int + f_ext + J^T lambda|_2 (N)
    double load = 0.0;            ///< the load the residual is measured against (N)
    double violation = 0.0;       ///< final max constraint violation (m)
    MatX3 positions;              ///< (#V x 3) equilibrium positions (m)
    MatX3 displacements;          ///< (#V x 3) positions - rest positions (m)
    VecX lambda;                  ///< multipliers of the final constraint rows
    constraints::ConstraintSet constraints;  ///< the final constraint rows
    MatX3 constraint_forces;      ///< (#V x 3) J^T lambda (N)
    std::vector<IterationRecord> history;
};

/// Constraint rows as a function of the current positions (#V x 3).
using ConstraintFunction = std::function<constraints::ConstraintSet(const MatX3& positions)>;

/// Newton's method from `initial_positions` (empty: the rest positions); each step is one
/// constrained_step with the tangent of options.tangent (falling back to R K R^T for a step whose
/// consistent tangent is not positive definite). Progress goes to `logger`. Not converging
/// within max_iterations returns converged = false with a message; it does not throw.
StaticResult solve_static(const fem::CorotationalModel& model, const VecX& external_forces,
                          const ConstraintFunction& constraint_rows, const StaticOptions& options,
                          const Logger& logger = {}, const MatX3& initial_positions = {});

/// Largest violation of a constraint set at multipliers lambda: |g| on bilateral rows,
/// max(0, -g) on unilateral rows (plus |g| where lambda > 0), in m.
double max_violation(const constraints::ConstraintSet& set, const VecX& lambda);

}  // namespace bcid::simulation

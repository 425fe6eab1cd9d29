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

namespace bcid::solver {

/// What sets the load scale of the convergence test.
enum class LoadScale { External, Constraint, Elastic };

/// "external forces", "constraint forces", "elastic forces".
std::string to_string(LoadScale scale);

/// Options of the Newton solve.
struct StaticOptions {
    Index max_iterations = 50;
    /// Converged when |f_int + f_ext + J^T lambda|_2 <= relative_tolerance * load, the load scale
    /// being the largest of three sums of nodal force magnitudes: the external forces (the
    /// weight under gravity), the constraint forces J^T lambda and the elastic forces f_int. It
    /// exists with or without gravity. A residual below 1e-14 E d^2 (d the bounding-box
    /// diagonal) is met whatever the scale: a body at rest or moved rigidly has only rounding.
    double relative_tolerance = 1e-10;
    /// Converged also needs every constraint violation below this (m); <= 0: 1e-12 of the
    /// bounding-box diagonal.
    double violation_tolerance = 0.0;
    fem::Tangent tangent = fem::Tangent::Consistent;
    /// The tangent of a step whose consistent tangent is not positive definite: R K R^T (the
    /// default) or the consistent one projected element by element (fem::Tangent::Projected).
    fem::Tangent fallback_tangent = fem::Tangent::RotatedLinear;
    linalg::SparseBackend backend = linalg::default_sparse_backend();
    constraints::ConstraintSolverOptions constraints;
    /// Asked after each iteration's rows are built; true ends the solve there, unconverged,
    /// with the message "stopped" (a caller's own stopping rule). Empty: never.
    std::function<bool()> stop;
    /// When set, each Newton step is globalised by a backtracking line search on the merit
    /// Pi(u) + constraint_merit(x): the strain energy less the work of the external forces plus
    /// the caller's measure of how far x is from meeting its rows (for soft rows of compliance c,
    /// sum g^2 / (2 c), with the rows re-bound at x). Without it, full Newton steps.
    std::function<double(const MatX3& positions)> constraint_merit;
    Index max_backtracks = 8;  ///< halvings of a step before the smallest is taken anyway
    /// Half of a step that undoes the previous one (|dx_k + dx_(k-1)|_inf < 0.1 |dx_k|_inf):
    /// Newton alternating between two states, as a contact row that comes and goes with each
    /// iteration makes it, lands between them instead. The direct simulation sets it; off, the
    /// iterates are those of plain Newton.
    bool halve_reversing_steps = false;
    /// At max_iterations, a residual that fell at each of the last ten iterations by a mean
    /// factor under 0.95 (Newton on a fallback tangent converges linearly) and that would meet
    /// the tolerance within max_iterations more at that rate gets those iterations (once). The
    /// direct simulation sets it; off, max_iterations is a hard cap.
    bool extend_while_converging = false;
    /// The rows' curvature (-lambda H, contacts on curved obstacles) is taken with the last
    /// iteration's multipliers. When a step makes or releases a contact that has curvature, the
    /// step is solved again with its own multipliers in the curvature, up to this many times,
    /// so that its tangent is the one of its own active set (Newton otherwise can cycle, a row
    /// made and released every few steps). The revised step is kept only when the contacts'
    /// active set then holds and it is no longer than the first; else the first stands. 0: the
    /// last multipliers only. The equilibrium is the same either way.
    int curvature_passes = 3;
    /// A step that would invert an element (det F <= 0) from a state with none, or shrink one to
    /// a tenth of its volume or less at once, is halved until it does not (30 halvings at most;
    /// a fraction-to-the-boundary rule). Always so for the neo-Hookean law, whose energy and
    /// stiffness blow up as det F -> 0; for the co-rotational law, which gives an inverted
    /// element a finite energy, only when set (the registration's last attempts: a soft body
    /// folding under its rows on the way to a shape that has no inverted element).
    bool keep_from_inverting = false;
    /// Once the last step is below this fraction of the first, a step left without rows (fixed
    /// nodes only, eliminated) is solved by conjugate gradients preconditioned with the last
    /// factorisation, to a relative residual of min(1e-2, residual / load) (the Newton residual's
    /// own size, so that convergence stays quadratic), and K is factorised only if that does
    /// not converge in a few iterations. 0: K is factorised every iteration.
    double reuse_factor_below = 1e-2;
    /// Steps longer than this fraction of the bounding-box diagonal (|dx|_inf) are shortened to
    /// it (damped Newton steps; the multipliers move by the same fraction), and a step of more
    /// than ten diagonals is then shortened too rather than ending the solve as divergence (the
    /// iteration budget bounds it). 0: full steps.
    double max_step_fraction = 0.0;
    /// The caller's limit on a step: given the positions and extra values where the step starts
    /// and the step (3 per node, then the extra dofs), the fraction of it (0, 1] that may be
    /// taken, applied as max_step_fraction is (the multipliers move by the same fraction). The
    /// direct simulation stops a step that would take a surface point without a contact row into
    /// an obstacle's core where the point reaches the obstacle (simulation::first_core_entry).
    /// Empty: no limit.
    std::function<double(const MatX3& positions, const VecX& extra, const VecX& step)> step_limit;
};

/// One Newton iteration's figures.
struct IterationRecord {
    Index iteration = 0;
    double residual = 0.0;       ///< |f_int + f_ext + J^T lambda|_2 before the step (N)
    double violation = 0.0;      ///< max constraint violation before the step (m)
    double step = 0.0;           ///< |dx|_inf of the step taken (m)
    Index constraint_iterations = 0;
    bool fell_back_to_rkr = false;  ///< the consistent tangent was not positive definite
    /// Times the step was solved again with its own multipliers in the rows' curvature (a
    /// contact made or released by the step), when that step was kept; 0 when the first stood.
    int curvature_passes = 0;
    /// Conjugate-gradient iterations of a step solved with the last factorisation
    /// (StaticOptions::reuse_factor_below); 0: K was factorised.
    Index reused_factor_iterations = 0;
    /// The fraction of the step taken: below 1 where the line search, max_step_fraction,
    /// step_limit, a reversing step's halving or keep_from_inverting shortened it.
    double step_fraction = 1.0;
};

/// Outcome of solve_static.
struct StaticResult {
    bool converged = false;
    std::string message;          ///< why it did not converge
    Index iterations = 0;         ///< Newton steps taken
    double residual = 0.0;        ///< final |f_int + f_ext + J^T lambda|_2 (N)
    double load = 0.0;            ///< the load scale the residual is measured against (N)
    LoadScale load_source = LoadScale::External;  ///< which of the three sums set it
    double violation = 0.0;       ///< final max constraint violation (m)
    MatX3 positions;              ///< (#V x 3) equilibrium positions (m)
    MatX3 displacements;          ///< (#V x 3) positions - rest positions (m)
    double strain_energy = 0.0;   ///< the model's strain energy at `displacements` (J)
    /// Converged under the co-rotational law: each tet's von Mises stress there (Pa), as
    /// CorotationalModel::von_mises_stress gives it (else empty).
    VecX element_von_mises;
    VecX lambda;                  ///< multipliers of the final constraint rows
    constraints::ConstraintSet constraints;  ///< the final constraint rows
    MatX3 constraint_forces;      ///< (#V x 3) J^T lambda on the nodes (N)
    VecX extra;                   ///< final values of the extra dofs (m)
    VecX last_step;               ///< the last Newton step over all dofs (m)
    VecX extra_constraint_forces; ///< J^T lambda on the extra dofs (N)
    constraints::ConstraintSolveReport constraint_report;  ///< of the last constraint solve
    std::vector<IterationRecord> history;
    Index halved_reversing_steps = 0;  ///< steps halved by halve_reversing_steps
    Index limited_steps = 0;           ///< steps shortened by step_limit
};

/// How close a solve came, to compare solves that did not converge: the residual against its load
/// scale (the residual itself where there is no scale), infinity when it is not finite.
double relative_residual(const StaticResult& result);

/// Constraint rows over the 3#V node dofs followed by the extra dofs, as a function of the
/// current positions (#V x 3, m) and extra values.
using ConstraintFunction =
    std::function<constraints::ConstraintSet(const MatX3& positions, const VecX& extra)>;

/// Extra unknowns beside the mesh (rigid-body translations): each has an external force and,
/// having no stiffness of its own, a proximal stiffness k: a Newton step solves
/// k d + f + (J^T lambda) = 0 for it, which is implicit Euler with the velocity reset (dynamic
/// relaxation of the rigid bodies only). At the fixed point d = 0, so the bodies are in static
/// equilibrium: f + J^T lambda = 0. k <= 0 means 1e-3 of the mean diagonal of the mesh stiffness.
struct ExtraDofs {
    VecX initial;
    VecX external_forces;
    VecX proximal_stiffness;
    /// Nodes whose dofs constraint rows may couple with the extra dofs (contact candidates):
    /// the stiffness pattern reserves those couplings, so it stays the same when rows change.
    std::vector<Index> coupled_nodes;
};

/// Newton's method from `initial_positions` (empty: the rest positions); each step is one
/// constrained_step with the tangent of options.tangent (falling back to R K R^T for a step whose
/// consistent tangent is not positive definite). Progress goes to `logger`. Not converging
/// within max_iterations returns converged = false with a message; it throws bcid::Error only
/// for initial positions of another node count or not finite.
StaticResult solve_static(const fem::CorotationalModel& model, const VecX& external_forces,
                          const ConstraintFunction& constraint_rows, const StaticOptions& options,
                          const Logger& logger = {}, const MatX3& initial_positions = {},
                          const ExtraDofs& extra = {});

/// Largest violation of a constraint set at multipliers lambda: |g| on bilateral rows,
/// max(0, -g) on unilateral rows (plus |g| where lambda > 0), in m.
double max_violation(const constraints::ConstraintSet& set, const VecX& lambda);

}  // namespace bcid::solver

// Step 5 of the registration pipeline: the method's rows, from the approach's state, to full
// convergence, re-bound until the bindings freeze; where full Newton steps do not converge, the
// same with damped steps; and, where a load cannot be taken at once, the same rows with the load
// ramped from none.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/registration/row_builder.hpp>
#include <bcid/solver/static_solve.hpp>

namespace bcid::registration {

/// Options of the exact rows.
struct ExactRowsOptions {
    double compliance = 0.0;      ///< of each row (m/N): 0 for exact rows, else compliant or penalty springs
    bool mesh_to_target = false;  ///< the FE surface nodes slide onto the target (else the control points onto the FE surface)
    double settled = 0.0;         ///< every row met to this (m): the bindings freeze (FreezingRows)
    double creep = 0.0;           ///< steps below this (m) for five iterations: they freeze
    Index rebinding_budget = 1;   ///< re-bindings before they freeze
    /// When the full load does not converge at once and this is positive, the load is ramped
    /// from none in this many equal steps, each from the last (an increment that fails halved
    /// at most `max_halvings` times), then taken once more in full, bound afresh.
    Index load_steps = 0;
    Index max_halvings = 4;
    /// When the full load does not converge with full Newton steps and this is positive, the
    /// rows run again from `from` with every step shortened to this fraction of the bounding-box
    /// diagonal (solver::StaticOptions::max_step_fraction), before any load ramp: a soft body
    /// that slides along rows holding only its normal motion overshoots by metres with full
    /// steps (the exact rows start where the approach settled, so long steps are that overshoot).
    double damped_step_fraction = 0.0;
    solver::StaticOptions solver;  ///< Newton options of each solve
};

/// What the exact rows did.
struct ExactRowsResult {
    /// The solve that converged, or, when none did, the first one (the full load at once) or
    /// its damped repeat, whichever came closer (residual against its load scale).
    solver::StaticResult solve;
    bool load_ramped = false;  ///< converged through the ramp
    bool damped = false;       ///< converged with damped steps (damped_step_fraction)
};

/// The exact rows under `load` (3#V, N) from `from` (#V x 3, m). Only the final full-load solve
/// counts, converged or not: its binding is the one `rows` holds afterwards and the forces are
/// read on.
ExactRowsResult solve_exact_rows(const fem::CorotationalModel& model, const VecX& load, RowBuilder& rows,
                                 const MatX3& from, const ExactRowsOptions& options, const Logger& logger);

}  // namespace bcid::registration

// The exact rows and their load ramp.
#include <bcid/registration/exact_rows.hpp>

#include <bcid/registration/rebinding.hpp>
#include <bcid/solver/continuation.hpp>

#include <utility>

namespace bcid::registration {

namespace {

// One solve of the rows under `load` from `from`, re-bound until the bindings freeze.
solver::StaticResult solve_once(const fem::CorotationalModel& model, const VecX& load, RowBuilder& rows,
                                const MatX3& from, const ExactRowsOptions& options, const Logger& logger) {
    const double c = options.compliance;
    FreezingRows exact_rows(
        [&](const MatX3& x, const VecX&) { return options.mesh_to_target ? rows.mesh_to_target(x, c) : rows.covered(x, c); },
        options.settled, options.creep, options.rebinding_budget, "exact", logger);
    return solver::solve_static(
        model, load, [&](const MatX3& x, const VecX& e) { return exact_rows(x, e); }, options.solver, logger, from);
}

}  // namespace

ExactRowsResult solve_exact_rows(const fem::CorotationalModel& model, const VecX& load, RowBuilder& rows,
                                 const MatX3& from, const ExactRowsOptions& options, const Logger& logger) {
    ExactRowsResult out;
    out.solve = solve_once(model, load, rows, from, options, logger);
    if (!out.solve.converged && options.damped_step_fraction > 0.0) {
        logger.info("exact rows: again from the approach with damped steps (at most {:.3g} of the body's size "
                    "each), after {}", options.damped_step_fraction, out.solve.message);
        ExactRowsOptions damped = options;
        damped.solver.max_step_fraction = options.damped_step_fraction;
        solver::StaticResult again = solve_once(model, load, rows, from, damped, logger);
        if (again.converged) {
            again.iterations += out.solve.iterations;
            out.solve = std::move(again);
            out.damped = true;
            return out;
        }
        logger.info("exact rows: the damped steps did not converge either ({})", again.message);
        // The closer of the two is the one reported (and the damped one's binding is the one the
        // rows hold now).
        if (solver::relative_residual(again) < solver::relative_residual(out.solve)) {
            again.iterations += out.solve.iterations;
            out.solve = std::move(again);
        }
    }
    if (out.solve.converged || options.load_steps <= 0) return out;

    // A load the rows cannot take at once (a soft organ sagging by half its height): ramped
    // from none in equal steps, each from the last.
    logger.info("exact rows: the load ramped in {} steps from the approach", options.load_steps);
    solver::ContinuationOptions ramp;
    ramp.steps = options.load_steps;
    ramp.max_halvings = options.max_halvings;
    ramp.name = "exact rows' load step";
    const solver::LoadSolve stage = [&](double t, const MatX3& stage_from, const VecX&) {
        return solve_once(model, t * load, rows, stage_from, options, logger);
    };
    const solver::ContinuationResult path = solver::solve_continuation(stage, from, VecX(), ramp, logger);
    if (!path.converged) {
        logger.info("exact rows: the ramped load did not converge either ({})", path.message);
        return out;
    }
    // The last step's bindings froze where its state began; from its solution, bound afresh, the
    // full load once more, so that the points lie on the surface and not only on the tangent
    // planes of bindings that slid. Only that solve counts: its binding is the one the rows hold
    // afterwards, which the forces are read on.
    solver::StaticResult again = solve_once(model, load, rows, path.positions, options, logger);
    if (!again.converged) {
        logger.info("exact rows: the ramped load converged, but not the full load bound afresh from there ({})",
                    again.message);
        return out;
    }
    again.iterations += out.solve.iterations + path.total_iterations;
    out.solve = std::move(again);
    out.load_ramped = true;
    return out;
}

}  // namespace bcid::registration

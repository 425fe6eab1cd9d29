// Adaptive load stepping.
#include <bcid/solver/continuation.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::solver {

ContinuationResult solve_continuation(const LoadSolve& solve, const MatX3& start_positions,
                                      const VecX& start_extra, const ContinuationOptions& options,
                                      const Logger& logger,
                                      const std::function<void(double, const StaticResult&)>& accepted) {
    BCID_ASSERT(options.steps >= 1, "at least one load step");
    ContinuationResult out;
    const double nominal = 1.0 / static_cast<double>(options.steps);
    double increment = nominal;
    MatX3 positions = start_positions;
    VecX extra = start_extra;
    Index halvings = 0, successes = 0;
    // Load factors are kept on the grid of the nominal increment halved, so that t = 1 is hit
    // exactly (no rounding drift over many increments).
    while (out.load_factor < 1.0) {
        const double t = std::min(1.0, out.load_factor + increment);
        const bool last = t >= 1.0 - 1e-12 * nominal;
        const double aim = last ? 1.0 : t;
        if (options.steps > 1 || halvings > 0)
            logger.info("load step {}: load factor {:.4g}", out.accepted_steps + 1, aim);
        StaticResult r = solve(aim, positions, extra);
        out.total_iterations += r.iterations;
        out.attempts.push_back({aim, r.iterations, r.converged});
        if (r.converged) {
            out.load_factor = aim;
            ++out.accepted_steps;
            halvings = 0;
            positions = r.positions;
            extra = r.extra;
            if (accepted) accepted(aim, r);
            out.last = std::move(r);
            if (++successes >= 2 && increment < nominal) {
                increment = std::min(nominal, 2.0 * increment);
                successes = 0;
            }
            continue;
        }
        successes = 0;
        if (halvings >= options.max_halvings) {
            out.message = fmt::format("the load step to load factor {:.4g} did not converge after {} "
                                      "halvings of its increment (last accepted load factor {:.4g}): {}",
                                      aim, halvings, out.load_factor, r.message);
            out.last = std::move(r);
            return out;
        }
        ++halvings;
        increment *= 0.5;
        logger.info("load step to load factor {:.4g} did not converge ({}); increment halved to {:.4g}",
                    aim, r.message, increment);
    }
    out.converged = true;
    return out;
}

}  // namespace bcid::solver

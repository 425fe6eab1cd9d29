// Adaptive load stepping.
#include <bcid/solver/continuation.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::solver {

ContinuationResult solve_continuation(const LoadSolve& solve, const MatX3& start_positions,
                                      const VecX& start_extra, const ContinuationOptions& options,
                                      const Logger& logger,
                                      const std::function<void(double, const StaticResult&)>& accepted) {
    BCID_ASSERT(options.steps >= 1, "at least one load step");
    BCID_ASSERT(options.start_halvings >= 0 && options.start_halvings <= options.max_halvings,
                "the halvings to start from are within the budget");
    ContinuationResult out;
    const double nominal = 1.0 / static_cast<double>(options.steps);
    double increment = std::ldexp(nominal, -static_cast<int>(options.start_halvings));
    MatX3 positions = start_positions;
    VecX extra = start_extra;
    Index halvings = options.start_halvings, successes = 0;
    // Load factors are kept on the grid of the nominal increment halved, so that t = 1 is hit
    // exactly (no rounding drift over many increments).
    while (out.load_factor < 1.0) {
        const double t = std::min(1.0, out.load_factor + increment);
        const bool last = t >= 1.0 - 1e-12 * nominal;
        const double aim = last ? 1.0 : t;
        if (options.steps > 1 || halvings > 0)
            logger.info("{} {}: load factor {:.4g}", options.name, out.accepted_steps + 1, aim);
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
            out.positions = positions;
            out.extra = extra;
            out.message = fmt::format("the {} to load factor {:.4g} did not converge after {} "
                                      "halvings of its increment (last accepted load factor {:.4g}): {}",
                                      options.name, aim, halvings, out.load_factor, r.message);
            out.last = std::move(r);
            return out;
        }
        ++halvings;
        increment *= 0.5;
        logger.info("{} to load factor {:.4g} did not converge ({}); increment halved to {:.4g}", options.name,
                    aim, r.message, increment);
    }
    out.converged = true;
    out.positions = positions;
    out.extra = extra;
    return out;
}

}  // namespace bcid::solver

// Adaptive load stepping.
#include <bcid/solver/continuation.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace bcid::solver {

namespace {
// A load factor with the significant digits its increment needs: four down to increments of
// 1e-3, more below (an increment halved to 1e-13 named the factor aimed at and the last one
// accepted as the same "0.8176").
std::string factor_text(double t, double increment) {
    const double digits = std::ceil(-std::log10(std::max(increment, 1e-17))) + 1.0;
    return fmt::format("{:.{}g}", t, static_cast<int>(std::clamp(digits, 4.0, 17.0)));
}
}  // namespace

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
            logger.info("{} {}: load factor {}", options.name, out.accepted_steps + 1, factor_text(aim, increment));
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
        if (halvings >= options.max_halvings || increment <= options.min_increment) {
            out.positions = positions;
            out.extra = extra;
            const std::string why = halvings >= options.max_halvings
                                        ? fmt::format("after {} halvings of its increment", halvings)
                                        : fmt::format("at the smallest increment, {:.4g}", increment);
            out.message = fmt::format("the {} to load factor {} did not converge {} (last accepted load factor {}): {}",
                                      options.name, factor_text(aim, increment), why,
                                      factor_text(out.load_factor, increment), r.message);
            out.last = std::move(r);
            return out;
        }
        ++halvings;
        increment *= 0.5;
        logger.info("{} to load factor {} did not converge ({}); increment halved to {:.4g}", options.name,
                    factor_text(aim, 2.0 * increment), r.message, increment);
    }
    out.converged = true;
    out.positions = positions;
    out.extra = extra;
    return out;
}

}  // namespace bcid::solver

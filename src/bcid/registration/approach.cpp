// The approach phase and its stiffness continuation.
#include <bcid/registration/approach.hpp>

#include <bcid/core/error.hpp>
#include <bcid/registration/rebinding.hpp>

#include <cmath>

namespace bcid::registration {

namespace {
// The direct approach (the body as it is) that uses its whole budget has settled when all its
// nodes but a few cycle: on a fine mesh a few corner nodes' bindings alternate between the faces
// that meet there without a period, which the exact rows' frozen bindings absorb (the 100k beam:
// at most 37 of 19456 nodes after its 38th iteration).
constexpr double kWanderingShare = 0.005;
}  // namespace

ApproachResult run_approach(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                            const MatX3& start, const ApproachOptions& options, const Logger& logger) {
    BCID_ASSERT(options.stages != ApproachStages::Continuation || options.max_stiffness_decades > 0.0,
                "a continuation alone needs stiffness decades");
    ApproachResult out;
    bool first = options.stages != ApproachStages::Continuation;
    // At load factor t the body is s = 10^(decades (1 - t)) times stiffer: rows of compliance
    // s c and gravity g / s have the same equilibrium as a body of s E under c and g. t = 1 is
    // the approach itself, tried first.
    const solver::LoadSolve stage = [&](double t, const MatX3& from, const VecX&) {
        const double s = std::pow(10.0, options.max_stiffness_decades * (1.0 - t));
        const double c = s * options.compliance;
        StateHistory history;
        bool cycles = false;
        Index wandering = 0;
        solver::StaticOptions o = options.solver;
        o.stop = [&]() { return cycles; };
        if (options.line_search) o.constraint_merit = [&](const MatX3& x) { return rows.approach_merit(x, c); };
        const bool direct = first;
        if (!first || t < 1.0)
            logger.info("approach with the body {:.3g} times stiffer (rows of compliance {:.3e} m/N)", s, c);
        first = false;
        solver::StaticResult r = solver::solve_static(
            model, gravity / s,
            [&](const MatX3& x, const VecX&) {
                const StateHistory::Visit visit = history.add(x);
                cycles = cycles || visit.cycles;
                wandering = visit.wandering;
                return rows.mesh_to_target(x, c);
            },
            o, logger, from);
        out.iterations += r.iterations;
        // Ending because re-binding cycles is settling: more iterations would not bring it closer.
        if (cycles) {
            logger.info("approach: re-binding cycles; ended after {} iterations", r.iterations);
            r.converged = true;
        }
        if (!r.converged && direct && options.accept_wandering && r.iterations == o.max_iterations &&
            static_cast<double>(wandering) <= kWanderingShare * static_cast<double>(start.rows())) {
            logger.info("approach: all nodes but {} cycle after {} iterations: settled", wandering, r.iterations);
            r.converged = true;
            out.wandering = true;
        }
        if (!r.converged && r.message.empty()) r.message = "the approach did not settle";
        return r;
    };
    solver::ContinuationOptions continuation;
    continuation.steps = 1;
    continuation.name = "approach stage";
    continuation.max_halvings =
        options.max_stiffness_decades > 0.0 && options.stages != ApproachStages::Direct ? options.max_halvings : 0;
    continuation.start_halvings = options.stages == ApproachStages::Continuation ? 1 : 0;
    const solver::ContinuationResult path = solver::solve_continuation(stage, start, VecX(), continuation, logger);
    out.stages = path.accepted_steps;
    out.settled = path.converged;
    if (!path.attempts.empty()) {
        for (const auto& a : path.attempts)
            if (a.converged) {
                out.stiffness_factor = std::pow(10.0, options.max_stiffness_decades * (1.0 - a.load_factor));
                break;
            }
    }
    out.solve = path.last;
    if (!path.converged) {
        if (options.stages == ApproachStages::Direct)
            logger.info("approach: the direct approach did not settle ({})", path.last.message);
        else
            logger.info("approach: did not settle ({}); the exact rows start from where it ended", path.message);
        out.solve.positions = path.positions;
    }
    return out;
}

}  // namespace bcid::registration

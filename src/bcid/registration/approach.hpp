// The approach phase: the FE surface nodes slide onto the target on soft rows, re-bound every
// Newton iteration, until re-binding settles; globalised by a continuation on the body's
// stiffness (a stiffer body first, whose rows barely deform it, then softer) when the direct
// approach does not settle.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/registration/row_builder.hpp>
#include <bcid/solver/continuation.hpp>
#include <bcid/solver/static_solve.hpp>

namespace bcid::registration {

/// Which stages an approach runs.
enum class ApproachStages {
    Both,          ///< the direct approach, then the continuation if it does not settle
    Direct,        ///< the direct approach alone (the body as it is, load factor 1)
    Continuation,  ///< the continuation alone, for a start whose direct approach was tried before
};

/// Options of the approach.
struct ApproachOptions {
    double compliance = 0.0;   ///< compliance of its rows at the end (m/N)
    /// The continuation makes the body up to 10^max_stiffness_decades stiffer than it is (it
    /// divides the rows' stiffness and gravity by that factor, which is the same equilibrium),
    /// and only when the direct approach does not settle: 0 disables it.
    double max_stiffness_decades = 4.0;
    Index max_halvings = 3;     ///< how far the continuation backs off (see solve_continuation)
    ApproachStages stages = ApproachStages::Both;
    bool line_search = false;   ///< backtracking on the energy plus the rows' spring energy
    /// The direct approach that spends its budget has settled when all its nodes but
    /// kWanderingShare of them cycle (approach.cpp); off: only when the whole state cycles.
    bool accept_wandering = true;
    solver::StaticOptions solver;  ///< Newton options of each stage
};

/// What the approach did.
struct ApproachResult {
    solver::StaticResult solve;      ///< the last accepted stage (its state starts the exact rows)
    Index iterations = 0;            ///< Newton iterations over every stage and attempt
    Index stages = 0;                ///< accepted stages (1: the direct approach settled)
    bool settled = false;            ///< the last stage settled (converged or cycling)
    double stiffness_factor = 1.0;   ///< how much stiffer the body was at its first accepted stage
    bool wandering = false;          ///< settled with a few nodes wandering (accept_wandering)
};

/// Runs the approach from `start` (#V x 3, m) under external forces `gravity` (3#V, N).
ApproachResult run_approach(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                            const MatX3& start, const ApproachOptions& options, const Logger& logger);

}  // namespace bcid::registration

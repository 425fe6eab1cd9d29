// Continuation along a load path: the problem is solved at load factors 0 < t_1 < ... < 1, each
// from the last equilibrium, with an increment that is halved when a solve fails and grows back
// after successes (the load stepping of FEBio and SOFA users).
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/solver/static_solve.hpp>

#include <functional>
#include <string>
#include <vector>

namespace bcid::solver {

/// Options of the continuation.
struct ContinuationOptions {
    Index steps = 1;         ///< equal increments of the load factor to start with (>= 1)
    Index max_halvings = 6;  ///< a failed increment is halved at most this many times in a row
    /// Start as if the nominal increment had already failed this many times (increment halved
    /// as often, counted against max_halvings): for a caller that tried it itself.
    Index start_halvings = 0;
    /// An increment that fails at this size or below is not halved again, whatever succeeded
    /// before it (0: no floor). Without one, an increment halved after each success may creep
    /// towards a limit point in ever smaller steps without end.
    double min_increment = 0.0;
    std::string name = "load step";  ///< what an increment is called in messages

};

/// One attempted increment.
struct ContinuationRecord {
    double load_factor = 0.0;  ///< the load factor t aimed at
    Index iterations = 0;      ///< Newton iterations of its solve
    bool converged = false;
};

/// Outcome of the continuation.
struct ContinuationResult {
    /// The solve at the last accepted load factor, or of the increment that failed last.
    StaticResult last;
    std::vector<ContinuationRecord> attempts;  ///< every solve, in order
    double load_factor = 0.0;                  ///< the last accepted load factor t
    MatX3 positions;                           ///< (#V x 3) the state there (the start if none, m)
    VecX extra;                                ///< and its extra dofs
    Index accepted_steps = 0;
    Index total_iterations = 0;                ///< Newton iterations over every attempt
    bool converged = false;                    ///< t = 1 was reached and converged
    std::string message;                       ///< why not, when not
};

/// Solves the problem at load factor t from a state (positions #V x 3 in m, extra dofs).
using LoadSolve = std::function<StaticResult(double t, const MatX3& from_positions, const VecX& from_extra)>;

/// Runs `solve` along t = 1/steps, 2/steps, ..., 1 from (start_positions, start_extra). A solve
/// that does not converge is retried from the last equilibrium with half the increment (at most
/// max_halvings times in a row, and not once it is min_increment or less); after two successes in
/// a row the increment doubles again (up to 1/steps). `accepted(t, result)` is called after each accepted increment, so that a caller can
/// commit history-dependent state (friction anchors) that a failed attempt must not change.
ContinuationResult solve_continuation(const LoadSolve& solve, const MatX3& start_positions,
                                      const VecX& start_extra, const ContinuationOptions& options,
                                      const Logger& logger = {},
                                      const std::function<void(double, const StaticResult&)>& accepted = {});

}  // namespace bcid::solver

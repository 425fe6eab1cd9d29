// The order of a registration's attempts, cheapest first: the direct approach from each start,
// then the stiffness continuation from the starts whose direct approach did not settle, the
// direct approach again with a longer budget from the starts whose first one spent its budget,
// every start's attempts kept from inverting elements, and last the longer budget for the others.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/registration/approach.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace bcid::registration {

/// One attempt: an approach from a start, then (if it settles) the exact rows.
struct Attempt {
    size_t start = 0;                              ///< index of the start
    ApproachStages stages = ApproachStages::Both;  ///< what its approach runs
    bool accept_wandering = true;                  ///< see ApproachOptions::accept_wandering
    Index earlier_iterations = 0;                  ///< of this start's direct approach, tried before
    Index budget_factor = 1;                       ///< its approach's Newton budget, in solver budgets
    bool keep_from_inverting = false;              ///< solver::StaticOptions::keep_from_inverting
};

/// The last attempts' approach budget, in solver budgets (AttemptPlan).
inline constexpr Index kLongApproachBudget = 4;

/// Which attempt comes next, given what the earlier ones did. With the continuation, each start's
/// direct approach (about a tenth of a continuation's cost) is tried before any continuation:
/// a start that turns out poor costs one direct approach, not a whole continuation. A start
/// whose direct approach did not settle, or settled with wandering nodes that the exact rows did
/// not absorb, is tried again with the continuation, after every start's direct approach.
/// Without it, a start whose wandering approach the exact rows did not absorb is tried again at
/// once, settled only by a cycle of every node. When all of those have failed, each start's
/// direct approach runs once more with kLongApproachBudget times the budget: an approach whose
/// nodes must travel further than the budget's steps at the correction limit allow (a large
/// bend seen from one side) settles only then, and a registration that has converged before
/// never reaches these attempts, so its result is the same. Last, when those fail too, each
/// start's attempts again (direct approach, then the continuation where it does not settle) with
/// Newton steps kept from inverting elements: a soft organ that folds elements through zero
/// volume under its rows, as the co-rotational law lets it, stalls in a state that the target's
/// shape does not have. Those last attempts take first the starts whose first attempt's approach
/// settled within its budget (the others keep their order), each with its continuation at once
/// when its direct approach does not settle; such a start's long-budget attempt, whose approach
/// would repeat that one, comes after them, last.
class AttemptPlan {
public:
    AttemptPlan(size_t starts, bool continuation);

    /// The next attempt, or none when every attempt has run.
    std::optional<Attempt> next();
    /// What the current attempt's approach did; true when its exact rows are to run (false: the
    /// direct approach did not settle, and the continuation will try again).
    bool approached(const ApproachResult& result);
    /// The current attempt's exact rows did not converge.
    void exact_failed(const ApproachResult& result);
    /// Attempts begun so far.
    Index begun() const { return static_cast<Index>(m_next); }

private:
    std::vector<Attempt> m_attempts;
    size_t m_starts = 0;
    size_t m_next = 0;         ///< index of the attempt after the current one
    bool m_long_added = false;  ///< the long-budget attempts are in m_attempts
    bool m_guarded_added = false;  ///< the attempts kept from inverting elements are in m_attempts
    bool m_late_long_added = false;  ///< the long-budget attempts of m_settled_first starts are in m_attempts
    bool m_continuation = false;
    std::vector<char> m_settled_first;  ///< per start: its first attempt's approach settled within its budget
};

}  // namespace bcid::registration

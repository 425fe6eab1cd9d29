// Re-binding control: recognising bindings that only cycle or creep, and freezing them so that
// Newton finishes on rows that no longer change ("bindings at rest").
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/core/log.hpp>
#include <bcid/core/types.hpp>
#include <bcid/solver/static_solve.hpp>

#include <optional>
#include <string>
#include <vector>

namespace bcid::registration {

/// The last four states of an iteration, to recognise re-binding that only cycles: the state
/// comes back to within a tenth of the last step of where it was two to four steps before.
class StateHistory {
public:
    struct Visit {
        std::optional<double> step;  ///< |x - previous|_inf (m), none for the first state
        bool cycles = false;
        /// Nodes not back within a tenth of the step of one of their positions two to four
        /// states before (each node with its own period); all of them before the third state.
        Index wandering = 0;
    };
    /// Records positions x (#V x 3, m) and says how it relates to the states before.
    Visit add(const MatX3& x);

private:
    std::vector<MatX3> m_states;
};

/// Wraps a re-binding rows function. Once re-binding only flips between equivalent matches
/// (the positions come back to where they were two to four iterations ago), keeps the state
/// creeping by tiny steps (below `creep` m for five iterations), has had `budget` re-bindings,
/// or every row is met to `settled` (m), the bindings are frozen: each row keeps its points,
/// weights and normal, so it is linear in x (g = g0 + J x) and Newton finishes without flips.
class FreezingRows {
public:
    FreezingRows(solver::ConstraintFunction rows, double settled, double creep, Index budget,
                 std::string phase, const Logger& logger);

    /// The rows at positions x (#V x 3, m) and the extra dofs.
    constraints::ConstraintSet operator()(const MatX3& x, const VecX& extra);

    /// True once the bindings are frozen.
    [[nodiscard]] bool frozen() const { return m_frozen.has_value(); }

private:
    solver::ConstraintFunction m_rows;
    double m_settled;
    double m_creep;
    Index m_budget;
    Index m_creeping = 0;
    Index m_bindings = 0;
    std::string m_phase;
    const Logger& m_logger;
    StateHistory m_history;
    std::optional<constraints::ConstraintSet> m_frozen;
    VecX m_offset;
};

}  // namespace bcid::registration

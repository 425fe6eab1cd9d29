// The order of a registration's attempts.
#include <bcid/registration/attempt_plan.hpp>

#include <bcid/core/error.hpp>

namespace bcid::registration {

AttemptPlan::AttemptPlan(size_t starts, bool continuation)
    : m_starts(starts), m_continuation(continuation), m_settled_first(starts, 0) {
    for (size_t s = 0; s < starts; ++s)
        m_attempts.push_back({s, continuation ? ApproachStages::Direct : ApproachStages::Both, true, 0, 1});
}

std::optional<Attempt> AttemptPlan::next() {
    // The long budget for the starts whose first approach spent its budget; one that settled
    // within it would repeat that approach bit for bit, and its attempt differs only by its
    // exact rows' damped steps and load ramp: it comes last.
    if (m_next >= m_attempts.size() && !m_long_added) {
        m_long_added = true;
        for (size_t s = 0; s < m_starts; ++s)
            if (!m_settled_first[s]) m_attempts.push_back({s, ApproachStages::Direct, true, 0, kLongApproachBudget});
    }
    if (m_next >= m_attempts.size() && !m_guarded_added) {
        m_guarded_added = true;
        // The starts whose first direct approach settled first: the case that needs these
        // attempts (the wedge liver) converges from such a start, and the continuation of one
        // whose direct approach did not settle costs most (34 of its 80 s there).
        for (const bool settled : {true, false})
            for (size_t s = 0; s < m_starts; ++s)
                if ((m_settled_first[s] != 0) == settled)
                    m_attempts.push_back(
                        {s, m_continuation ? ApproachStages::Direct : ApproachStages::Both, true, 0, 1, true});
    }
    if (m_next >= m_attempts.size() && !m_late_long_added) {
        m_late_long_added = true;
        for (size_t s = 0; s < m_starts; ++s)
            if (m_settled_first[s]) m_attempts.push_back({s, ApproachStages::Direct, true, 0, kLongApproachBudget});
    }
    if (m_next >= m_attempts.size()) return std::nullopt;
    return m_attempts[m_next++];
}

bool AttemptPlan::approached(const ApproachResult& result) {
    BCID_ASSERT(m_next > 0, "an attempt is under way");
    const Attempt current = m_attempts[m_next - 1];
    const bool first = current.budget_factor == 1 && !current.keep_from_inverting &&
                       current.stages != ApproachStages::Continuation && current.accept_wandering;
    if (first && result.settled && !result.wandering) m_settled_first[current.start] = 1;
    if (current.stages != ApproachStages::Direct) return true;
    if (current.budget_factor == 1 && (!result.settled || result.wandering)) {
        const Attempt continuation{current.start, ApproachStages::Continuation, true, result.iterations, 1,
                                   current.keep_from_inverting};
        // Kept from inverting, a start whose first approach settled gets its continuation at
        // once, before the other starts' attempts (case e converges there).
        if (current.keep_from_inverting && m_settled_first[current.start])
            m_attempts.insert(m_attempts.begin() + static_cast<std::ptrdiff_t>(m_next), continuation);
        else
            m_attempts.push_back(continuation);
    }
    return result.settled;
}

void AttemptPlan::exact_failed(const ApproachResult& result) {
    BCID_ASSERT(m_next > 0, "an attempt is under way");
    const Attempt current = m_attempts[m_next - 1];
    if (current.stages == ApproachStages::Both && current.accept_wandering && result.wandering)
        m_attempts.insert(m_attempts.begin() + static_cast<std::ptrdiff_t>(m_next),
                          {current.start, ApproachStages::Both, false, 0, 1, current.keep_from_inverting});
}

}  // namespace bcid::registration

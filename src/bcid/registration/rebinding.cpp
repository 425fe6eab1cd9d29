// Cycle detection and frozen bindings.
#include <bcid/registration/rebinding.hpp>

#include <limits>

namespace bcid::registration {

StateHistory::Visit StateHistory::add(const MatX3& x) {
    Visit v;
    if (!m_states.empty()) {
        v.step = (x - m_states.back()).cwiseAbs().maxCoeff();
        for (size_t j = 2; j <= m_states.size(); ++j)
            v.cycles = v.cycles || (x - m_states[m_states.size() - j]).cwiseAbs().maxCoeff() < 0.1 * *v.step;
        VecX nearest = VecX::Constant(x.rows(), std::numeric_limits<double>::infinity());
        for (size_t j = 2; j <= m_states.size(); ++j)
            nearest = nearest.cwiseMin((x - m_states[m_states.size() - j]).cwiseAbs().rowwise().maxCoeff());
        v.wandering = (nearest.array() >= 0.1 * *v.step).count();
    } else {
        v.wandering = x.rows();
    }
    m_states.push_back(x);
    if (m_states.size() > 4) m_states.erase(m_states.begin());
    return v;
}

FreezingRows::FreezingRows(solver::ConstraintFunction rows, double settled, double creep, Index budget,
                           std::string phase, const Logger& logger)
    : m_rows(std::move(rows)), m_settled(settled), m_creep(creep), m_budget(budget),
      m_phase(std::move(phase)), m_logger(logger) {}

constraints::ConstraintSet FreezingRows::operator()(const MatX3& x, const VecX& extra) {
    if (m_frozen) {
        constraints::ConstraintSet set = *m_frozen;
        set.violation = m_offset + set.jacobian * flat(x);
        return set;
    }
    constraints::ConstraintSet set = m_rows(x, extra);
    const bool settled = set.size() > 0 && set.violation.cwiseAbs().maxCoeff() < m_settled;
    const StateHistory::Visit visit = m_history.add(x);
    // Or creeping: re-binding keeps the state moving by tiny steps without settling.
    if (visit.step) m_creeping = *visit.step < m_creep ? m_creeping + 1 : 0;
    const bool creeping = m_creeping >= 5;
    const bool spent = ++m_bindings >= m_budget;
    if (settled || visit.cycles || creeping || spent) {
        m_frozen = set;
        m_offset = set.violation - set.jacobian * flat(x);
        m_logger.info("{}: bindings frozen ({})", m_phase,
                      settled        ? "rows met"
                      : visit.cycles ? "re-binding cycles"
                      : creeping     ? "re-binding creeps"
                                     : fmt::format("after {} re-bindings", m_bindings));
    }
    return set;
}

}  // namespace bcid::registration

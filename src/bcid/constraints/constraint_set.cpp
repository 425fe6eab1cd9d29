// Assembly of constraint rows.
#include <bcid/constraints/constraint_set.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::constraints {

Index ConstraintSetBuilder::add_row(const std::vector<std::pair<Index, double>>& entries,
                                    double violation, ConstraintKind kind, double compliance) {
    const Index row = size();
    for (const auto& [dof, weight] : entries) {
        BCID_ASSERT(dof >= 0 && dof < m_num_dofs, "constraint dof out of range");
        if (weight != 0.0) m_triplets.emplace_back(static_cast<int>(row), static_cast<int>(dof), weight);
    }
    m_violation.push_back(violation);
    m_kinds.push_back(kind);
    m_compliance.push_back(compliance);
    if (!m_friction_normal.empty()) {
        m_friction_normal.push_back(-1);
        m_friction.push_back(0.0);
    }
    return row;
}

Index ConstraintSetBuilder::add_friction_row(const std::vector<std::pair<Index, double>>& entries,
                                             double violation, Index normal_row, double mu) {
    BCID_ASSERT(normal_row >= 0 && normal_row < size() &&
                    m_kinds[static_cast<size_t>(normal_row)] == ConstraintKind::Unilateral,
                "a friction row needs an earlier unilateral normal row");
    BCID_ASSERT(mu >= 0.0, "friction coefficient must be non-negative");
    if (m_friction_normal.empty()) {
        m_friction_normal.assign(static_cast<size_t>(size()), -1);
        m_friction.assign(static_cast<size_t>(size()), 0.0);
    }
    const Index row = add_row(entries, violation, ConstraintKind::Friction);
    m_friction_normal.back() = normal_row;
    m_friction.back() = mu;
    return row;
}

Index friction_group_end(const std::vector<ConstraintKind>& kinds, const std::vector<Index>& friction_normal,
                         Index first) {
    const Index m = static_cast<Index>(kinds.size());
    Index last = first;
    while (last + 1 < m && kinds[static_cast<size_t>(last + 1)] == ConstraintKind::Friction &&
           friction_normal[static_cast<size_t>(last + 1)] == friction_normal[static_cast<size_t>(first)])
        ++last;
    return last;
}

Index ConstraintSet::friction_group_end(Index first) const {
    return constraints::friction_group_end(kinds, friction_normal, first);
}

double friction_violation(const VecX& lambda_t, double bound, const VecX& w, double force_tolerance) {
    const double norm = lambda_t.norm();
    if (norm <= force_tolerance && bound <= force_tolerance) return 0.0;  // unloaded
    if (norm < bound * (1.0 - 1e-9)) return w.cwiseAbs().maxCoeff();  // sticks
    if (norm == 0.0) return 0.0;                                       // open contact
    // Slips: w must point along -lambda_t.
    const VecX d = lambda_t / norm;
    const double along = w.dot(d);
    return std::max((w - along * d).cwiseAbs().maxCoeff(), std::max(0.0, along));
}

Index ConstraintSetBuilder::add_node_row(Index node, const Vec3& direction, double violation,
                                         ConstraintKind kind, double compliance) {
    return add_row({{3 * node, direction.x()}, {3 * node + 1, direction.y()},
                    {3 * node + 2, direction.z()}},
                   violation, kind, compliance);
}

ConstraintSet ConstraintSetBuilder::build() const {
    ConstraintSet set;
    set.jacobian.resize(size(), m_num_dofs);
    set.jacobian.setFromTriplets(m_triplets.begin(), m_triplets.end());
    set.violation = Eigen::Map<const VecX>(m_violation.data(), size());
    set.kinds = m_kinds;
    set.compliance = Eigen::Map<const VecX>(m_compliance.data(), size());
    set.friction_normal = m_friction_normal;
    set.curvature = m_curvature;
    if (!m_friction.empty()) set.friction = Eigen::Map<const VecX>(m_friction.data(), size());
    return set;
}

ConstraintSet select_rows(const ConstraintSet& set, const std::vector<char>& keep) {
    BCID_ASSERT(static_cast<Index>(keep.size()) == set.size(), "one keep flag per row");
    std::vector<Index> new_index(keep.size(), -1);
    Index m = 0;
    for (size_t i = 0; i < keep.size(); ++i)
        if (keep[i]) new_index[i] = m++;
    for (size_t i = 0; set.has_friction() && i < keep.size(); ++i)
        BCID_ASSERT(!keep[i] || set.friction_normal[i] < 0 || keep[static_cast<size_t>(set.friction_normal[i])],
                    "a friction row kept without its contact's normal row");
    ConstraintSet out;
    out.jacobian.resize(m, set.jacobian.cols());
    std::vector<Triplet> triplets;
    for (int r = 0; r < set.jacobian.outerSize(); ++r)
        if (keep[static_cast<size_t>(r)])
            for (SparseRowMatrix::InnerIterator it(set.jacobian, r); it; ++it)
                triplets.emplace_back(static_cast<int>(new_index[static_cast<size_t>(r)]), static_cast<int>(it.col()),
                                      it.value());
    out.jacobian.setFromTriplets(triplets.begin(), triplets.end());
    out.violation.resize(m);
    out.compliance = VecX::Zero(m);
    for (size_t i = 0; i < keep.size(); ++i) {
        if (!keep[i]) continue;
        const Index k = new_index[i];
        out.violation[k] = set.violation[static_cast<Index>(i)];
        out.compliance[k] = set.compliance_of(static_cast<Index>(i));
        out.kinds.push_back(set.kinds[i]);
        if (!set.has_friction()) continue;
        const Index normal = set.friction_normal[i];
        out.friction_normal.push_back(normal < 0 ? -1 : new_index[static_cast<size_t>(normal)]);
    }
    if (set.has_friction()) {
        out.friction = VecX::Zero(m);
        for (size_t i = 0; i < keep.size(); ++i)
            if (keep[i] && set.friction.size() > 0) out.friction[new_index[i]] = set.friction[static_cast<Index>(i)];
    }
    for (RowCurvature c : set.curvature)
        if (keep[static_cast<size_t>(c.row)]) {
            c.row = new_index[static_cast<size_t>(c.row)];
            out.curvature.push_back(c);
        }
    return out;
}

ConstraintSet concatenate(const ConstraintSet& a, const ConstraintSet& b) {
    if (a.size() == 0) return b;
    if (b.size() == 0) return a;
    BCID_ASSERT(a.jacobian.cols() == b.jacobian.cols(), "dof count mismatch");
    ConstraintSet out;
    out.jacobian.resize(a.size() + b.size(), a.jacobian.cols());
    std::vector<Triplet> triplets;
    triplets.reserve(static_cast<size_t>(a.jacobian.nonZeros() + b.jacobian.nonZeros()));
    for (const auto* part : {&a, &b}) {
        const Index offset = part == &a ? 0 : a.size();
        for (int r = 0; r < part->jacobian.outerSize(); ++r)
            for (SparseRowMatrix::InnerIterator it(part->jacobian, r); it; ++it)
                triplets.emplace_back(static_cast<int>(offset + r), static_cast<int>(it.col()), it.value());
    }
    out.jacobian.setFromTriplets(triplets.begin(), triplets.end());
    out.violation.resize(out.jacobian.rows());
    out.violation << a.violation, b.violation;
    out.kinds = a.kinds;
    out.kinds.insert(out.kinds.end(), b.kinds.begin(), b.kinds.end());
    out.compliance = VecX::Zero(out.jacobian.rows());
    for (Index i = 0; i < a.size(); ++i) out.compliance[i] = a.compliance_of(i);
    for (Index i = 0; i < b.size(); ++i) out.compliance[a.size() + i] = b.compliance_of(i);
    out.curvature = a.curvature;
    for (RowCurvature c : b.curvature) {
        c.row += a.size();
        out.curvature.push_back(c);
    }
    if (a.has_friction() || b.has_friction()) {
        out.friction_normal.assign(static_cast<size_t>(out.size()), -1);
        out.friction = VecX::Zero(out.size());
        for (const auto* part : {&a, &b}) {
            if (!part->has_friction()) continue;
            const Index offset = part == &a ? 0 : a.size();
            for (Index i = 0; i < part->size(); ++i) {
                const Index k = part->friction_normal[static_cast<size_t>(i)];
                out.friction_normal[static_cast<size_t>(offset + i)] = k < 0 ? -1 : offset + k;
                out.friction[offset + i] = part->friction[i];
            }
        }
    }
    return out;
}

MatX3 nodal_forces(const ConstraintSet& set, const VecX& lambda) {
    VecX f = set.jacobian.transpose() * lambda;
    return as_rows(f);
}

}  // namespace bcid::constraints

// Constraint rows: Jacobian, violation, kind and compliance (method.md, "The model").
#pragma once

#include <bcid/core/types.hpp>

#include <array>
#include <utility>
#include <vector>

namespace bcid::constraints {

/// Bilateral rows hold g(x) = 0 with a multiplier of any sign; unilateral rows hold g(x) >= 0,
/// lambda >= 0 and g lambda = 0. Friction rows come in groups (two tangent directions of one
/// contact, consecutive rows) tied to the contact's unilateral normal row: the group's
/// multipliers lambda_t (the tangential force, N) stay in the Coulomb disk |lambda_t| <= mu
/// lambda_n; inside it the contact sticks (g_t = 0), on its rim it slips (g_t != 0, opposite to
/// lambda_t).
enum class ConstraintKind { Bilateral, Unilateral, Friction };

/// The second derivative of a row on one node (and a rigid body it touches): d2g/dx_a2 = H on
/// the node's dofs a..a+2, and with a body's translation dofs b..b+2 (g depending on x_a - x_b)
/// -H on (a, b) and (b, a) and H on (b, b). Newton adds -lambda H to the stiffness (the
/// geometric stiffness of a contact on a curved obstacle). With column_dof c >= 0 the entry is
/// one block only, H on (a, c) (a point between nodes, x = sum w_k x_k, has the blocks
/// w_k w_l H, one entry each).
struct RowCurvature {
    Index row = 0;
    Index node_dof = 0;   ///< a
    Index body_dof = -1;  ///< b, or -1
    Mat3 hessian = Mat3::Zero();
    Index column_dof = -1;  ///< c, or -1
};

/// m constraint rows over 3#V dofs, linearised as g(x + dx) = g(x) + J dx; each row's force
/// on the nodes is J^T lambda (N), so lambda is a force (N) for rows of unit norm.
struct ConstraintSet {
    SparseRowMatrix jacobian;            ///< (m x 3#V) J = dg/dx
    VecX violation;                      ///< (m) g(x) (m)
    std::vector<ConstraintKind> kinds;   ///< (m)
    VecX compliance;                     ///< (m) c >= 0 (m/N): rows hold g + c lambda = 0; empty = 0
    /// (m) per friction row, the index of its contact's normal row, -1 for other rows; empty:
    /// no friction rows.
    std::vector<Index> friction_normal;
    VecX friction;                       ///< (m) Coulomb coefficient mu of friction rows; empty = none
    std::vector<RowCurvature> curvature; ///< rows with a non-zero second derivative

    [[nodiscard]] Index size() const { return violation.size(); }
    [[nodiscard]] bool has_friction() const { return !friction_normal.empty(); }
    /// The last row of the friction group that starts at row `first` (see the free function).
    [[nodiscard]] Index friction_group_end(Index first) const;
    [[nodiscard]] bool has_compliance() const { return compliance.size() > 0 && compliance.maxCoeff() > 0.0; }
    [[nodiscard]] double compliance_of(Index row) const {
        return compliance.size() > 0 ? compliance[row] : 0.0;
    }
};

/// The last row of the friction group that starts at row `first`: consecutive friction rows
/// (`kinds`) with the same normal row (`friction_normal`).
Index friction_group_end(const std::vector<ConstraintKind>& kinds, const std::vector<Index>& friction_normal,
                         Index first);

/// Builds a ConstraintSet row by row.
class ConstraintSetBuilder {
public:
    explicit ConstraintSetBuilder(Index num_dofs) : m_num_dofs(num_dofs) {}

    /// Appends row g(x) = `violation` with Jacobian entries (dof, weight); returns its index.
    Index add_row(const std::vector<std::pair<Index, double>>& entries, double violation,
                  ConstraintKind kind, double compliance = 0.0);
    /// Appends a row on one node: J = direction^T at node `node` (unit direction for a force
    /// lambda in N along it).
    Index add_node_row(Index node, const Vec3& direction, double violation, ConstraintKind kind,
                       double compliance = 0.0);
    /// Appends a friction row of the contact whose normal row is `normal_row` (appended
    /// before), with coefficient mu >= 0; a contact's friction rows must be appended together.
    Index add_friction_row(const std::vector<std::pair<Index, double>>& entries, double violation,
                           Index normal_row, double mu);
    /// Records the second derivative of row `row` (see RowCurvature).
    void add_curvature(Index row, Index node_dof, Index body_dof, const Mat3& hessian,
                       Index column_dof = -1) {
        m_curvature.push_back({row, node_dof, body_dof, hessian, column_dof});
    }
    /// Rows appended so far.
    [[nodiscard]] Index size() const { return static_cast<Index>(m_violation.size()); }
    /// The assembled set.
    [[nodiscard]] ConstraintSet build() const;

private:
    Index m_num_dofs;
    std::vector<Triplet> m_triplets;
    std::vector<double> m_violation;
    std::vector<ConstraintKind> m_kinds;
    std::vector<double> m_compliance;
    std::vector<Index> m_friction_normal;
    std::vector<double> m_friction;
    std::vector<RowCurvature> m_curvature;
};

/// Concatenates the rows of a and b (same dof count).
ConstraintSet concatenate(const ConstraintSet& a, const ConstraintSet& b);

/// The rows of `set` with keep[i] != 0 (#rows), in order, with their kinds, compliances,
/// curvatures and friction groups (a friction row is kept only with its contact's normal row).
ConstraintSet select_rows(const ConstraintSet& set, const std::vector<char>& keep);

/// The Coulomb residual of one friction group (m): with lambda_t its tangential multipliers (N),
/// bound = mu lambda_n (N) and w its row residuals (m): inside the disk (sticking) the largest
/// |w_k|; on the rim (slipping) the part of w not opposite to lambda_t; 0 for an unloaded
/// contact (bound and |lambda_t| both at most force_tolerance (N): an open contact whose
/// tangential force is zero but for rounding).
double friction_violation(const VecX& lambda_t, double bound, const VecX& w, double force_tolerance = 0.0);

/// Nodal constraint forces J^T lambda as (#V x 3) rows (N).
MatX3 nodal_forces(const ConstraintSet& set, const VecX& lambda);

}  // namespace bcid::constraints

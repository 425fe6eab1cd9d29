// Schur-complement constrained step with augmentation of the rigid bilateral rows.
#include <bcid/constraints/constraint_solver.hpp>

#include <bcid/constraints/delassus.hpp>
#include <bcid/core/error.hpp>
#include <bcid/linalg/inverse_block.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::constraints {

namespace {


// J^T diag(rho) J over the rows with rho_i > 0 (same pattern every time for the same rows).
SparseMatrix augmentation_term(const ConstraintSet& set, const VecX& rho) {
    std::vector<Triplet> rows;
    Index kept = 0;
    for (Index i = 0; i < set.size(); ++i) {
        if (!(rho[i] > 0.0)) continue;
        const double s = std::sqrt(rho[i]);
        for (SparseRowMatrix::InnerIterator it(set.jacobian, i); it; ++it)
            rows.emplace_back(static_cast<int>(kept), static_cast<int>(it.col()), s * it.value());
        ++kept;
    }
    SparseRowMatrix Jb(kept, set.jacobian.cols());
    Jb.setFromTriplets(rows.begin(), rows.end());
    return SparseMatrix(Jb.transpose()) * Jb;
}

// K += B, in place where B's entries lie in K's pattern (inserting, then compressing, if not).
void add_in_place(SparseMatrix& K, const SparseMatrix& B) {
    for (int c = 0; c < B.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(B, c); it; ++it) K.coeffRef(it.row(), it.col()) += it.value();
    K.makeCompressed();
}

struct CgResult {
    VecX lambda;
    ConstraintSolveReport report;
    double reduction = 1.0;  ///< final / initial residual norm
};

// Conjugate gradients on W x = rhs with W v = J K^-1 J^T v applied through the factorisation.
// (W + diag(c)) x = rhs, with W v = J K^-1 J^T v applied through the factorisation.
CgResult conjugate_gradient_on_w(const linalg::SparseSolver& solver, const SparseRowMatrix& J,
                                 const VecX& compliance, const VecX& rhs,
                                 const ConstraintSolverOptions& options, const VecX& x0) {
    const auto apply_w = [&](const VecX& v) -> VecX {
        return J * solver.solve(VecX(J.transpose() * v)) + compliance.cwiseProduct(v);
    };
    CgResult out;
    out.lambda = x0.size() == rhs.size() ? x0 : VecX::Zero(rhs.size());
    VecX res = rhs - (out.lambda.squaredNorm() > 0.0 ? apply_w(out.lambda) : VecX::Zero(rhs.size()));
    VecX p = res;
    double rr = res.squaredNorm();
    const double tol_v = options.gauss_seidel.violation_tolerance;
    const double tol_rel = options.gauss_seidel.relative_tolerance;
    out.report.violation = res.size() ? res.cwiseAbs().maxCoeff() : 0.0;
    const double rr0 = rr;
    double best_rr = rr;
    Index since_best = 0;
    for (Index it = 1; it <= options.cg_max_iterations && rr > 0.0; ++it) {
        const VecX q = apply_w(p);
        const double pq = p.dot(q);
        if (!(pq > 0.0)) break;  // W is singular along p: the rows are dependent
        const double alpha = rr / pq;
        out.lambda += alpha * p;
        res -= alpha * q;
        const double rr_new = res.squaredNorm();
        out.report.iterations = it;
        out.report.violation = res.cwiseAbs().maxCoeff();
        const double scale = out.lambda.cwiseAbs().maxCoeff();
        out.report.relative_change =
            scale > 0.0 ? std::abs(alpha) * p.cwiseAbs().maxCoeff() / scale : 0.0;
        // As for Gauss-Seidel: the violation and the change of lambda must both be small.
        if (out.report.violation <= tol_v && out.report.relative_change <= tol_rel) break;
        // Rows that contradict each other (an infeasible linearisation) leave a residual CG
        // cannot remove: stop when it has not halved in 20 iterations.
        if (rr_new < 0.25 * best_rr) {
            best_rr = rr_new;
            since_best = 0;
        } else if (++since_best >= 20 && rr_new > 1e-24 * rr0) {
            break;
        }
        p = res + (rr_new / rr) * p;
        rr = rr_new;
    }
    out.report.converged = out.report.violation <= tol_v;
    out.reduction = rr0 > 0.0 ? std::sqrt(res.squaredNorm() / rr0) : 0.0;
    return out;
}

}  // namespace

ConstrainedStep constrained_step(SparseMatrix& K, const VecX& r, const ConstraintSet& set,
                                 linalg::SparseSolver& solver,
                                 const ConstraintSolverOptions& options,
                                 const VecX& lambda_warm_start) {
    BCID_ASSERT(K.rows() == r.size(), "K and r sizes");
    BCID_ASSERT(set.size() == 0 || set.jacobian.cols() == r.size(), "J and r sizes");
    ConstrainedStep step;
    const Index m = set.size();

    // Augment K with J^T D J and r with -J^T D g: adds J^T D (J dx + g) = J^T D w. The solver's
    // multipliers are then lambda = lambda_true + D w: equal on rigid bilateral rows (w = 0),
    // (1 - rho c) lambda_true on compliant rows (w = -c lambda_true, so they see the compliance
    // c / (1 - rho c)), and projected as lambda_true on unilateral rows.
    const double scale = K.diagonal().mean();
    VecX rho = VecX::Zero(m);
    VecX compliance = VecX::Zero(m);
    if (options.strategy == ConstraintStrategy::Folded) {
        // rho = 1 / c: the augmented multipliers lambda_true + rho w vanish (w = -c lambda_true),
        // so the free motion is the step and lambda_true = -rho w.
        for (Index i = 0; i < m; ++i) {
            const double c = set.compliance_of(i);
            if (set.kinds[static_cast<size_t>(i)] != ConstraintKind::Bilateral || !(c > 0.0) || !std::isfinite(c))
                fail("the folded constraint solver takes only bilateral rows with a positive compliance (row {} "
                     "is not)", i);
            rho[i] = 1.0 / c;
        }
        VecX r_fold = r;
        if (m > 0) {
            add_in_place(K, augmentation_term(set, rho));
            r_fold -= set.jacobian.transpose() * VecX(rho.cwiseProduct(set.violation));
        }
        step.factor = solver.factorize(K);
        if (!step.factor.success) return step;
        step.dx = solver.solve(r_fold);
        step.lambda = -rho.cwiseProduct(VecX(set.violation + set.jacobian * step.dx));
        step.report.converged = true;
        return step;
    }
    for (Index i = 0; i < m; ++i) {
        const double c = set.compliance_of(i);
        if (set.kinds[static_cast<size_t>(i)] == ConstraintKind::Bilateral) {
            rho[i] = options.augmentation * scale;
            if (c > 0.0) rho[i] = std::min(rho[i], 0.5 / c);
        } else if (set.kinds[static_cast<size_t>(i)] == ConstraintKind::Friction) {
            rho[i] = rho[set.friction_normal[static_cast<size_t>(i)]];  // as its contact's normal row
        } else if (c == 0.0 && set.violation[i] < options.augmentation_gap) {
            rho[i] = options.unilateral_augmentation * scale;
        }
        compliance[i] = c > 0.0 ? c / (1.0 - rho[i] * c) : 0.0;
    }
    VecX r_aug = r;
    if (m > 0 && rho.maxCoeff() > 0.0) {
        add_in_place(K, augmentation_term(set, rho));
        r_aug -= set.jacobian.transpose() * VecX(rho.cwiseProduct(set.violation));
    }
    step.factor = solver.factorize(K);
    if (!step.factor.success) return step;

    // 1-2. Free motion and the violations it leaves.
    const VecX dx_free = solver.solve(r_aug);
    step.dx = dx_free;
    step.lambda = VecX::Zero(m);
    if (m == 0) {
        step.report.converged = true;
        return step;
    }
    const VecX g_free = set.violation + set.jacobian * dx_free;

    std::vector<char> inactive;
    ConstraintStrategy strategy = options.strategy;
    if (strategy == ConstraintStrategy::Auto) {
        bool all_bilateral = true;
        for (Index i = 0; i < m; ++i)
            all_bilateral = all_bilateral && set.kinds[static_cast<size_t>(i)] == ConstraintKind::Bilateral;
        strategy = all_bilateral ? ConstraintStrategy::MatrixFree : ConstraintStrategy::Assembled;
    }
    if (strategy == ConstraintStrategy::MatrixFree) {
        for (Index i = 0; i < m; ++i)
            if (set.kinds[static_cast<size_t>(i)] != ConstraintKind::Bilateral)
                fail("the matrix-free constraint solver takes only bilateral rows (row {} is not)", i);
        // 3-4. (W + C) lambda = -g_free by conjugate gradients (symmetric positive definite).
        CgResult cg = conjugate_gradient_on_w(solver, set.jacobian, compliance, -g_free, options,
                                              lambda_warm_start);
        step.report = cg.report;
        step.matrix_free = true;
        // If the rows cannot all be met (they contradict each other, as early bindings of a
        // registration can), keep the warm-start multipliers: the step is then the exact
        // solution of the rows softened by the augmentation (compliance 1 / rho) around them,
        // and the multipliers move by -rho w below (an augmented-Lagrangian update).
        const bool usable = cg.report.converged || cg.reduction <= 1e-8;
        step.lambda = usable ? std::move(cg.lambda)
                      : lambda_warm_start.size() == m ? lambda_warm_start : VecX::Zero(m);
    } else {
        // 3-4. Assembled W, projected Gauss-Seidel (augmented unilateral rows project
        // lambda - rho w onto >= 0).
        VecX rho_unilateral = VecX::Zero(m);
        for (Index i = 0; i < m; ++i)
            if (set.kinds[static_cast<size_t>(i)] != ConstraintKind::Bilateral) rho_unilateral[i] = rho[i];
        // Many rows on single nodes (contacts, fixed nodes): W from the trailing block of a
        // factor with those dofs last beats one solve per row (bench/RESULTS.md).
        const bool trailing = m >= options.trailing_block_rows && linalg::inverse_block_available() &&
                              rows_act_on_single_nodes(set.jacobian);
        const MatX W = trailing ? delassus_operator_node_rows(K, set.jacobian)
                                : delassus_operator(solver, set.jacobian, options.delassus_block);
        GaussSeidelResult gs = projected_gauss_seidel(W, g_free, set.kinds, compliance,
                                                      options.gauss_seidel, lambda_warm_start,
                                                      rho_unilateral, set.friction_normal, set.friction);
        step.lambda = std::move(gs.lambda);
        step.report = gs.report;
        inactive = std::move(gs.active);
        for (char& a : inactive) a = !a;
    }
    // 5. Corrective motion, then the physical multipliers lambda_true = lambda - D w (exactly
    // zero on unilateral rows the solver left inactive).
    step.dx += corrective_motion(solver, set.jacobian, step.lambda);
    const VecX w = set.violation + set.jacobian * step.dx;
    step.lambda -= rho.cwiseProduct(w);
    for (Index i = 0; i < static_cast<Index>(inactive.size()); ++i)
        if (inactive[static_cast<size_t>(i)]) step.lambda[i] = 0.0;
    // Friction rows of an open contact carry nothing (exactly, not lambda - rho w's rounding).
    for (Index i = 0; set.has_friction() && i < m; ++i)
        if (set.kinds[static_cast<size_t>(i)] == ConstraintKind::Friction && !inactive.empty() &&
            inactive[static_cast<size_t>(set.friction_normal[static_cast<size_t>(i)])])
            step.lambda[i] = 0.0;
    return step;
}

}  // namespace bcid::constraints

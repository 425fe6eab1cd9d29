// Schur-complement constrained step with augmentation of the rigid bilateral rows.
#include <bcid/constraints/constraint_solver.hpp>

#include <bcid/constraints/delassus.hpp>
#include <bcid/core/error.hpp>
#include <bcid/linalg/inverse_block.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <optional>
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

// K x = r by conjugate gradients preconditioned with the solver's last factorisation (of a
// nearby K): x when |K x - r| <= tolerance |r| within max_iterations, else empty.
VecX solve_with_last_factor(const SparseMatrix& K, const VecX& r, const linalg::SparseSolver& solver,
                            double tolerance, Index max_iterations, Index& iterations) {
    const double target = tolerance * r.norm();
    VecX x = solver.solve(r);
    VecX res = r - K * x;
    iterations = 1;
    if (res.norm() <= target) return x;
    VecX z = solver.solve(res);
    VecX p = z;
    double rz = res.dot(z);
    for (; iterations <= max_iterations; ++iterations) {
        const VecX q = K * p;
        const double pq = p.dot(q);
        if (!(pq > 0.0)) break;
        const double alpha = rz / pq;
        x += alpha * p;
        res -= alpha * q;
        if (res.norm() <= target) return x;
        z = solver.solve(res);
        const double rz_new = res.dot(z);
        p = z + (rz_new / rz) * p;
        rz = rz_new;
    }
    return {};
}

// Rows that fix one dof each (ConstraintSolverOptions::eliminate_fixed_dofs).
struct FixedDofRows {
    std::vector<Index> rows;
    std::vector<Index> dofs;
    std::vector<double> entries;
};

FixedDofRows fixed_dof_rows(const ConstraintSet& set) {
    FixedDofRows out;
    std::vector<int> uses(static_cast<size_t>(set.jacobian.cols()), 0);
    for (int r = 0; r < set.jacobian.outerSize(); ++r)
        for (SparseRowMatrix::InnerIterator it(set.jacobian, r); it; ++it) ++uses[static_cast<size_t>(it.col())];
    for (int r = 0; r < set.jacobian.outerSize(); ++r) {
        if (set.kinds[static_cast<size_t>(r)] != ConstraintKind::Bilateral || set.compliance_of(r) != 0.0) continue;
        SparseRowMatrix::InnerIterator it(set.jacobian, r);
        if (!it || it.value() == 0.0 || !std::isfinite(it.value())) continue;
        const Index dof = it.col();
        const double a = it.value();
        if (++it || uses[static_cast<size_t>(dof)] != 1) continue;
        out.rows.push_back(r);
        out.dofs.push_back(dof);
        out.entries.push_back(a);
    }
    return out;
}

}  // namespace

ConstrainedStep constrained_step(SparseMatrix& K, const VecX& r, const ConstraintSet& set,
                                 linalg::SparseSolver& solver, const ConstraintSolverOptions& options,
                                 const VecX& lambda_warm_start);

namespace {

// An entry of K in a fixed dof's row or column: its place in K's values, row and column.
struct FixedEntry {
    Index value;
    Index row;
    Index column;
    bool row_fixed;
};

// The entries of the last scan of this thread, for the pattern of the solver's analysis `analysis`
// (0: none) and the fixed dofs `dofs`.
struct FixedEntries {
    std::uint64_t analysis = 0;
    std::vector<Index> dofs;
    std::vector<FixedEntry> entries;
};

FixedEntries& fixed_entries_cache() {
    thread_local FixedEntries cache;
    return cache;
}

// The step with the rows of `fixed` eliminated: K z moved to the right-hand side (z the fixed
// dofs' motion), their rows and columns of K zeroed but for the diagonal, the rest solved by
// constrained_step, and the fixed rows' multipliers from K_orig dx = r + J^T lambda at their dof.
ConstrainedStep step_with_fixed_dofs(SparseMatrix& K, const VecX& r, const ConstraintSet& set,
                                     const FixedDofRows& fixed, linalg::SparseSolver& solver,
                                     ConstraintSolverOptions options, const VecX& lambda_warm_start) {
    const Index n = K.rows();
    const Index m = set.size();
    VecX z = VecX::Zero(n);
    std::vector<char> is_fixed(static_cast<size_t>(n), 0);
    for (size_t k = 0; k < fixed.rows.size(); ++k) {
        z[fixed.dofs[k]] = -set.violation[fixed.rows[k]] / fixed.entries[k];
        is_fixed[static_cast<size_t>(fixed.dofs[k])] = 1;
    }
    // The fixed dofs' motion moved to the right-hand side (none once they sit at their targets,
    // as after a direct solve's first step).
    VecX r_rest = z.cwiseAbs().maxCoeff() > 0.0 ? VecX(r - K * z) : r;
    // (K_orig dx)_d for the fixed dofs, kept from their rows before they are zeroed.
    VecX fixed_row_product = VecX::Zero(n);
    VecX diagonal = VecX::Zero(n);
    const double scale = K.diagonal().mean();
    std::vector<std::pair<Index, double>> fixed_row_entries;  // (dof, K(dof, c)) per column c
    std::vector<Index> fixed_row_columns;
    // K's entries in a fixed row or column, in K's order: found by a scan of every entry, or
    // taken from the last scan while the solver's analysis and K's pattern are that scan's.
    FixedEntries& cache = fixed_entries_cache();
    const bool cached = cache.analysis != 0 && cache.analysis == solver.analysis_id() && cache.dofs == fixed.dofs &&
                        solver.analysed_pattern_of(K);
    if (!cached) {
        cache.analysis = 0;
        cache.dofs = fixed.dofs;
        cache.entries.clear();
        for (int c = 0; c < K.outerSize(); ++c)
            for (SparseMatrix::InnerIterator it(K, c); it; ++it) {
                const Index i = it.row();
                const bool row_fixed = is_fixed[static_cast<size_t>(i)] != 0;
                if (!row_fixed && !is_fixed[static_cast<size_t>(c)]) continue;
                cache.entries.push_back({static_cast<Index>(&it.valueRef() - K.valuePtr()), i, c, row_fixed});
            }
    }
    double* values = K.valuePtr();
    for (const FixedEntry& e : cache.entries) {
        double& v = values[e.value];
        if (e.row == e.column) {
            diagonal[e.row] = v;
            if (!(v > 0.0)) v = scale;
            continue;
        }
        if (e.row_fixed) {
            fixed_row_entries.emplace_back(e.row, v);
            fixed_row_columns.push_back(e.column);
        }
        v = 0.0;
    }
    for (const Index d : fixed.dofs) r_rest[d] = (diagonal[d] > 0.0 ? diagonal[d] : scale) * z[d];

    std::vector<char> keep(static_cast<size_t>(m), 1);
    for (const Index row : fixed.rows) keep[static_cast<size_t>(row)] = 0;
    const ConstraintSet rest = select_rows(set, keep);
    VecX warm;
    if (lambda_warm_start.size() == m) {
        warm.resize(rest.size());
        for (Index i = 0, k = 0; i < m; ++i)
            if (keep[static_cast<size_t>(i)]) warm[k++] = lambda_warm_start[i];
    }
    options.eliminate_fixed_dofs = false;
    ConstrainedStep sub = constrained_step(K, r_rest, rest, solver, options, warm);
    // The scan holds for the analysis the step made (K's pattern unchanged by its values).
    if (!cached && solver.analysed_pattern_of(K)) cache.analysis = solver.analysis_id();
    if (!sub.factor.success) return sub;
    ConstrainedStep step;
    step.factor = sub.factor;
    step.report = sub.report;
    step.matrix_free = sub.matrix_free;
    step.reused_factor_iterations = sub.reused_factor_iterations;
    step.dx = std::move(sub.dx);
    for (const Index d : fixed.dofs) step.dx[d] = z[d];
    for (size_t k = 0; k < fixed_row_entries.size(); ++k)
        fixed_row_product[fixed_row_entries[k].first] += fixed_row_entries[k].second * step.dx[fixed_row_columns[k]];
    step.lambda = VecX::Zero(m);
    for (Index i = 0, k = 0; i < m; ++i)
        if (keep[static_cast<size_t>(i)]) step.lambda[i] = sub.lambda[k++];
    for (size_t k = 0; k < fixed.rows.size(); ++k) {
        const Index d = fixed.dofs[k];
        step.lambda[fixed.rows[k]] = (fixed_row_product[d] + diagonal[d] * step.dx[d] - r[d]) / fixed.entries[k];
    }
    return step;
}

// Gauss-Seidel on augmented unilateral rows updates a released row by lambda = rho w, which
// couples the rows through I - rho W: it can diverge where W alone is positive definite (a
// body pressed into a ball, stop 43). The same rows without the augmentation: with D = diag(rho),
// the solver's lambda = lambda_true + D w and w = W lambda + g give w = W0 lambda_true + g0,
// W0 = (I - W D)^-1 W (= J K^-1 J^T where K, without the augmentation, is invertible) and
// g0 = (I - W D)^-1 g, a plain problem of the physical multipliers that projected Gauss-Seidel
// solves for any positive definite W0. Returns
// the solver's multipliers lambda_true + D w, or nothing if I - W D is singular or that fails too.
std::optional<GaussSeidelResult> unaugmented_rows_solve(const MatX& W, const VecX& g, const ConstraintSet& set,
                                                         const VecX& rho, const ConstraintSolverOptions& options,
                                                         const VecX& lambda_warm_start) {
    const Index m = g.size();
    const MatX A = MatX::Identity(m, m) - W * rho.asDiagonal();
    const Eigen::PartialPivLU<MatX> lu(A);
    MatX W0 = lu.solve(W);
    const VecX g0 = lu.solve(g);
    if (!W0.allFinite() || !g0.allFinite() || (A * W0 - W).cwiseAbs().maxCoeff() > 1e-9 * W.cwiseAbs().maxCoeff())
        return std::nullopt;
    W0 = (0.5 * (W0 + W0.transpose())).eval();
    VecX compliance(m);
    for (Index i = 0; i < m; ++i) compliance[i] = set.compliance_of(i);
    GaussSeidelResult out = projected_gauss_seidel(W0, g0, set.kinds, compliance, options.gauss_seidel,
                                                   lambda_warm_start, VecX(), {}, VecX());
    if (!out.report.converged) return std::nullopt;
    out.lambda += rho.cwiseProduct(VecX(W0 * out.lambda + g0));  // D w, w the rows' motion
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
    if (options.eliminate_fixed_dofs && m > 0) {
        const FixedDofRows fixed = fixed_dof_rows(set);
        if (!fixed.rows.empty()) return step_with_fixed_dofs(K, r, set, fixed, solver, options, lambda_warm_start);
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
    if (m == 0 && options.reuse_factor_tolerance > 0.0 && solver.factorized_with_pattern_of(K)) {
        Index iterations = 0;
        VecX dx = solve_with_last_factor(K, r, solver, options.reuse_factor_tolerance,
                                         options.reuse_factor_iterations, iterations);
        if (dx.size() == r.size() && dx.allFinite()) {
            step.dx = std::move(dx);
            step.factor.success = true;
            step.reused_factor_iterations = iterations;
            step.report.converged = true;
            return step;
        }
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
        if (!gs.report.converged && !set.has_friction() && rho_unilateral.maxCoeff() > 0.0)
            if (std::optional<GaussSeidelResult> plain = unaugmented_rows_solve(W, g_free, set, rho, options, lambda_warm_start))
                gs = std::move(*plain);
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

// Projected Gauss-Seidel: each row solves its own equation with the others frozen, then is
// projected (unilateral rows onto lambda >= 0, which activates or deactivates them).
#include <bcid/constraints/gauss_seidel.hpp>

#include <bcid/core/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bcid::constraints {

namespace {
// A friction group whose normal and tangential forces are at most this fraction of the largest
// multiplier is unloaded (its contact is open; what is left is rounding).
constexpr double kUnloadedForce = 1e-12;

double row_violation(double residual, double lambda, ConstraintKind kind) {
    if (kind == ConstraintKind::Bilateral) return std::abs(residual);
    if (lambda < 0.0) return std::max(-lambda, std::abs(residual));
    if (lambda > 0.0) return std::abs(residual);
    return std::max(0.0, -residual);
}
// The rows' equations for a given active set, solved exactly: active (and bilateral) rows
// (W lambda + b + c lambda)_i = 0, inactive unilateral rows lambda_i = rho_i (W lambda + b)_i
// (lambda_true = 0). Returns false if the system is singular.
bool solve_active_set(const MatX& W, const VecX& b, const VecX& compliance, const VecX& rho,
                      const std::vector<char>& active, VecX& lambda) {
    const Index m = b.size();
    MatX M = W;
    VecX rhs = -b;
    for (Index i = 0; i < m; ++i) {
        if (active[static_cast<size_t>(i)]) {
            if (compliance.size() > 0) M(i, i) += compliance[i];
        } else {
            const double r = rho.size() > 0 ? rho[i] : 0.0;
            M.row(i) *= -r;
            M(i, i) += 1.0;
            rhs[i] = r * b[i];
        }
    }
    const Eigen::PartialPivLU<MatX> lu(M);
    const VecX x = lu.solve(rhs);
    if (!x.allFinite() || (M * x - rhs).cwiseAbs().maxCoeff() > 1e-9 * (rhs.cwiseAbs().maxCoeff() + 1e-300))
        return false;
    lambda = x;
    return true;
}

// The exact solution of one friction group with the other rows frozen. The group's residual is
// w = w0 + Wgg (lambda - old); its physical force lambda_t = lambda - rho w must stick (w = 0,
// |lambda_t| <= R) or slip on the rim (|lambda_t| = R, w = -alpha lambda_t, alpha > 0). With
// Wgg = V diag(e) V^T and q = Wgg old - w0, lambda_t(alpha) = V diag(1 / (e + alpha (1 - rho e)))
// V^T q, whose norm falls with alpha: alpha = 0 is the sticking solution, else Newton's method
// on |lambda_t(alpha)|^2 = R^2 (convex and decreasing, so it converges monotonically from 0).
// Returns the solver's lambda = lambda_t + rho w = (1 - rho alpha) lambda_t.
VecX friction_group_update(const MatX& Wgg, const VecX& old, const VecX& w0, double R, double rho) {
    const Index g = old.size();
    const Eigen::SelfAdjointEigenSolver<MatX> eig(Wgg);
    const VecX e = eig.eigenvalues().cwiseMax(0.0);
    const MatX& V = eig.eigenvectors();
    const VecX c = V.transpose() * (Wgg * old - w0);
    const double e_max = std::max(e.maxCoeff(), 1e-300);
    bool bounded = true;  // the sticking solution exists
    for (Index k = 0; k < g; ++k) bounded = bounded && (e[k] > 1e-14 * e_max || c[k] == 0.0);
    if (bounded) {
        VecX stick(g);
        for (Index k = 0; k < g; ++k) stick[k] = e[k] > 1e-14 * e_max ? c[k] / e[k] : 0.0;
        if (stick.norm() <= R) return V * stick;
    }
    const auto denominator = [&](Index k, double alpha) { return e[k] + alpha * std::max(0.0, 1.0 - rho * e[k]); };
    if (!(R > 0.0)) {
        // No normal force: lambda_t = 0, and lambda = rho w with w = w0 + Wgg (lambda - old).
        const MatX M = MatX::Identity(g, g) - rho * Wgg;
        const Eigen::PartialPivLU<MatX> lu(M);
        if (rho > 0.0 && std::abs(lu.determinant()) > 1e-9) {
            const VecX lambda = lu.solve(VecX(rho * (w0 - Wgg * old)));
            if (lambda.allFinite()) return lambda;
        }
        return VecX::Zero(g);
    }
    double alpha = 0.0;
    for (int it = 0; it < 100; ++it) {
        double f = -R * R, df = 0.0;
        for (Index k = 0; k < g; ++k) {
            const double d = std::max(denominator(k, alpha), 1e-300);
            f += c[k] * c[k] / (d * d);
            df -= 2.0 * c[k] * c[k] * std::max(0.0, 1.0 - rho * e[k]) / (d * d * d);
        }
        if (f <= 1e-15 * R * R || !(df < 0.0)) break;
        const double next = alpha - f / df;
        if (!(next > alpha) || !std::isfinite(next)) break;
        alpha = next;
    }
    VecX slip(g);
    for (Index k = 0; k < g; ++k) slip[k] = c[k] / std::max(denominator(k, alpha), 1e-300);
    const double norm = slip.norm();
    if (norm > R && norm > 0.0) slip *= R / norm;  // a mode nothing holds (the body slides away)
    return (1.0 - rho * alpha) * (V * slip);
}

}  // namespace

double complementarity_violation(const MatX& W, const VecX& b, const VecX& lambda,
                                 const std::vector<ConstraintKind>& kinds, const VecX& compliance) {
    VecX r = W * lambda + b;
    if (compliance.size() > 0) r += compliance.cwiseProduct(lambda);
    double worst = 0.0;
    for (Index i = 0; i < b.size(); ++i)
        if (kinds[static_cast<size_t>(i)] != ConstraintKind::Friction)
            worst = std::max(worst, row_violation(r[i], lambda[i], kinds[static_cast<size_t>(i)]));
    return worst;
}

GaussSeidelResult projected_gauss_seidel(const MatX& W, const VecX& b,
                                         const std::vector<ConstraintKind>& kinds,
                                         const VecX& compliance, const GaussSeidelOptions& options,
                                         const VecX& lambda0, const VecX& augmentation,
                                         const std::vector<Index>& friction_normal, const VecX& friction) {
    const Index m = b.size();
    BCID_ASSERT(W.rows() == m && W.cols() == m, "W size");
    BCID_ASSERT(static_cast<Index>(kinds.size()) == m, "kinds size");
    GaussSeidelResult out;
    out.lambda = lambda0.size() == m ? lambda0 : VecX::Zero(m);
    VecX diag(m);
    for (Index i = 0; i < m; ++i) {
        diag[i] = W(i, i) + (compliance.size() > 0 ? compliance[i] : 0.0);
        if (!(diag[i] > 0.0)) diag[i] = 0.0;  // a row with no compliance at all stays at zero
    }
    const auto rho_of = [&](Index i) { return augmentation.size() > 0 ? augmentation[i] : 0.0; };
    // The physical multiplier of a row: lambda - rho w for augmented unilateral rows.
    const auto true_lambda = [&](Index i, double lambda, double w) { return lambda - rho_of(i) * w; };
    // r = W lambda + b, kept up to date column by column (W is symmetric).
    VecX r = W * out.lambda + b;
    // Unilateral rows are active (w = 0 solved for) or inactive (lambda_true = 0) after each
    // update; the violation is measured accordingly, so rounding in lambda - rho w on a row far
    // from contact never reads as a complementarity error.
    out.active.assign(static_cast<size_t>(m), 1);
    const bool has_friction = !friction_normal.empty();
    BCID_ASSERT(!has_friction || (static_cast<Index>(friction_normal.size()) == m && friction.size() == m),
                "friction sizes");
    const auto group_end = [&](Index first) { return friction_group_end(kinds, friction_normal, first); };
    // The Coulomb bound mu lambda_n of friction row i's contact (lambda_n physical).
    const auto bound_of = [&](Index i) {
        const Index k = friction_normal[static_cast<size_t>(i)];
        if (!out.active[static_cast<size_t>(k)]) return 0.0;
        const double c = compliance.size() > 0 ? compliance[k] : 0.0;
        return std::max(0.0, friction[i] * true_lambda(k, out.lambda[k], r[k] + c * out.lambda[k]));
    };
    // The worst row residual of the current iterate (m).
    const auto current_violation = [&]() {
            double violation = 0.0;
            for (Index i = 0; i < m; ++i) {
                const double c = compliance.size() > 0 ? compliance[i] : 0.0;
                const double w = r[i] + c * out.lambda[i];
                if (kinds[static_cast<size_t>(i)] == ConstraintKind::Friction) {
                    const Index last = group_end(i);
                    const Index g = last - i + 1;
                    VecX lambda_t(g);
                    for (Index a = 0; a < g; ++a) lambda_t[a] = true_lambda(i + a, out.lambda[i + a], r[i + a]);
                    violation = std::max(violation, friction_violation(lambda_t, bound_of(i), r.segment(i, g),
                                                                   kUnloadedForce * out.lambda.cwiseAbs().maxCoeff()));
                    i = last;
                } else if (kinds[static_cast<size_t>(i)] == ConstraintKind::Bilateral)
                    violation = std::max(violation, std::abs(w));
                else if (out.active[static_cast<size_t>(i)])
                    violation = std::max({violation, std::abs(w), -true_lambda(i, out.lambda[i], w)});
                else
                    violation = std::max(violation, -w);
            }
        return violation;
    };
    for (Index it = 1; it <= options.max_iterations; ++it) {
        double change = 0.0;
        for (Index i = 0; i < m; ++i) {
            if (kinds[static_cast<size_t>(i)] == ConstraintKind::Friction) {
                const Index last = group_end(i);
                const Index g = last - i + 1;
                const VecX old = out.lambda.segment(i, g);
                const VecX value = friction_group_update(W.block(i, i, g, g), old, r.segment(i, g),
                                                         bound_of(i), rho_of(i));
                const VecX delta = value - old;
                if (delta.cwiseAbs().maxCoeff() > 0.0) {
                    out.lambda.segment(i, g) = value;
                    r.noalias() += W.middleCols(i, g) * delta;
                    change = std::max(change, delta.cwiseAbs().maxCoeff());
                }
                i = last;
                continue;
            }
            if (diag[i] == 0.0) continue;
            const double c = compliance.size() > 0 ? compliance[i] : 0.0;
            const double old = out.lambda[i];
            double value = old - (r[i] + c * old) / diag[i];  // the row's own equation, w = 0
            char active = 1;
            if (kinds[static_cast<size_t>(i)] == ConstraintKind::Unilateral && value < 0.0) {
                // Deactivate: lambda_true = 0, i.e. lambda = rho w with w = r + W_ii (lambda - old)
                // (lambda = 0 for a row without augmentation).
                const double rho = rho_of(i);
                const double denom = 1.0 - rho * diag[i];
                value = rho > 0.0 && denom > 0.0 ? rho * (r[i] - diag[i] * old) / denom : 0.0;
                active = 0;
            }
            out.active[static_cast<size_t>(i)] = active;
            const double delta = value - old;
            if (delta != 0.0) {
                out.lambda[i] = value;
                r.noalias() += delta * W.col(i);
                change = std::max(change, std::abs(delta));
            }
        }
        const double scale = out.lambda.cwiseAbs().maxCoeff();
        out.report.iterations = it;
        out.report.relative_change = scale > 0.0 ? change / scale : change;
        const double violation = current_violation();
        out.report.violation = violation;
        // Converged when the rows are satisfied and lambda has settled; a small violation alone
        // is not enough, since lambda ~ W^-1 g can still be far off where W is small.
        out.report.converged = violation <= options.violation_tolerance &&
                               out.report.relative_change <= options.relative_tolerance;
        // Diverged (std::max above passes over a NaN): not converged, and no sweep brings it back.
        if (!out.lambda.allFinite()) {
            out.report.converged = false;
            out.report.violation = std::numeric_limits<double>::infinity();
            break;
        }
        if (out.report.converged) break;
        if (options.polish_after > 0 && it == options.polish_after && !has_friction) {
            // Exact solve on the active set, with primal-dual active-set corrections.
            std::vector<char> active = out.active;
            for (Index i = 0; i < m; ++i)
                if (kinds[static_cast<size_t>(i)] == ConstraintKind::Bilateral) active[static_cast<size_t>(i)] = 1;
            for (int pass = 0; pass < 50; ++pass) {
                VecX candidate;
                if (!solve_active_set(W, b, compliance, augmentation, active, candidate)) break;
                const VecX w = W * candidate + b;
                bool changed = false;
                double worst = 0.0;
                for (Index i = 0; i < m; ++i) {
                    if (kinds[static_cast<size_t>(i)] != ConstraintKind::Unilateral) {
                        const double c = compliance.size() > 0 ? compliance[i] : 0.0;
                        worst = std::max(worst, std::abs(w[i] + c * candidate[i]));
                        continue;
                    }
                    char& a = active[static_cast<size_t>(i)];
                    if (a && candidate[i] < 0.0) { a = 0; changed = true; }   // pulls: release
                    else if (!a && w[i] < 0.0) { a = 1; changed = true; }     // penetrates: hold
                    else worst = std::max(worst, a ? std::abs(w[i]) : 0.0);
                }
                if (!changed) {
                    out.lambda = candidate;
                    out.active = active;
                    out.report.violation = worst;
                    out.report.relative_change = 0.0;
                    out.report.iterations = it + pass + 1;
                    out.report.converged = worst <= options.violation_tolerance;
                    if (out.report.converged) return out;
                    break;
                }
            }
            r = W * out.lambda + b;  // resume Gauss-Seidel from where it was (or the polish)
        }
    }
    return out;
}

}  // namespace bcid::constraints

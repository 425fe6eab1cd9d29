// Projected Gauss-Seidel: each row solves its own equation with the others frozen, then is
// projected (unilateral rows onto lambda >= 0, which activates or deactivates them).
#include <bcid/constraints/gauss_seidel.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::constraints {

namespace {
double row_violation(double residual, double lambda, ConstraintKind kind) {
    if (kind == ConstraintKind::Bilateral) return std::abs(residual);
    if (lambda < 0.0) return std::max(-lambda, std::abs(residual));
    if (lambda > 0.0) return std::abs(residual);
    return std::max(0.0, -residual);
}
}  // namespace

double complementarity_violation(const MatX& W, const VecX& b, const VecX& lambda,
                                 const std::vector<ConstraintKind>& kinds, const VecX& compliance) {
    VecX r = W * lambda + b;
    if (compliance.size() > 0) r += compliance.cwiseProduct(lambda);
    double worst = 0.0;
    for (Index i = 0; i < b.size(); ++i)
        worst = std::max(worst, row_violation(r[i], lambda[i], kinds[static_cast<size_t>(i)]));
    return worst;
}

GaussSeidelResult projected_gauss_seidel(const MatX& W, const VecX& b,
                                         const std::vector<ConstraintKind>& kinds,
                                         const VecX& compliance, const GaussSeidelOptions& options,
                                         const VecX& lambda0) {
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
    // r = W lambda + b, kept up to date column by column (W is symmetric).
    VecX r = W * out.lambda + b;
    for (Index it = 1; it <= options.max_iterations; ++it) {
        double change = 0.0;
        for (Index i = 0; i < m; ++i) {
            if (diag[i] == 0.0) continue;
            const double c = compliance.size() > 0 ? compliance[i] : 0.0;
            const double old = out.lambda[i];
            double value = old - (r[i] + c * old) / diag[i];
            if (kinds[static_cast<size_t>(i)] == ConstraintKind::Unilateral) value = std::max(0.0, value);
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
        double violation = 0.0;
        for (Index i = 0; i < m; ++i) {
            const double c = compliance.size() > 0 ? compliance[i] : 0.0;
            violation = std::max(violation, row_violation(r[i] + c * out.lambda[i], out.lambda[i],
                                                          kinds[static_cast<size_t>(i)]));
        }
        out.report.violation = violation;
        // Converged when the rows are satisfied and lambda has settled; a small violation alone
        // is not enough, since lambda ~ W^-1 g can still be far off where W is small.
        out.report.converged = violation <= options.violation_tolerance &&
                               out.report.relative_change <= options.relative_tolerance;
        if (out.report.converged) break;
    }
    return out;
}

}  // namespace bcid::constraints

// Iteratively reweighted compliant rows with the discrepancy principle.
#include <bcid/registration/regularised.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/point_tree.hpp>
#include <bcid/registration/rebinding.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace bcid::registration {

namespace {

constexpr double kSameSideCosine = 0.866;  // cos 30 degrees
// A held node's rows in the regularised passes: springs of this many times the body's mean
// diagonal stiffness, so that the holds move by rounding only (scenario 1's under 1e-4 of its noise
// level), fixed over the passes (alpha, which the discrepancy rule moves by orders of magnitude,
// does not scale them) and whatever force the points carry.
constexpr double kHeldStiffness = 1e6;
// The passes' early end: twice in a row, alpha at least this factor above the last pass's and
// the RMS distance within this fraction of the last pass's.
constexpr double kLooserAlpha = 2.0;
constexpr double kUnchangedFit = 1e-3;
constexpr int kUnchangedPasses = 2;

// Each control point's force magnitude |sum over its rows of lambda n| (N) for the multipliers
// of a solve whose rows are the binding's (then the uncovered nodes').
// Per control point |f_i| from the multipliers of a solve whose binding rows were `rows`.
VecX point_forces(const std::vector<BindingRow>& rows, const VecX& lambda, Index points) {
    MatX3 f = MatX3::Zero(points, 3);
    for (size_t r = 0; r < rows.size() && static_cast<Index>(r) < lambda.size(); ++r)
        f.row(rows[r].control_point) += lambda[static_cast<Index>(r)] * rows[r].direction.transpose();
    return f.rowwise().norm();
}

double rms_distance(const Binding& b, const MatX3& points) {
    double sum = 0.0;
    Index n = 0;
    for (size_t i = 0; i < b.closest.size(); ++i) {
        if (!b.active[i] || b.closest[i].face < 0) continue;
        sum += (Vec3(points.row(static_cast<Index>(i))) - b.closest[i].point).squaredNorm();
        ++n;
    }
    return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace

solver::StaticResult identify_regularised(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                                          const solver::StaticResult& exact, const std::vector<BindingRow>& exact_rows,
                                          const RegularisedOptions& options,
                                          const solver::StaticOptions& solver_options, const Logger& logger,
                                          RegularisedReport& report) {
    if (!(options.noise_level > 0.0)) fail("regularised identification: the noise level must be positive");
    if (!(options.prior_exponent > 0.0 && options.prior_exponent <= 1.0))
        fail("regularised identification: the prior's exponent p must be in (0, 1], not {}", options.prior_exponent);
    const double sigma = options.noise_level;
    report = {};
    report.noise_level = sigma;
    const Index np = rows.control_points().positions.rows();
    if (np == 0)
        fail("regularised identification: the target gave no control points (every point lies on the rim of its "
             "data, or the stride left none); it weighs the control points' forces");
    rows.covered(exact.positions, 0.0);
    // The exact solve's forces per point, from the binding its multipliers belong to.
    VecX force = point_forces(exact_rows, exact.lambda, np);
    report.rows = exact_rows;
    report.rms_distance = rms_distance(rows.binding(), rows.control_points().positions);
    const bool exact_held = rows.holding();
    const double mean_force = std::max(force.mean(), 1e-300);
    // Nodes that did not move (hold_unmoved) are held from here (the exact rows' solution may have
    // slid them), rigidly to rounding: a held node's rows (3, after the binding's) take the
    // compliance `held_compliance` (kHeldStiffness) in every pass, outside the prior. The holds are
    // the user's statement of where the organ is supported, not data to be matched within the noise:
    // reweighted as points (as they were until stop 31), the prior shrank a held support's small
    // reactions and let it move by about the noise level.
    rows.set_holding(true);
    const double held_compliance = 1.0 / (kHeldStiffness * model.linear_stiffness().diagonal().mean());
    VecX held_force(rows.holding() ? static_cast<Index>(rows.held_nodes().size()) : 0);
    for (Index k = 0; k < held_force.size(); ++k)
        held_force[k] = exact.constraint_forces.row(rows.held_nodes()[static_cast<size_t>(k)]).norm();
    // A first alpha: every point held by the mean force moves by about sigma.
    double alpha = sigma * 1.0;  // m: with p = 1, c_i = alpha / (|f_i| + eps), so g_i = c_i |f_i| ~ alpha
    solver::StaticResult r = exact;
    const Logger quiet;  // FreezingRows keeps a reference
    // Every row is compliant: folded into the stiffness (J^T C^-1 J), one factorisation per
    // Newton step and no W (compliances spread over orders of magnitude leave conjugate
    // gradients on W + C badly conditioned, and an assembled W grows as the rows squared).
    solver::StaticOptions o = solver_options;
    o.constraints.strategy = constraints::ConstraintStrategy::Folded;
    double last_alpha = std::numeric_limits<double>::infinity(), last_ratio = 0.0;
    int unchanged_passes = 0;
    for (report.passes = 1; report.passes <= options.passes; ++report.passes) {
        VecX compliance(np);
        // The IRLS weight of the group-lp prior sum |f_i|^p: |f_i|^(p - 2), scaled by the mean force
        // so that alpha keeps its units (m).
        const auto weight = [&](double f) {
            const double e = f + options.epsilon * mean_force;
            return alpha / e * std::pow(mean_force / e, 1.0 - options.prior_exponent);
        };
        for (Index i = 0; i < np; ++i) compliance[i] = weight(force[i]);
        FreezingRows frozen(
            [&](const MatX3& x, const VecX&) {
                constraints::ConstraintSet set = rows.covered(x, alpha / mean_force);
                const Binding& b = rows.binding();
                for (size_t k = 0; k < b.row_info.size(); ++k)
                    set.compliance[static_cast<Index>(k)] = compliance[b.row_info[k].control_point];
                const Index offset = static_cast<Index>(b.row_info.size());
                set.compliance.segment(offset, 3 * held_force.size()).setConstant(held_compliance);
                return set;
            },
            1e-9, 1e-3 * sigma, std::max<Index>(1, o.max_iterations / 2), "regularised", quiet);
        solver::StaticResult next = solver::solve_static(
            model, gravity, [&](const MatX3& x, const VecX& e) { return frozen(x, e); }, o, logger,
            r.positions);
        if (!next.converged) {
            logger.info("regularised pass {}: did not converge ({}); kept the pass before", report.passes, next.message);
            if (report.passes == 1) {  // the exact solve stands, with its own holds
                rows.set_holding(exact_held);
                report.fallback = fmt::format(
                    "the first regularised pass did not converge ({}): the exact rows' solve and forces are kept",
                    next.message);
            }
            break;
        }
        r = std::move(next);
        // The points' and held nodes' forces, from the rows of the solve's last binding (the
        // binding its multipliers belong to, before re-binding at the result for the distances).
        std::vector<BindingRow> solved = rows.binding().row_info;
        const Index offset = static_cast<Index>(solved.size());
        for (Index k = 0; k < held_force.size() && offset + 3 * k + 2 < r.lambda.size(); ++k)
            held_force[k] = r.lambda.segment<3>(offset + 3 * k).norm();
        force = point_forces(solved, r.lambda, np);
        report.rows = std::move(solved);
        rows.covered(r.positions, alpha / mean_force);
        report.rms_distance = rms_distance(rows.binding(), rows.control_points().positions);
        report.alpha = alpha;
        const double ratio = report.rms_distance / sigma;
        logger.info("regularised pass {}: alpha {:.3e} m, RMS distance {:.3e} m ({:.2f} sigma), {:.1f} % of the "
                    "points carry 90 % of the force",
                    report.passes, alpha, report.rms_distance, ratio, 100.0 * [&] {
                        std::vector<double> f(force.data(), force.data() + force.size());
                        std::sort(f.begin(), f.end(), std::greater<>());
                        const double total = force.sum();
                        double sum = 0.0;
                        size_t k = 0;
                        while (k < f.size() && sum < 0.9 * total) sum += f[k++];
                        return static_cast<double>(k) / static_cast<double>(std::max<size_t>(1, f.size()));
                    }());
        const bool met = std::abs(ratio - 1.0) <= options.discrepancy_tolerance;
        // Done when the discrepancy is met twice in a row: the weights have settled with it.
        if (met && report.met) break;
        report.met = met;
        // Or when loosening the rows (alpha raised at least twofold) left the fit below the noise
        // and unchanged, twice in a row: nothing the data need is left to give up.
        const bool unchanged = !met && ratio < 1.0 && alpha >= kLooserAlpha * last_alpha &&
                               std::abs(ratio - last_ratio) <= kUnchangedFit * last_ratio;
        unchanged_passes = unchanged ? unchanged_passes + 1 : 0;
        if (unchanged_passes >= kUnchangedPasses) {
            report.below_noise = true;
            logger.info("regularised pass {}: the fit stays at {:.2f} sigma however loose the rows: done",
                        report.passes, ratio);
            break;
        }
        last_alpha = alpha;
        last_ratio = ratio;
        // The distance grows about in proportion to alpha: the secant in log space is a ratio.
        if (ratio > 0.0) alpha /= ratio;
        else alpha *= 10.0;
    }
    report.passes = std::min(report.passes, options.passes);
    report.force_sum = force.sum() + held_force.sum();  // with the holds' forces, as the plateau rule measures them
    return r;
}

PlateauResult identify_regularised_plateau(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                                           const solver::StaticResult& exact, const std::vector<BindingRow>& exact_rows,
                                           const RegularisedOptions& options,
                                           const solver::StaticOptions& solver, const Logger& logger) {
    const double base = options.noise_level;
    RegularisedOptions convex = options;
    convex.prior_exponent = 1.0;
    PlateauResult out;
    std::vector<solver::StaticResult> solves;
    std::vector<RegularisedReport> reports;
    const Logger quiet;
    bool any_met = false;
    for (int k = kFirstSweepPower; k <= kLastSweepPower && !out.chosen; ++k) {
        convex.noise_level = std::ldexp(base, k);
        RegularisedReport report;
        solves.push_back(identify_regularised(model, gravity, rows, exact, exact_rows, convex, solver, quiet, report));
        logger.info("noise-level sweep: sigma {:.3e} m, RMS distance {:.3e} m, sum of the point forces {:.4e} N{}",
                    report.noise_level, report.rms_distance, report.force_sum,
                    report.met ? "" : any_met ? " (discrepancy not met: the sweep ends)"
                                              : " (discrepancy not met: too tight, not counted)");
        out.sweep.push_back({report.noise_level, report.force_sum, report.rms_distance, report.met});
        reports.push_back(report);
        if (!report.met && any_met) break;
        any_met = any_met || report.met;
        out.chosen = choose_plateau(out.sweep);
    }
    RegularisedOptions kept = options;
    kept.noise_level = out.chosen ? reports[*out.chosen].noise_level : base;
    if (out.chosen) logger.info("noise-level sweep: the forces' plateau starts at sigma {:.3e} m", kept.noise_level);
    else logger.info("noise-level sweep: no plateau: sigma {:.3e} m kept", base);
    const size_t keep = out.chosen ? *out.chosen : static_cast<size_t>(-kFirstSweepPower);
    if (options.prior_exponent == 1.0 && keep < solves.size()) {
        out.solve = std::move(solves[keep]);
        out.report = reports[keep];
    } else {  // the level with the prior asked for (or the base level, which the sweep did not reach)
        out.solve = identify_regularised(model, gravity, rows, exact, exact_rows, kept, solver, logger, out.report);
    }
    return out;
}

std::optional<size_t> choose_plateau(const std::vector<NoiseSweepPoint>& sweep) {
    // The run of met levels after any leading unmet ones (tolerances too tight for the passes).
    size_t first = 0;
    while (first < sweep.size() && !sweep[first].met) ++first;
    std::vector<double> p;
    for (size_t k = first; k < sweep.size(); ++k) {
        if (!sweep[k].met || !(std::isfinite(sweep[k].force_sum) && sweep[k].force_sum > 0.0)) break;
        p.push_back(sweep[k].force_sum);
    }
    if (p.size() < 3) return std::nullopt;
    std::vector<double> slope(p.size() - 1);
    for (size_t k = 0; k < slope.size(); ++k) slope[k] = std::log2(p[k] / p[k + 1]);
    double knee = 0.0;  // the largest knee's slope so far
    for (size_t k = 1; k < slope.size(); ++k) {
        const size_t j = k - 1;  // a knee once its next slope is known
        const double before = j == 0 ? 0.0 : slope[j - 1];
        if (slope[j] >= before && slope[j] > slope[k] && slope[j] >= kKneeSlope) knee = std::max(knee, slope[j]);
        if (knee > 0.0 && slope[k] < 0.5 * knee) return first + k;
    }
    return std::nullopt;
}

namespace {

// The plane fitted through the points `near` (indices into points): centroid, normal (the
// direction of least spread) and two tangents.
struct TangentFrame {
    Vec3 centre, normal, t1, t2;
};

TangentFrame tangent_frame(const MatX3& points, const std::vector<Index>& near) {
    TangentFrame f;
    f.centre = Vec3::Zero();
    for (const Index j : near) f.centre += points.row(j).transpose();
    f.centre /= static_cast<double>(near.size());
    Mat3 cov = Mat3::Zero();
    for (const Index j : near) {
        const Vec3 d = points.row(j).transpose() - f.centre;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
    f.normal = eig.eigenvectors().col(0);
    f.t1 = eig.eigenvectors().col(2);
    f.t2 = eig.eigenvectors().col(1);
    return f;
}

// Each column of `values` (one row per point of `near`) fitted by a quadratic in the points'
// coordinates (u, v) over the frame's tangent plane (6 coefficients); the residuals at the
// `self`-th point, scaled for the fit's six degrees of freedom.
VecX quadratic_residual(const MatX3& points, const std::vector<Index>& near, Index self, const TangentFrame& f,
                        const MatX& values) {
    const Index k = static_cast<Index>(near.size());
    MatX A(k, 6);
    for (Index a = 0; a < k; ++a) {
        const Vec3 d = points.row(near[static_cast<size_t>(a)]).transpose() - f.centre;
        const double u = f.t1.dot(d), v = f.t2.dot(d);
        A.row(a) << 1.0, u, v, u * u, u * v, v * v;
    }
    const MatX coefficients = A.colPivHouseholderQr().solve(values);
    const double kk = static_cast<double>(k);
    return (values.row(self) - A.row(self) * coefficients).transpose() * std::sqrt(kk / (kk - 6.0));
}

// The signed height of point `self` over the quadric (a height over the neighbourhood's tangent
// plane, so that the surface's own curvature is not taken for noise), along the plane's normal
// turned to `outward`.
double quadric_residual(const MatX3& points, const std::vector<Index>& near, Index self, const Vec3& outward) {
    TangentFrame f = tangent_frame(points, near);
    if (f.normal.dot(outward) < 0.0) f.normal = -f.normal;
    MatX h(static_cast<Index>(near.size()), 1);
    for (size_t a = 0; a < near.size(); ++a) h(static_cast<Index>(a), 0) = f.normal.dot(points.row(near[a]).transpose() - f.centre);
    return quadratic_residual(points, near, self, f, h)[0];
}

// With a noise-free reference (each point's counterpart): the displacement from the reference
// to the points, each component fitted by a quadratic over the reference's tangent plane (the
// deformation is smooth where the shape need not be: a coarse surface's facets and curvature
// are in the reference and cancel), and the residual of point `self` along its normal.
double displacement_residual(const MatX3& points, const MatX3& reference, const std::vector<Index>& near, Index self,
                             const Vec3& normal) {
    MatX D(static_cast<Index>(near.size()), 3);
    for (size_t a = 0; a < near.size(); ++a) D.row(static_cast<Index>(a)) = points.row(near[a]) - reference.row(near[a]);
    const VecX e = quadratic_residual(reference, near, self, tangent_frame(reference, near), D);
    return Vec3(e).dot(normal);
}

}  // namespace

double estimate_noise_level(const MatX3& points, const MatX3& normals, Index neighbours) {
    return estimate_noise_level(points, normals, MatX3(), MatX3(), neighbours);
}

double estimate_noise_level(const MatX3& points, const MatX3& normals, const MatX3& reference,
                            const MatX3& reference_normals, Index neighbours) {
    const bool referenced = reference.rows() > 0;
    if (referenced && (reference.rows() != points.rows() || reference_normals.rows() != points.rows()))
        fail("estimate_noise_level: {} reference points for {} points", reference.rows(), points.rows());
    if (points.rows() <= neighbours) return 0.0;
    const geometry::PointTree tree(points);
    std::vector<double> residuals;
    residuals.reserve(static_cast<size_t>(points.rows()));
    for (Index i = 0; i < points.rows(); ++i) {
        // The neighbours on the same side of any crease: normals within 30 degrees of the point's,
        // in the target and, with a reference, there too.
        std::vector<Index> near;
        Index self = -1;
        for (const Index j : tree.nearest(Vec3(points.row(i)), neighbours)) {
            if (!(normals.row(j).dot(normals.row(i)) > kSameSideCosine)) continue;
            // (a point without a counterpart, NaN, takes part nowhere)
            if (referenced && !(reference_normals.row(j).dot(reference_normals.row(i)) > kSameSideCosine)) continue;
            if (j == i) self = static_cast<Index>(near.size());
            near.push_back(j);
        }
        if (near.size() < 10 || self < 0) continue;
        const Vec3 n = normals.row(i).transpose();
        residuals.push_back(std::abs(referenced ? displacement_residual(points, reference, near, self, n)
                                                : quadric_residual(points, near, self, n)));
    }
    if (residuals.empty()) return 0.0;
    // The median absolute residual of a Gaussian is 0.6745 sigma; the median ignores the few
    // points where the surface bends within the neighbourhood.
    std::nth_element(residuals.begin(), residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2), residuals.end());
    return residuals[residuals.size() / 2] / 0.6745;
}

}  // namespace bcid::registration

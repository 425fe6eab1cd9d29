// Newton iteration with the Schur-complement constrained step.
#include <bcid/solver/static_solve.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace bcid::solver {

double max_violation(const constraints::ConstraintSet& set, const VecX& lambda) {
    double worst = 0.0;
    for (Index i = 0; i < set.size(); ++i) {
        const double g = set.violation[i] + set.compliance_of(i) * (lambda.size() ? lambda[i] : 0.0);
        if (set.kinds[static_cast<size_t>(i)] == constraints::ConstraintKind::Friction) {
            // Sticking contacts must not have moved from their anchor; slipping ones slide
            // against their friction force.
            const Index last = set.friction_group_end(i);
            const Index k = set.friction_normal[static_cast<size_t>(i)];
            const double bound = lambda.size() ? set.friction[i] * std::max(0.0, lambda[k]) : 0.0;
            const VecX lambda_t = lambda.size() ? VecX(lambda.segment(i, last - i + 1)) : VecX::Zero(last - i + 1);
            const double unloaded = lambda.size() ? 1e-12 * lambda.cwiseAbs().maxCoeff() : 0.0;
            worst = std::max(worst, constraints::friction_violation(lambda_t, bound, set.violation.segment(i, last - i + 1),
                                                                    unloaded));
            i = last;
        } else if (set.kinds[static_cast<size_t>(i)] == constraints::ConstraintKind::Bilateral) {
            worst = std::max(worst, std::abs(g));
        } else {
            worst = std::max(worst, std::max(0.0, -g));
            if (lambda.size() && lambda[i] > 0.0) worst = std::max(worst, std::abs(g));
        }
    }
    return worst;
}

double relative_residual(const StaticResult& result) {
    const double q = result.load > 0.0 ? result.residual / result.load : result.residual;
    return std::isfinite(q) ? q : std::numeric_limits<double>::infinity();
}

std::string to_string(LoadScale scale) {
    switch (scale) {
        case LoadScale::External: return "external forces";
        case LoadScale::Constraint: return "constraint forces";
        case LoadScale::Elastic: return "elastic forces";
    }
    return "unknown";
}

namespace {

constexpr double kDivergedStep = 10.0;
// A step that undoes the previous one to within this fraction of its size reverses it
// (StaticOptions::halve_reversing_steps).
constexpr double kReversingStep = 0.1;
// A step solved again with its own contact forces in the curvature is kept if it is at most this
// many times as long as the step it revises (curvature_passes).
constexpr double kCurvatureStepGrowth = 1.0;
// A residual that fell at each of this many iterations by a mean factor under kSteadyRate
// converges steadily (StaticOptions::extend_while_converging).
constexpr size_t kSteadyIterations = 10;
constexpr double kSteadyRate = 0.95;
// Residuals below this many E d^2 (d the bounding-box diagonal) are rounding.
constexpr double kResidualFloor = 1e-14;  // a step beyond this many body diagonals is divergence

// Default proximal stiffness of extra dofs relative to the mean diagonal of K: small, so that a
// body held by contacts settles by a factor of about k / (k + k_contact) per Newton iteration.
constexpr double kDefaultProximal = 1e-3;
// Halvings of a step kept from inverting elements (2^-30 of the step at most).
constexpr Index kMaxInversionHalvings = 30;
// The smallest share of its volume an element may keep after one such step.
constexpr double kMinVolumeFraction = 0.1;

// What a failed solve adds when elements are inverted at its last state (nothing when none is).
std::string inverted_note(const fem::CorotationalModel& model, const MatX3& u) {
    const Index inverted = model.count_inverted_elements(u);
    if (inverted == 0) return "";
    if (model.material().law == fem::MaterialLaw::Corotational)
        return fmt::format("; {} of {} elements are inverted (det F <= 0): the co-rotational law lets an "
                           "element pass through zero volume at a finite energy, so a body compressed this "
                           "far may have no equilibrium nearby; the neo-Hookean law (material.law "
                           "\"neo_hookean\"; bcid register --law neo_hookean) resists inversion",
                           inverted, model.tets().rows());
    return fmt::format("; {} of {} elements are inverted (det F <= 0), where the {} law has no energy",
                       inverted, model.tets().rows(), fem::to_string(model.material().law));
}

double load_of(const VecX& f) {
    double total = 0.0;
    for (Index i = 0; i < f.size() / 3; ++i) total += f.segment<3>(3 * i).norm();
    for (Index i = 3 * (f.size() / 3); i < f.size(); ++i) total += std::abs(f[i]);
    return total;
}

// [K 0; 0 diag(k)]: the mesh stiffness followed by the proximal stiffness of the extra dofs,
// with explicit zeros coupling the extra dofs to the coupled nodes (so that the augmentation of
// contact rows on rigid bodies adds into the pattern instead of changing it).
void append_diagonal(const SparseMatrix& K, const VecX& k, const std::vector<Index>& coupled,
                     SparseMatrix& out) {
    const Index n = K.rows(), m = k.size();
    std::vector<Triplet> t;
    t.reserve(static_cast<size_t>(K.nonZeros() + m + 6 * m * static_cast<Index>(coupled.size())));
    for (int c = 0; c < K.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(K, c); it; ++it)
            t.emplace_back(static_cast<int>(it.row()), c, it.value());
    for (Index i = 0; i < m; ++i) {
        const int e = static_cast<int>(n + i);
        for (Index j = 0; j < m; ++j) t.emplace_back(e, static_cast<int>(n + j), i == j ? k[i] : 0.0);
        for (const Index node : coupled)
            for (int a = 0; a < 3; ++a) {
                t.emplace_back(e, static_cast<int>(3 * node + a), 0.0);
                t.emplace_back(static_cast<int>(3 * node + a), e, 0.0);
            }
    }
    out.resize(n + m, n + m);
    out.setFromTriplets(t.begin(), t.end());
}

// Iterations a steady linear convergence needs from `residual` down to `target`: the residual
// fell at each of the last kSteadyIterations iterations, by a mean factor under kSteadyRate.
// 0 when it did not.
Index iterations_to_converge(const std::vector<IterationRecord>& history, double residual, double target) {
    const size_t n = history.size();
    if (n < kSteadyIterations || !(residual > target) || !(target > 0.0)) return 0;
    double later = residual;
    for (size_t i = n; i-- > n - kSteadyIterations;) {
        if (!(history[i].residual > later)) return 0;
        later = history[i].residual;
    }
    const double rate = std::pow(residual / history[n - kSteadyIterations].residual, 1.0 / kSteadyIterations);
    if (!(rate < kSteadyRate)) return 0;
    return static_cast<Index>(std::ceil(std::log(target / residual) / std::log(rate))) + 2;
}

}  // namespace

StaticResult solve_static(const fem::CorotationalModel& model, const VecX& external_forces,
                          const ConstraintFunction& constraint_rows, const StaticOptions& options,
                          const Logger& logger, const MatX3& initial_positions,
                          const ExtraDofs& extra) {
    BCID_ASSERT(external_forces.size() == model.num_dofs(), "external force size");
    const Index n = model.num_dofs();
    const Index ne = extra.initial.size();
    BCID_ASSERT(extra.external_forces.size() == ne && extra.proximal_stiffness.size() == ne,
                "extra dof sizes");
    StaticResult result;
    const MatX3& X = model.rest_positions();
    if (initial_positions.rows() != 0 && initial_positions.rows() != X.rows())
        fail("{} initial positions for {} nodes: one row per node, or none for the rest positions",
             initial_positions.rows(), X.rows());
    if (!initial_positions.allFinite()) fail("the initial positions are not all finite");
    // The state is the displacement u (x = X + u), which keeps the digits of small motions.
    MatX3 u = initial_positions.rows() ? MatX3(initial_positions - X) : MatX3(MatX3::Zero(X.rows(), 3));
    VecX e = extra.initial;
    const double diagonal = bounding_box_diagonal(X);
    const double violation_tol =
        options.violation_tolerance > 0.0 ? options.violation_tolerance : 1e-12 * diagonal;
    constraints::ConstraintSolverOptions csolver = options.constraints;
    csolver.gauss_seidel.violation_tolerance =
        std::min(csolver.gauss_seidel.violation_tolerance, 0.1 * violation_tol);

    linalg::SparseSolver solver(options.backend);
    VecX f_all(n + ne);
    f_all << external_forces, extra.external_forces;
    const double external_load = load_of(f_all);
    VecX lambda;
    fem::ModelEvaluation eval;  // reused across iterations: no reallocation of K
    const bool deferred_stiffness = model.material().law == fem::MaterialLaw::Corotational;
    SparseMatrix K_all;
    VecX k_extra = extra.proximal_stiffness;
    VecX previous_step;
    Index budget = options.max_iterations;  // extended once at most (extend_while_converging)
    double first_step = 0.0;  // |dx|_inf of the first step (m)
    for (Index k = 0;; ++k) {
        const constraints::ConstraintSet set = constraint_rows(X + u, e);
        BCID_ASSERT(set.size() == 0 || set.jacobian.cols() == n + ne, "constraint dof count");
        if (lambda.size() != set.size()) lambda = VecX::Zero(set.size());
        // The co-rotational law's stiffness is assembled only once the iteration is known to
        // step (from the states the forces' pass kept): the converged one needs none.
        if (deferred_stiffness) model.evaluate_forces_into(u, eval);
        else model.evaluate_into(u, options.tangent, true, eval);
        result.strain_energy = eval.strain_energy;  // every exit below leaves u as it is here
        VecX r(n + ne);
        r << eval.internal_forces + external_forces, extra.external_forces;
        const VecX constraint_force = set.size() ? VecX(set.jacobian.transpose() * lambda) : VecX::Zero(n + ne);
        // The load scale exists in every case, gravity or not: the largest of the external load,
        // the constraint forces and the elastic forces (sums of nodal magnitudes).
        const double scales[3] = {external_load, load_of(constraint_force), load_of(eval.internal_forces)};
        const int source = static_cast<int>(std::max_element(scales, scales + 3) - scales);
        result.load = scales[source];
        result.load_source = source == 0 ? LoadScale::External : source == 1 ? LoadScale::Constraint : LoadScale::Elastic;
        result.residual = (r + constraint_force).norm();
        result.violation = max_violation(set, lambda);
        result.lambda = lambda;
        result.constraints = set;
        IterationRecord record;
        record.iteration = k;
        record.residual = result.residual;
        record.violation = result.violation;
        // Below the rounding floor of the elastic forces a residual is met whatever the scale (a
        // body moved rigidly has elastic forces of rounding size only).
        const double floor = kResidualFloor * model.material().young_modulus * diagonal * diagonal;
        const bool force_ok = result.residual <= std::max(options.relative_tolerance * result.load, floor);
        if (force_ok && result.violation <= violation_tol) {
            result.converged = true;
            if (deferred_stiffness) result.element_von_mises = model.element_von_mises(eval);
            result.history.push_back(record);
            logger.info("newton {:3d}/{}: residual {:.3e} N ({:.2e} of load), violation {:.2e} m: converged "
                        "(load scale {:.3e} N, {})",
                        k, budget, result.residual,
                        result.load > 0 ? result.residual / result.load : 0.0, result.violation,
                        result.load, to_string(result.load_source));
            logger.progress({"newton", k, budget, result.residual,
                             result.load > 0 ? result.residual / result.load : 0.0,
                             result.violation, true});
            break;
        }
        if (options.stop && options.stop()) {
            result.history.push_back(record);
            result.message = "stopped";
            break;
        }
        if (k == budget && budget == options.max_iterations && options.extend_while_converging &&
            result.violation <= violation_tol) {
            // Newton on a fallback tangent converges linearly: where the residual falls steadily
            // and would meet the tolerance within as many iterations again, it goes on.
            const Index more = iterations_to_converge(result.history, result.residual,
                                                      std::max(options.relative_tolerance * result.load, floor));
            if (more > 0 && more <= options.max_iterations) {
                budget = k + more;
                logger.info("newton: the residual falls steadily ({:.3e} N); {} more iterations", result.residual, more);
            }
        }
        if (k == budget) {
            result.history.push_back(record);
            result.message = fmt::format(
                "Newton did not converge in {} iterations (residual {:.3e} N = {:.2e} of the load, "
                "tolerance {:.1e}; violation {:.2e} m)",
                budget, result.residual,
                result.load > 0 ? result.residual / result.load : 0.0, options.relative_tolerance,
                result.violation);
            result.message += inverted_note(model, u);
            if (set.has_friction() && !result.constraint_report.converged)
                result.message += fmt::format(
                    "; the friction rows were not met either (the constraint solver stopped at "
                    "{:.3e} m): friction that cannot hold a body leaves no static equilibrium (it "
                    "slides)", result.constraint_report.violation);
            break;
        }
        if (deferred_stiffness) model.assemble_stiffness_into(options.tangent, eval);
        // The rows' curvature, with the multipliers of the last step when the rows are the same (or
        // the step's own, below):
        // K - lambda H (a contact pressed on a convex obstacle softens tangentially).
        const VecX* curvature_lambda = &lambda;
        const auto add_curvature = [&](SparseMatrix& K) {
            if (set.curvature.empty() || curvature_lambda->size() != set.size()) return;
            for (const constraints::RowCurvature& c : set.curvature) {
                const double l = (*curvature_lambda)[c.row];
                if (l == 0.0) continue;
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) {
                        const double v = -l * c.hessian(i, j);
                        if (c.column_dof >= 0) {
                            K.coeffRef(c.node_dof + i, c.column_dof + j) += v;
                            continue;
                        }
                        K.coeffRef(c.node_dof + i, c.node_dof + j) += v;
                        if (c.body_dof < 0) continue;
                        K.coeffRef(c.node_dof + i, c.body_dof + j) -= v;
                        K.coeffRef(c.body_dof + i, c.node_dof + j) -= v;
                        K.coeffRef(c.body_dof + i, c.body_dof + j) += v;
                    }
            }
        };
        const auto take_step = [&]() {
            if (ne == 0) {
                add_curvature(eval.stiffness);
                return constraints::constrained_step(eval.stiffness, r, set, solver, csolver, lambda);
            }
            for (Index i = 0; i < ne; ++i)
                if (!(k_extra[i] > 0.0)) k_extra[i] = kDefaultProximal * eval.stiffness.diagonal().mean();
            append_diagonal(eval.stiffness, k_extra, extra.coupled_nodes, K_all);
            add_curvature(K_all);
            return constraints::constrained_step(K_all, r, set, solver, csolver, lambda);
        };
        // Near convergence the tangent changes little: the last factorisation preconditions it.
        csolver.reuse_factor_tolerance = 0.0;
        if (options.reuse_factor_below > 0.0 && first_step > 0.0 && previous_step.size() > 0 &&
            previous_step.cwiseAbs().maxCoeff() <= options.reuse_factor_below * first_step && result.load > 0.0)
            csolver.reuse_factor_tolerance = std::min(1e-2, result.residual / result.load);
        constraints::ConstrainedStep step = take_step();
        if (!step.factor.success && options.tangent == fem::Tangent::Consistent) {
            // The consistent tangent can be indefinite far from equilibrium (compressed
            // elements); the R K R^T tangent is positive semi-definite.
            record.fell_back_to_rkr = true;
            if (deferred_stiffness) model.assemble_stiffness_into(options.fallback_tangent, eval);
            else model.evaluate_into(u, options.fallback_tangent, true, eval);
            step = take_step();
        }
        // The rows' curvature was taken with the last multipliers. A contact that the step makes
        // or releases changes it: the step's tangent is then not the one at its own active set,
        // and Newton can cycle, a row made and released every few steps (stop 43: a kidney
        // pressed by a ball, a face point beside the ball, the same five states over and over
        // at a quarter of the thickness). The step is solved again with its own multipliers in
        // the curvature until the active set of those rows holds (StaticOptions::curvature_passes).
        // If it does not hold within those passes, the first step stands: its path is the one
        // Newton took before (the passes would otherwise steer it onto other branches, as on a
        // beam resting on a frictionless ball and a tilted box).
        const auto contacts_changed = [&](const VecX& used, const VecX& got) {
            for (const constraints::RowCurvature& c : set.curvature)
                if (set.kinds[static_cast<size_t>(c.row)] == constraints::ConstraintKind::Unilateral &&
                    (used[c.row] > 0.0) != (got[c.row] > 0.0))
                    return true;
            return false;
        };
        if (options.curvature_passes > 0 && step.factor.success && !set.curvature.empty() &&
            lambda.size() == set.size() && step.lambda.size() == set.size() && step.lambda.allFinite() &&
            contacts_changed(lambda, step.lambda)) {
            constraints::ConstrainedStep candidate = step;
            VecX step_lambda;
            int passes = 0;
            bool settled = false;
            const fem::Tangent tangent = record.fell_back_to_rkr ? options.fallback_tangent : options.tangent;
            while (passes < options.curvature_passes && !settled) {
                step_lambda = candidate.lambda;
                curvature_lambda = &step_lambda;
                if (deferred_stiffness) model.assemble_stiffness_into(tangent, eval);
                else model.evaluate_into(u, tangent, true, eval);
                constraints::ConstrainedStep again = take_step();
                // Kept only if its contact forces were solved and it stays near the step it revises.
                if (!again.factor.success || !again.dx.allFinite() || !again.lambda.allFinite() ||
                    !again.report.converged ||
                    again.dx.cwiseAbs().maxCoeff() > kCurvatureStepGrowth * candidate.dx.cwiseAbs().maxCoeff())
                    break;
                candidate = std::move(again);
                ++passes;
                settled = !contacts_changed(step_lambda, candidate.lambda);
            }
            if (settled) {
                step = std::move(candidate);
                record.curvature_passes = passes;
            }
            curvature_lambda = &lambda;
        }
        if (!step.factor.success) {
            result.history.push_back(record);
            result.message = fmt::format("Newton iteration {}: the stiffness is singular or not "
                                         "positive definite ({}); is the body held enough?",
                                         k, step.factor.message);
            result.message += inverted_note(model, u);
            break;
        }
        if (!step.dx.allFinite()) {
            result.history.push_back(record);
            // Where the non-finite value came from: the forces, the rows, the stiffness, the
            // rows' multipliers (the constraint solver) or the linear solve.
            const Eigen::Map<const VecX> jacobian(set.jacobian.valuePtr(), set.jacobian.nonZeros());
            const char* origin = "the linear solve";
            if (!r.allFinite()) origin = "the forces";
            else if (!set.violation.allFinite() || !jacobian.allFinite()) origin = "the rows";
            else if (!eval.stiffness.coeffs().allFinite()) origin = "the stiffness";
            else if (!step.lambda.allFinite()) origin = "the rows' multipliers";
            result.message = fmt::format("Newton iteration {}: the step is not finite (from {})", k, origin) +
                             inverted_note(model, u);
            break;
        }
        record.step = step.dx.cwiseAbs().maxCoeff();
        if (first_step == 0.0) first_step = record.step;
        record.constraint_iterations = step.report.iterations;
        record.reused_factor_iterations = step.reused_factor_iterations;
        result.constraint_report = step.report;
        result.history.push_back(record);
        if (record.step > kDivergedStep * diagonal && !(options.max_step_fraction > 0.0)) {
            // No quasi-static step moves a node by ten times the body's size: Newton diverged.
            result.message = fmt::format(
                "Newton diverged at iteration {}: a step of {:.3e} m, {:.0f} times the body's "
                "bounding-box diagonal (residual {:.3e} N = {:.2e} of the load)",
                k, record.step, record.step / diagonal, result.residual,
                result.load > 0 ? result.residual / result.load : 0.0);
            result.message += inverted_note(model, u);
            break;
        }
        logger.progress({"newton", k, budget, result.residual,
                         result.load > 0 ? result.residual / result.load : 0.0, result.violation,
                         false});
        logger.info("newton {:3d}/{}: residual {:.3e} N ({:.2e} of load), violation {:.2e} m, step "
                    "{:.2e} m, constraint solver {} it{}{}",
                    k, budget, result.residual,
                    result.load > 0 ? result.residual / result.load : 0.0,
                    result.violation, record.step, step.report.iterations,
                    // The hyperelastic laws have no R K R^T: their fallback is the projected tangent.
                    record.fell_back_to_rkr ? options.fallback_tangent == fem::Tangent::Projected || !deferred_stiffness
                                                  ? " (projected tangent)" : " (R K R^T tangent)" : "",
                    (step.reused_factor_iterations > 0
                         ? fmt::format(", last factorisation reused ({} CG it)", step.reused_factor_iterations)
                         : std::string()) +
                        (record.curvature_passes > 0
                             ? fmt::format(", solved again with its contacts' new curvature ({}x)", record.curvature_passes)
                             : std::string()));
        double alpha = 1.0;
        if (options.constraint_merit) {
            // Backtracking on the merit: the step is halved until the merit decreases.
            fem::ModelEvaluation trial;
            const auto merit = [&](double a) {
                const MatX3 ut = u + a * as_rows(VecX(step.dx.head(n)));
                model.evaluate_into(ut, fem::Tangent::RotatedLinear, false, trial);
                return trial.strain_energy - external_forces.dot(flat(ut)) + options.constraint_merit(X + ut);
            };
            const double phi0 = merit(0.0);
            double phi = merit(1.0);
            Index halvings = 0;
            while (!(phi < phi0) && halvings < options.max_backtracks) {
                alpha *= 0.5;
                phi = merit(alpha);
                ++halvings;
            }
            if (halvings > 0) logger.debug("newton {:3d}: line search took {:.3g} of the step", k, alpha);
        }
        if (options.max_step_fraction > 0.0 && record.step > options.max_step_fraction * diagonal) {
            alpha = std::min(alpha, options.max_step_fraction * diagonal / record.step);
            logger.debug("newton {:3d}: the step of {:.3e} m shortened to {:.3g} of it", k, record.step, alpha);
        }
        if (options.step_limit) {
            const double limit = options.step_limit(X + u, e, step.dx);
            if (limit < alpha) {
                alpha = std::max(limit, 0.0);
                ++result.limited_steps;
            }
        }
        if (options.halve_reversing_steps && previous_step.size() == step.dx.size() && record.step > 0.0 &&
            (step.dx + previous_step).cwiseAbs().maxCoeff() < kReversingStep * record.step) {
            // The step undoes the last one (an active set flipping back and forth, a contact that
            // comes and goes): Newton alternates between two states; half a step lands between.
            alpha = std::min(alpha, 0.5);
            ++result.halved_reversing_steps;
            logger.debug("newton {:3d}: the step undoes the last one: half of it taken", k);
        }
        if (model.material().law == fem::MaterialLaw::NeoHookean || options.keep_from_inverting) {
            // The neo-Hookean energy is infinite where an element inverts: a step that would
            // invert one from a state with none is halved until it does not (StaticOptions::
            // keep_from_inverting).
            const VecX J = model.volume_ratios(u);
            const bool none_inverted = (J.array() > 0.0).all();
            // The step may shrink no element below a tenth of its volume at once: its energy
            // and stiffness blow up as J -> 0 (fraction to the boundary).
            // (With every J > 0 this refuses inversion too.)
            const auto too_far = [&](double a) {
                const VecX Jt = model.volume_ratios(u + a * as_rows(VecX(step.dx.head(n))));
                return (Jt.array() <= kMinVolumeFraction * J.array()).any();
            };
            Index halvings = 0;
            while (none_inverted && halvings < kMaxInversionHalvings && too_far(alpha)) {
                alpha *= 0.5;
                ++halvings;
            }
            if (halvings > 0)
                logger.debug("newton {:3d}: the step halved {} times so that no element inverts or keeps less "
                             "than {:.0f} % of its volume", k, halvings, 100.0 * kMinVolumeFraction);
        }
        previous_step = step.dx;
        result.history.back().step_fraction = alpha;
        result.last_step = alpha * step.dx;
        flat(u) += alpha * step.dx.head(n);
        e += alpha * step.dx.tail(ne);
        lambda = alpha * step.lambda + (1.0 - alpha) * (lambda.size() == step.lambda.size() ? lambda : VecX::Zero(step.lambda.size()));
        result.iterations = k + 1;
    }
    if (result.halved_reversing_steps > 0)
        logger.info("newton: {} step{} that undid the one before {} halved", result.halved_reversing_steps,
                    result.halved_reversing_steps == 1 ? "" : "s", result.halved_reversing_steps == 1 ? "was" : "were");
    result.displacements = u;
    result.positions = X + u;
    result.extra = e;
    const VecX f_c = result.constraints.size() ? VecX(result.constraints.jacobian.transpose() * result.lambda)
                                               : VecX::Zero(n + ne);
    result.constraint_forces = as_rows(VecX(f_c.head(n)));
    result.extra_constraint_forces = f_c.tail(ne);
    return result;
}

}  // namespace bcid::solver

// Newton iteration with the Schur-complement constrained step.
#include <bcid/simulation/static_solve.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::simulation {

double max_violation(const constraints::ConstraintSet& set, const VecX& lambda) {
    double worst = 0.0;
    for (Index i = 0; i < set.size(); ++i) {
        const double g = set.violation[i] + set.compliance_of(i) * (lambda.size() ? lambda[i] : 0.0);
        if (set.kinds[static_cast<size_t>(i)] == constraints::ConstraintKind::Bilateral) {
            worst = std::max(worst, std::abs(g));
        } else {
            worst = std::max(worst, std::max(0.0, -g));
            if (lambda.size() && lambda[i] > 0.0) worst = std::max(worst, std::abs(g));
        }
    }
    return worst;
}

namespace {

// Potential energy Pi(u) = strain energy - f_ext . u (J).
double potential(const fem::CorotationalModel& model, const VecX& f_ext, const MatX3& u) {
    return model.evaluate(u, fem::Tangent::RotatedLinear, false).strain_energy - f_ext.dot(flat(u));
}

// Armijo backtracking on m(a) = Pi(u + a dx) - (1 - a) lambda^T g; m'(0) = -dx^T K dx < 0 for a
// Newton step. Returns the step factor; 1 when the full step decreases the merit enough or when
// the energy differences are at rounding level (close to equilibrium).
double line_search(const fem::CorotationalModel& model, const VecX& f_ext, const MatX3& u,
                   const constraints::ConstrainedStep& step, const constraints::ConstraintSet& set,
                   double strain_energy, const VecX& r) {
    const double pi0 = strain_energy - f_ext.dot(flat(u));
    const double lg = set.size() ? step.lambda.dot(set.violation) : 0.0;
    const double slope = -r.dot(step.dx) + lg;
    const double scale = std::abs(strain_energy) + std::abs(f_ext.dot(flat(u))) + std::abs(lg);
    if (!(slope < -1e-10 * scale)) return 1.0;  // not a clear descent, or at rounding level
    double alpha = 1.0;
    for (int k = 0; k < 12; ++k, alpha *= 0.5) {
        MatX3 trial = u;
        flat(trial) += alpha * step.dx;
        const double merit = potential(model, f_ext, trial) - (1.0 - alpha) * lg;
        if (merit <= pi0 - lg + 1e-4 * alpha * slope) return alpha;
    }
    return 1.0;  // no decrease found: take the Newton step
}

double load_of(const VecX& f) {
    double total = 0.0;
    for (Index i = 0; i < f.size() / 3; ++i) total += f.segment<3>(3 * i).norm();
    return total;
}
}  // namespace

StaticResult solve_static(const fem::CorotationalModel& model, const VecX& external_forces,
                          const ConstraintFunction& constraint_rows, const StaticOptions& options,
                          const Logger& logger, const MatX3& initial_positions) {
    BCID_ASSERT(external_forces.size() == model.num_dofs(), "external force size");
    StaticResult result;
    const MatX3& X = model.rest_positions();
    // The state is the displacement u (x = X + u), which keeps the digits of small motions.
    MatX3 u = initial_positions.rows() ? MatX3(initial_positions - X) : MatX3(MatX3::Zero(X.rows(), 3));
    const double diagonal = (X.colwise().maxCoeff() - X.colwise().minCoeff()).norm();
    const double violation_tol =
        options.violation_tolerance > 0.0 ? options.violation_tolerance : 1e-12 * diagonal;
    constraints::ConstraintSolverOptions csolver = options.constraints;
    csolver.gauss_seidel.violation_tolerance =
        std::min(csolver.gauss_seidel.violation_tolerance, 0.1 * violation_tol);

    linalg::SparseSolver solver(options.backend);
    const double external_load = load_of(external_forces);
    VecX lambda;
    fem::ModelEvaluation eval;  // reused across iterations: no reallocation of K
    for (Index k = 0;; ++k) {
        const constraints::ConstraintSet set = constraint_rows(X + u);
        if (lambda.size() != set.size()) lambda = VecX::Zero(set.size());
        model.evaluate_into(u, options.tangent, true, eval);
        const VecX r = eval.internal_forces + external_forces;
        const VecX constraint_force = set.size() ? VecX(set.jacobian.transpose() * lambda) : VecX::Zero(r.size());
        // With no external load (e.g. registration without gravity) the constraint forces set
        // the scale.
        result.load = external_load > 0.0 ? external_load : load_of(constraint_force);
        result.residual = (r + constraint_force).norm();
        result.violation = max_violation(set, lambda);
        result.lambda = lambda;
        result.constraints = set;
        IterationRecord record;
        record.iteration = k;
        record.residual = result.residual;
        record.violation = result.violation;
        const bool force_ok = result.load > 0.0
                                  ? result.residual <= options.relative_tolerance * result.load
                                  : result.residual <= 1e-14 * model.material().young_modulus * diagonal * diagonal;
        if (force_ok && result.violation <= violation_tol) {
            result.converged = true;
            result.history.push_back(record);
            logger.info("newton {:3d}: residual {:.3e} N ({:.2e} of load), violation {:.2e} m: converged",
                        k, result.residual, result.load > 0 ? result.residual / result.load : 0.0,
                        result.violation);
            break;
        }
        if (k == options.max_iterations) {
            result.history.push_back(record);
            result.message = fmt::format(
                "Newton did not converge in {} iterations (residual {:.3e} N = {:.2e} of the load, "
                "tolerance {:.1e}; violation {:.2e} m)",
                options.max_iterations, result.residual,
                result.load > 0 ? result.residual / result.load : 0.0, options.relative_tolerance,
                result.violation);
            break;
        }
        constraints::ConstrainedStep step =
            constraints::constrained_step(eval.stiffness, r, set, solver, csolver, lambda);
        if (!step.factor.success && options.tangent == fem::Tangent::Consistent) {
            // The consistent tangent can be indefinite far from equilibrium (compressed
            // elements); the R K R^T tangent is positive semi-definite.
            record.fell_back_to_rkr = true;
            model.evaluate_into(u, fem::Tangent::RotatedLinear, true, eval);
            step = constraints::constrained_step(eval.stiffness, r, set, solver, csolver, lambda);
        }
        if (!step.factor.success) {
            result.history.push_back(record);
            result.message = fmt::format("Newton iteration {}: the stiffness is singular or not "
                                         "positive definite ({}); is the body held enough?",
                                         k, step.factor.message);
            break;
        }
        if (!step.dx.allFinite()) {
            result.history.push_back(record);
            result.message = fmt::format("Newton iteration {}: the step is not finite", k);
            break;
        }
        if (options.line_search) {
            record.step_length = line_search(model, external_forces, u, step, set, eval.strain_energy, r);
            step.dx *= record.step_length;
        }
        record.step = step.dx.cwiseAbs().maxCoeff();
        record.constraint_iterations = step.report.iterations;
        result.history.push_back(record);
        logger.info("newton {:3d}: residual {:.3e} N ({:.2e} of load), violation {:.2e} m, step "
                    "{:.2e} m{}, constraint solver {} it{}",
                    k, result.residual, result.load > 0 ? result.residual / result.load : 0.0,
                    result.violation, record.step,
                    record.step_length < 1.0 ? fmt::format(" (x{:g})", record.step_length) : "",
                    step.report.iterations, record.fell_back_to_rkr ? " (R K R^T tangent)" : "");
        flat(u) += step.dx;
        lambda = step.lambda;
        result.iterations = k + 1;
    }
    result.displacements = u;
    result.positions = X + u;
    result.constraint_forces = result.constraints.size()
                                   ? constraints::nodal_forces(result.constraints, result.lambda)
                                   : MatX3::Zero(model.num_nodes(), 3);
    return result;
}

}  // namespace bcid::simulation

// The registration loop: bind, build the sliding rows, Newton step with the Schur-complement
// constraint solve, re-bind, until equilibrium; then read the forces.
#include <bcid/registration/registration.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <algorithm>
#include <chrono>

namespace bcid::registration {

namespace {

// FE creases count from this fraction of the target's sharp angle.
constexpr double kFeatureHysteresis = 0.8;

double mean_edge_length(const MatX3& x, const MatX3i& faces) {
    double sum = 0.0;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) sum += (x.row(faces(f, k)) - x.row(faces(f, (k + 1) % 3))).norm();
    return sum / static_cast<double>(3 * faces.rows());
}

double diagonal_of(const MatX3& points) {
    return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
}

// Refuses a target in other units or far from the source (unless it is to be aligned).
void check_overlap(const RegistrationProblem& p, const MatX3& target, const mesh::SurfaceMesh& source,
                   bool aligned) {
    const double ds = diagonal_of(source.positions), dt = diagonal_of(target);
    const double ratio = dt / ds;
    if (ratio > 5.0 || ratio < 0.2)
        fail("{}: the target is {:.3g} times the size of the source {} ({:.3g} m vs {:.3g} m): "
             "are they in different length units? (set the length unit of each)",
             p.target_name, ratio, p.source_name, dt, ds);
    if (aligned) return;
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    double mean = 0.0;
    for (const auto& cp : surface.closest_points(target)) mean += std::abs(cp.signed_distance);
    mean /= static_cast<double>(target.rows());
    if (mean > 0.25 * ds)
        fail("{}: the target does not overlap the source {} (mean distance {:.3g} m for a source "
             "of size {:.3g} m); align them first (align / --align) or check the frames",
             p.target_name, p.source_name, mean, ds);
}

// The last four states of an iteration, to recognise re-binding that only cycles: the state
// comes back to within a tenth of the last step of where it was two to four steps before.
class StateHistory {
public:
    struct Visit {
        std::optional<double> step;  ///< |x - previous|_inf, none for the first state
        bool cycles = false;
    };
    Visit add(const MatX3& x) {
        Visit v;
        if (!m_states.empty()) {
            v.step = (x - m_states.back()).cwiseAbs().maxCoeff();
            for (size_t j = 2; j <= m_states.size(); ++j)
                v.cycles = v.cycles || (x - m_states[m_states.size() - j]).cwiseAbs().maxCoeff() < 0.1 * *v.step;
        }
        m_states.push_back(x);
        if (m_states.size() > 4) m_states.erase(m_states.begin());
        return v;
    }

private:
    std::vector<MatX3> m_states;
};

// The rows of a binding, each correcting at most max_correction (so that the surface approaches
// the target through several re-bindings); at debug level, the row with the largest gap and
// where it is bound (`where(row)` says which point and how).
template <typename Where>
constraints::ConstraintSet limited_rows(const Binding& b, double max_correction, const Logger& logger,
                                        const char* phase, const Where& where) {
    constraints::ConstraintSet set = b.rows;
    if (logger.enabled() && set.size() > 0) {
        Index worst = 0;
        set.violation.cwiseAbs().maxCoeff(&worst);
        const BindingRow& r = b.row_info[static_cast<size_t>(worst)];
        const geometry::ClosestPoint& cp = b.closest[static_cast<size_t>(r.control_point)];
        logger.debug("{}: largest gap {:.3e} m at {}, {})", phase, set.violation[worst], where(r, cp),
                     cp.feature == geometry::Feature::Face   ? "inside"
                     : cp.feature == geometry::Feature::Edge ? "edge"
                                                             : "vertex");
    }
    for (Index i = 0; i < set.size(); ++i)
        set.violation[i] = std::clamp(set.violation[i], -max_correction, max_correction);
    return set;
}

// Wraps a re-binding rows function. Once re-binding only flips between equivalent matches (the
// positions come back to where they were two to four iterations ago), keeps the state creeping
// by tiny steps, has had `budget` re-bindings, or every row is met to `settled` (m), the bindings
// are frozen: each row keeps its points, weights and normal, so it is linear in x (g = g0 + J x)
// and Newton finishes without further flips ("bindings at rest").
class FreezingRows {
public:
    FreezingRows(solver::ConstraintFunction rows, double settled, double creep, Index budget,
                 std::string phase, const Logger& logger)
        : m_rows(std::move(rows)), m_settled(settled), m_creep(creep), m_budget(budget),
          m_phase(std::move(phase)), m_logger(logger) {}

    constraints::ConstraintSet operator()(const MatX3& x, const VecX& extra) {
        if (m_frozen) {
            constraints::ConstraintSet set = *m_frozen;
            set.violation = m_offset + set.jacobian * flat(x);
            return set;
        }
        constraints::ConstraintSet set = m_rows(x, extra);
        const bool settled = set.size() > 0 && set.violation.cwiseAbs().maxCoeff() < m_settled;
        const StateHistory::Visit visit = m_history.add(x);
        const bool cycling = visit.cycles;
        // Or creeping: re-binding keeps the state moving by tiny steps without settling.
        if (visit.step) m_creeping = *visit.step < m_creep ? m_creeping + 1 : 0;
        const bool creeping = m_creeping >= 5;
        const bool spent = ++m_bindings >= m_budget;
        if (settled || cycling || creeping || spent) {
            m_frozen = set;
            m_offset = set.violation - set.jacobian * flat(x);
            m_logger.info("{}: bindings frozen ({})", m_phase,
                          settled   ? "rows met"
                          : cycling ? "re-binding cycles"
                          : creeping ? "re-binding creeps"
                                     : fmt::format("after {} re-bindings", m_bindings));
        }
        return set;
    }

private:
    solver::ConstraintFunction m_rows;
    double m_settled;
    double m_creep;
    Index m_budget;
    Index m_creeping = 0;
    Index m_bindings = 0;
    std::string m_phase;
    const Logger& m_logger;
    StateHistory m_history;
    std::optional<constraints::ConstraintSet> m_frozen;
    VecX m_offset;
};

}  // namespace

RegistrationResult register_mesh(const RegistrationProblem& problem,
                                 const RegistrationOptions& options, const Logger& logger) {
    const auto start = std::chrono::steady_clock::now();
    mesh::check_closed_manifold(problem.target, problem.target_name);
    // A closed target whose triangles all face inwards (as some exporters write them) is turned
    // outwards: normal-compatible binding needs the orientation of the source's boundary.
    mesh::SurfaceMesh target_mesh = problem.target;
    if (mesh::enclosed_volume(target_mesh) < 0.0) {
        target_mesh.faces.col(1).swap(target_mesh.faces.col(2));
        logger.warn("{}: its triangles face inwards (enclosed volume {:.3e} m^3); turned outwards",
                    problem.target_name, mesh::enclosed_volume(problem.target));
    }
    const MatX3i& target_faces = target_mesh.faces;
    const fem::CorotationalModel model(problem.source, problem.material, problem.source_name);
    const MatX3& X = model.rest_positions();
    RegistrationResult out;
    const mesh::BoundarySurface boundary = mesh::extract_closed_boundary(X, problem.source.tets, problem.source_name);
    out.boundary_faces = boundary.faces;
    const mesh::SurfaceMesh source_surface = boundary.compact(X);

    MatX3 target = problem.target.positions;
    if (options.align) {
        check_overlap(problem, target, source_surface, true);
        const AlignmentResult& a = *(out.alignment = align_rigidly(target, source_surface, options.alignment));
        target = a.transform.apply(target);
        logger.info("rigid alignment: RMS distance {:.3e} m -> {:.3e} m, rotation {:.1f} deg, best of {} starts, "
                    "{} ICP iterations", a.initial_rms_distance, a.rms_distance, a.angle_deg, a.starts, a.iterations);
        if (a.far || !a.converged)
            logger.warn("rigid alignment {}: RMS distance {:.3e} m is {:.2f} % of the source's size {:.3e} m (warning "
                        "above {:.2f} %); check the target's frame", a.converged ? "far from the target" : "at its cap",
                        a.rms_distance, 100.0 * a.rms_distance / a.size, a.size,
                        100.0 * options.alignment.warn_rms_fraction);
        if (a.tied_poses > 1)
            logger.warn("rigid alignment: {} poses fit as well (a symmetric shape); took the smallest rotation",
                        a.tied_poses);
    }
    check_overlap(problem, target, source_surface, false);

    // Control points and the directions of their rows.
    const auto directions = sharp_feature_directions(mesh::SurfaceMesh{target, target_faces}, options.sharp);
    const Index stride = std::max<Index>(1, options.control_stride);
    ControlPoints& points = out.control_points;
    points.positions.resize((target.rows() + stride - 1) / stride, 3);
    const MatX3 target_normals = geometry::vertex_normals(target, target_faces);
    points.normals.resize(points.positions.rows(), 3);
    const auto target_cones = geometry::incident_face_normals(target, target_faces);
    for (Index i = 0, k = 0; i < target.rows(); i += stride, ++k) {
        points.positions.row(k) = target.row(i);
        points.normals.row(k) = target_normals.row(i);
        points.normal_cones.push_back(target_cones[static_cast<size_t>(i)]);
        points.directions.push_back(directions[static_cast<size_t>(i)]);
        out.sharp_points += directions[static_cast<size_t>(i)].empty() ? 0 : 1;
    }

    // Penalty: every row is a spring of stiffness k_p (compliance 1 / k_p). Constraint: rows are
    // exact (or of the compliance asked for).
    const double k_rest = model.linear_stiffness().diagonal().mean();
    const bool penalty = options.method == RegistrationMethod::Penalty;
    if (penalty) out.penalty_stiffness = options.penalty_stiffness > 0.0 ? options.penalty_stiffness : 10.0 * k_rest;
    logger.info("{} -> {}: {} nodes, {} tetrahedra, {} control points ({} on sharp features), {} method",
                problem.source_name, problem.target_name, model.num_nodes(), problem.source.num_tets(),
                points.positions.rows(), out.sharp_points, penalty ? "penalty" : "constraint");

    geometry::PnSurfaceOptions surface_options;
    surface_options.kind = options.surface;
    double exact_compliance = options.compliance;
    out.dense_target = points.positions.rows() > boundary.nodes.size();
    if (out.dense_target && options.adapt_to_dense_targets) {
        surface_options.kind = geometry::SurfaceKind::Flat;
        if (exact_compliance == 0.0) exact_compliance = 1.0 / (1000.0 * k_rest);
        logger.info("the target is denser than the FE surface ({} control points, {} FE surface "
                    "nodes): rows on the flat FE surface, compliance {:.3e} m/N",
                    points.positions.rows(), boundary.nodes.size(), exact_compliance);
    }
    out.surface = surface_options.kind;
    geometry::PnSurface surface(X, boundary.faces, surface_options);
    // The FE surface's creases are found at a lower angle than the target's (hysteresis), so
    // that a target crease whose dihedral angle grew past the threshold in the deformation
    // still finds the FE crease it came from.
    const MeshFeatures features = mesh_features(X, boundary.faces, kFeatureHysteresis * options.sharp.angle_deg);
    const double min_cosine = options.normal_compatibility_deg >= 180.0
                                  ? -2.0
                                  : std::cos(options.normal_compatibility_deg * 3.14159265358979323846 / 180.0);
    const double max_correction = options.max_correction > 0.0
                                      ? options.max_correction
                                      : 0.25 * mean_edge_length(X, boundary.faces);
    // Rows for positions x with compliance c; a row further than max_correction from its target
    // corrects at most that much per Newton step, so that the surface approaches the target
    // through several re-bindings.
    const auto make_rows = [&](const MatX3& x, double c) {
        surface.update(x);
        out.binding = bind_control_points(surface, points, model.num_dofs(), options.constraint,
                                          c, min_cosine, max_correction,
                                          options.sharp.rule == SharpRule::VertexNormal ? nullptr : &features);
        return limited_rows(out.binding, max_correction, logger, "exact",
                            [&](const BindingRow& r, const geometry::ClosestPoint& cp) {
                                return fmt::format("control point {} ({} directions; bound to FE face {}",
                                                   r.control_point,
                                                   points.directions[static_cast<size_t>(r.control_point)].size(),
                                                   cp.face);
                            });
    };
    const VecX gravity = model.gravity_forces(problem.gravity);

    // Approach: far from the target, closest-point bindings can contradict each other, which
    // exact rows cannot absorb. Soft rows (springs of 10 mean diag K, or the penalty stiffness)
    // always have a solution; iterate them to their equilibrium, close to the target.
    const double approach_compliance = 1.0 / (100.0 * k_rest);
    solver::StaticOptions approach = options.solver;
    approach.relative_tolerance = std::max(options.solver.relative_tolerance, 1e-6);
    approach.violation_tolerance = 1e-3 * max_correction;
    // The approach binds the other way: every FE surface node slides onto the target surface,
    // so that no part of the FE surface is left free to wrinkle while the bindings settle.
    // The target as given (flat triangles), so that its sharp features stay sharp.
    geometry::PnSurfaceOptions flat_options;
    flat_options.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface target_surface(target, target_faces, flat_options);
    const double sharp_cosine = std::cos(options.sharp.angle_deg * 3.14159265358979323846 / 180.0);

    const std::vector<Index> surface_nodes(boundary.nodes.data(), boundary.nodes.data() + boundary.nodes.size());
    const auto node_rows = [&](const geometry::PnSurface& onto, const MatX3& x, double c,
                               const std::vector<Index>& nodes, const char* phase) {
        const auto cones = geometry::incident_face_normals(x, boundary.faces);
        std::vector<std::vector<Vec3>> normals(nodes.size());
        for (size_t k = 0; k < nodes.size(); ++k) normals[k] = cones[static_cast<size_t>(nodes[k])];
        const Binding b = bind_mesh_nodes(onto, x, nodes, normals, model.num_dofs(),
                                          c, min_cosine, directions, sharp_cosine);
        return limited_rows(b, max_correction, logger, phase,
                            [&](const BindingRow& r, const geometry::ClosestPoint& cp) {
                                return fmt::format("node {} (bound to target face {}",
                                                   nodes[static_cast<size_t>(r.control_point)], cp.face);
                            });
    };
    const auto mesh_rows = [&](const MatX3& x, double c) {
        return node_rows(target_surface, x, c, surface_nodes, "approach");
    };
    // A target coarser than the FE surface leaves FE surface nodes that no control point binds
    // near (none on their incident faces): free to slip, they slide onto the target surface as
    // in the approach. The set is chosen once, at the first exact binding (from the approach's
    // state): re-chosen at every re-binding, nodes would flip in and out of it as points slide.
    // They slide on the target's PN surface, sharp where the target is (creases at the sharp
    // angle): the flat triangles of a coarse target are chords of the organ's curved surface,
    // and holding nodes on chords strains the surface between the control points.
    Index fill_rows = 0;
    std::optional<std::vector<Index>> uncovered;
    std::optional<geometry::PnSurface> curved_target;
    const auto covered_rows = [&](const MatX3& x, double c) {
        constraints::ConstraintSet set = make_rows(x, c);
        fill_rows = 0;
        if (!options.fill_uncovered_nodes) return set;
        if (!uncovered) {
            std::vector<char> covered(static_cast<size_t>(model.num_nodes()), 0);
            for (size_t i = 0; i < out.binding.closest.size(); ++i)
                if (out.binding.active[i] && out.binding.closest[i].face >= 0)
                    for (int a = 0; a < 3; ++a)
                        covered[static_cast<size_t>(boundary.faces(out.binding.closest[i].face, a))] = 1;
            uncovered.emplace();
            for (const Index v : surface_nodes)
                if (!covered[static_cast<size_t>(v)]) uncovered->push_back(v);
            out.uncovered_nodes = static_cast<Index>(uncovered->size());
            if (!uncovered->empty())
                logger.info("{} FE surface nodes with no control point near them slide onto the target too",
                            uncovered->size());
        }
        if (uncovered->empty()) return set;
        if (!curved_target) {
            geometry::PnSurfaceOptions curved;
            curved.crease_angle_deg = options.sharp.angle_deg;
            curved_target.emplace(target, target_faces, curved);
        }
        constraints::ConstraintSet fill = node_rows(*curved_target, x, c, *uncovered, "uncovered nodes");
        fill_rows = fill.size();
        return constraints::concatenate(set, fill);
    };
    // The approach ends early when re-binding only cycles (the state comes back to where it was
    // two to four iterations ago): more iterations would not bring it closer.
    StateHistory approach_history;
    bool approach_cycles = false;
    const auto approach_rows = [&](const MatX3& x, const VecX&) {
        approach_cycles = approach_cycles || approach_history.add(x).cycles;
        return mesh_rows(x, approach_compliance);
    };
    approach.stop = [&]() { return approach_cycles; };
    logger.info("approach: the FE surface nodes slide onto the target (soft rows, compliance "
                "{:.3e} m/N, at most {:.3e} m per row and step)",
                approach_compliance, max_correction);
    out.solve = solver::solve_static(model, gravity, approach_rows, approach, logger);
    out.approach_iterations = out.solve.iterations;
    if (approach_cycles) logger.info("approach: re-binding cycles; ended after {} iterations", out.approach_iterations);
    {
        // The method's rows from the approach's state, to full convergence: exact (or of the
        // compliance asked for), or the penalty springs.
        const double c = penalty ? 1.0 / out.penalty_stiffness : exact_compliance;
        out.compliance = c;
        logger.info("{} rows{} from the approach ({} iterations)", penalty ? "penalty" : "exact",
                    c > 0.0 ? fmt::format(" (compliance {:.3e} m/N)", c) : "", out.approach_iterations);
        const MatX3 from = out.solve.positions;
        const bool reverse = options.direction == BindingDirection::MeshToTarget;
        FreezingRows exact_rows([&](const MatX3& x, const VecX&) { return reverse ? mesh_rows(x, c) : covered_rows(x, c); },
                                1e-9 * diagonal_of(X), 1e-3 * max_correction,
                                std::max<Index>(1, options.solver.max_iterations / 2), "exact", logger);
        out.solve = solver::solve_static(
            model, gravity, [&](const MatX3& x, const VecX& e) { return exact_rows(x, e); },
            options.solver, logger, from);
    }
    if (options.direction == BindingDirection::MeshToTarget) make_rows(out.solve.positions, out.compliance);
    else covered_rows(out.solve.positions, out.compliance);  // the final binding
    out.uncovered_node_rows = fill_rows;

    // Per control point: its force on the body (lambda > 0 pushes along -n) and distance.
    const Index nc = points.positions.rows();
    out.point_lambda = VecX::Zero(nc);
    out.point_force = MatX3::Zero(nc, 3);
    out.point_distance.resize(nc);
    const bool same_rows = out.solve.lambda.size() == static_cast<Index>(out.binding.row_info.size()) + fill_rows;
    for (size_t r = 0; same_rows && r < out.binding.row_info.size(); ++r) {
        const BindingRow& row = out.binding.row_info[r];
        const double lambda = out.solve.lambda[static_cast<Index>(r)];
        out.point_lambda[row.control_point] += lambda;
        out.point_force.row(row.control_point) -= lambda * row.direction.transpose();
    }
    for (Index i = 0; i < nc; ++i)
        out.point_distance[i] = (Vec3(points.positions.row(i)) - out.binding.closest[static_cast<size_t>(i)].point).norm();
    out.mean_distance = nc ? out.point_distance.mean() : 0.0;
    out.max_distance = nc ? out.point_distance.maxCoeff() : 0.0;

    out.displacement = out.solve.displacements;
    out.von_mises = model.von_mises_stress(out.solve.displacements);
    out.strain_energy = model.evaluate(out.solve.displacements, fem::Tangent::Consistent, false).strain_energy;
    out.potential_energy = out.strain_energy - gravity.dot(flat(out.solve.displacements));
    out.forces = surface_forces(out.solve.positions, boundary.faces, out.solve.constraint_forces);
    out.regions = identify_regions(out.forces, out.solve.positions, boundary.faces, options.regions);
    out.resultant = out.solve.constraint_forces.colwise().sum().transpose();
    out.weight = (model.lumped_masses().sum() * problem.gravity).norm();
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace bcid::registration

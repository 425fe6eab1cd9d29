// The registration pipeline (method.md): prepare the target once, choose the control points,
// start from the source moved rigidly onto the target, approach (the FE surface slides onto the
// target on soft rows), then the method's rows to equilibrium, and read the forces.
#include <bcid/registration/registration.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/registration/approach.hpp>
#include <bcid/registration/attempt_plan.hpp>
#include <bcid/registration/exact_rows.hpp>
#include <bcid/registration/rigid_icp.hpp>
#include <bcid/registration/row_builder.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace bcid::registration {

namespace {

// Soft rows of the approach: springs of this many mean diagonals of the rest stiffness.
constexpr double kApproachStiffness = 100.0;
// The rigid start is the first one when it brings the RMS distance to the target to at most
// this fraction of what it was.
constexpr double kRigidStartGain = 0.2;
// A converged registration warns when a control point lies further than this fraction of the
// source's size from the registered surface.
constexpr double kFarPointFraction = 0.01;
constexpr double kFarPointSigmas = 5.0;
// With hold_unmoved and exact rows, a converged registration whose control point lies further than
// this fraction of the size from the surface is taken as folded (the held part pins a body that turned about it
// into a wrong optimum: 0.44 mm off, 0.5 %, on the coarse liver indented 40 %, where every
// unfolded registration with holds measured stays under 1e-5 of the size).
constexpr double kHeldFarFraction = 0.001;
// A dense target's rows are met in the least-squares sense with springs this much stiffer.
constexpr double kDenseStiffness = 1000.0;
// The last attempts' exact rows ramp a load they do not converge under at once in this many steps.
constexpr Index kExactLoadSteps = 4;
// Exact rows that do not converge with full Newton steps run again with their steps shortened to
// this fraction of the bounding-box diagonal (case b, liver2 at 100 Pa, converges with any
// fraction from 0.005 to 0.05, and not with 0.1 or full steps).
constexpr double kExactStepFraction = 0.02;

double mean_edge_length(const MatX3& x, const MatX3i& faces) {
    double sum = 0.0;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) sum += (x.row(faces(f, k)) - x.row(faces(f, (k + 1) % 3))).norm();
    return sum / static_cast<double>(3 * faces.rows());
}

// How far a control point of a converged registration may lie from its surface: kFarPointFraction
// of the source's size, plus, when the regularised identification matched the target only within
// its noise level sigma, the few sigma its residuals reach by design.
double far_point_distance(const RegistrationResult& r, double size, double fraction = kFarPointFraction) {
    return fraction * size + (r.regularised ? kFarPointSigmas * r.regularised->noise_level : 0.0);
}

// Converged with a control point further than that: it took no row there, and the surface may
// have folded away from it.
bool has_far_points(const RegistrationResult& r, double size) {
    return r.solve.converged && r.max_distance > far_point_distance(r, size);
}

// The target's noise level estimated at its control points, less what the FE surface's own shape
// leaves at the same sampling: each point's binding (face, barycentric weights) carried to the
// FE surface at rest X (the same patches, PN or flat), a noise-free surface with the target's sampling and, the deformation
// being smooth, its facets and curvature (estimate_noise_level with a reference).
double referenced_noise_level(const MatX3& X, const MatX3i& faces, const RowBuilder& rows) {
    const ControlPoints& points = rows.control_points();
    const Binding& binding = rows.binding();
    const Index n = points.positions.rows();
    if (points.normals.rows() != n || static_cast<Index>(binding.closest.size()) != n) return 0.0;
    const std::vector<Vec3> rest_normals = geometry::face_normals(X, faces);
    // The FE surface at rest as the rows bind to it (PN patches by default, flat or not).
    geometry::PnSurfaceOptions kind;
    kind.kind = rows.fe_surface();
    const geometry::PnSurface rest(X, faces, kind);
    MatX3 reference = MatX3::Constant(n, 3, std::numeric_limits<double>::quiet_NaN());
    MatX3 reference_normals = reference;
    for (Index i = 0; i < n; ++i) {
        const geometry::ClosestPoint& c = binding.closest[static_cast<size_t>(i)];
        if (c.face < 0) continue;
        reference.row(i) = rest.position(c.face, c.barycentric).transpose();
        reference_normals.row(i) = rest_normals[static_cast<size_t>(c.face)].transpose();
    }
    return estimate_noise_level(points.positions, points.normals, reference, reference_normals);
}

// The control points: every stride-th target point off the rim of the data, with its normal,
// cone and directions.
ControlPoints control_points(const PreparedTarget& target, Index stride, Index& sharp) {
    std::vector<Index> chosen;
    for (Index i = 0; i < target.num_points(); i += stride)
        if (!target.rim[static_cast<size_t>(i)]) chosen.push_back(i);
    ControlPoints points;
    const Index n = static_cast<Index>(chosen.size());
    points.positions.resize(n, 3);
    points.normals.resize(n, 3);
    sharp = 0;
    for (Index k = 0; k < n; ++k) {
        const Index i = chosen[static_cast<size_t>(k)];
        points.positions.row(k) = target.positions.row(i);
        points.normals.row(k) = target.normals.row(i);
        if (!target.normal_cones.empty()) points.normal_cones.push_back(target.normal_cones[static_cast<size_t>(i)]);
        points.directions.push_back(target.directions[static_cast<size_t>(i)]);
        sharp += target.directions[static_cast<size_t>(i)].empty() ? 0 : 1;
    }
    return points;
}

// hold_unmoved: the FE surface nodes whose rest positions lie within `tolerance` of the target
// surface and that have at least two such neighbours over the surface's edges (a patch that did
// not move, not a curve where the deformed surface crosses its old place).
std::vector<Index> unmoved_nodes(const MatX3& X, const mesh::BoundarySurface& boundary, const PreparedTarget& target,
                                 double tolerance) {
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(target.positions, target.faces, flat);
    std::vector<char> near(static_cast<size_t>(X.rows()), 0);
    for (Index k = 0; k < boundary.nodes.size(); ++k) {
        const Index v = boundary.nodes[k];
        const geometry::ClosestPoint cp = surface.closest_point(Vec3(X.row(v)));
        near[static_cast<size_t>(v)] = cp.face >= 0 && (cp.point - Vec3(X.row(v))).norm() <= tolerance;
    }
    std::vector<std::vector<Index>> neighbours(static_cast<size_t>(X.rows()));
    for (Index f = 0; f < boundary.faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            const Index u = boundary.faces(f, a), w = boundary.faces(f, (a + 1) % 3);
            neighbours[static_cast<size_t>(u)].push_back(w);
            neighbours[static_cast<size_t>(w)].push_back(u);
        }
    std::vector<Index> held;
    for (Index k = 0; k < boundary.nodes.size(); ++k) {
        const Index v = boundary.nodes[k];
        if (!near[static_cast<size_t>(v)]) continue;
        std::vector<Index> n = neighbours[static_cast<size_t>(v)];
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
        if (std::count_if(n.begin(), n.end(), [&](Index w) { return near[static_cast<size_t>(w)] != 0; }) >= 2)
            held.push_back(v);
    }
    return held;
}

// The source moved rigidly onto the target: the inverse of the local ICP (from where they are)
// that takes the target's points onto the source surface, with the RMS distances before and
// after.
struct RigidStart {
    RigidTransform transform;  ///< moves the source onto the target
    double rms_before = 0.0, rms_after = 0.0;  ///< of the target's points to the source (m)
};

RigidStart rigid_first_guess(const PreparedTarget& target, const mesh::SurfaceMesh& source) {
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    const IcpResult fit = refine_rigidly(target.positions, surface, RigidTransform{}, bounding_box_diagonal(source.positions));
    return {fit.transform.inverse(), trimmed_rms_distance(target.positions, surface, 1.0), fit.rms};
}

// Per control point: its force on the body (lambda > 0 pushes along -n) and its distance to
// where it is bound; the nodal forces, their regions and the energies.
void read_forces(const fem::CorotationalModel& model, const VecX& gravity, const RegistrationProblem& problem,
                 const RegistrationOptions& options, const std::vector<BindingRow>& solved_rows,
                 RegistrationResult& out) {
    const ControlPoints& points = out.control_points;
    const Index nc = points.positions.rows();
    out.point_lambda = VecX::Zero(nc);
    out.point_force = MatX3::Zero(nc, 3);
    out.point_distance.resize(nc);
    // The solve's first multipliers are its binding's rows (then the held nodes' and the uncovered
    // nodes' rows): `solved_rows`, the binding those rows were built from (a re-binding at the
    // result may give the points other rows), says whose each is.
    const bool attributable = static_cast<Index>(solved_rows.size()) <= out.solve.lambda.size();
    out.point_normal.resize(nc, 3);
    std::vector<char> has_row(static_cast<size_t>(nc), 0);
    for (size_t r = 0; r < solved_rows.size(); ++r) {
        const Index i = solved_rows[r].control_point;
        if (has_row[static_cast<size_t>(i)]) continue;
        has_row[static_cast<size_t>(i)] = 1;
        out.point_normal.row(i) = solved_rows[r].direction.transpose();
    }
    for (Index i = 0; i < nc; ++i)
        if (!has_row[static_cast<size_t>(i)])
            out.point_normal.row(i) = out.binding.closest[static_cast<size_t>(i)].normal.transpose();
    for (size_t r = 0; attributable && r < solved_rows.size(); ++r) {
        const BindingRow& row = solved_rows[r];
        const double lambda = out.solve.lambda[static_cast<Index>(r)];
        out.point_lambda[row.control_point] += lambda;
        out.point_force.row(row.control_point) -= lambda * row.direction.transpose();
    }
    for (Index i = 0; i < nc; ++i)
        out.point_distance[i] = (Vec3(points.positions.row(i)) - out.binding.closest[static_cast<size_t>(i)].point).norm();
    out.mean_distance = nc ? out.point_distance.mean() : 0.0;
    out.max_distance = nc ? out.point_distance.maxCoeff() : 0.0;

    out.displacement = out.solve.displacements;
    // The solve's last evaluation has both at its displacements (the same doubles as evaluating
    // again there).
    out.von_mises = out.solve.element_von_mises.size() == model.tets().rows()
                        ? model.von_mises_field(out.solve.element_von_mises)
                        : model.von_mises_stress(out.solve.displacements);
    out.strain_energy = out.solve.strain_energy;
    out.potential_energy = out.strain_energy - gravity.dot(flat(out.solve.displacements));
    out.forces = surface_forces(out.solve.positions, out.boundary_faces, out.solve.constraint_forces);
    out.regions = identify_regions(out.forces, out.solve.positions, out.boundary_faces, options.regions);
    out.resultant = sum_of_rows(out.solve.constraint_forces);
    out.weight = (model.lumped_masses().sum() * problem.load_gravity()).norm();
}

// Steps 2 to 6 of the pipeline onto a prepared target.
RegistrationResult register_onto(const fem::CorotationalModel& model, const mesh::BoundarySurface& boundary,
                                 const mesh::SurfaceMesh& source_surface, const PreparedTarget& target,
                                 const RegistrationProblem& problem, const RegistrationOptions& options,
                                 const Logger& logger, const MatX3* from = nullptr, bool hold_exact_rows = false) {
    const MatX3& X = model.rest_positions();
    RegistrationResult out;
    out.boundary_faces = boundary.faces;
    out.alignment = target.alignment;
    out.warnings = target.warnings;
    if (!boundary.pinched.empty()) out.warnings.push_back(mesh::describe_pinched(boundary));
    out.point_cloud = target.point_cloud;
    out.target_points = target.num_points();
    out.rim_points = std::count(target.rim.begin(), target.rim.end(), 1);

    // 2. Control points and the rows' settings; with hold_unmoved, the nodes that did not move
    // held and the control points on their faces dropped.
    out.control_points = control_points(target, std::max<Index>(1, options.control_stride), out.sharp_points);
    if (!problem.held_nodes.empty()) {
        out.held_nodes = problem.held_nodes;
        std::sort(out.held_nodes.begin(), out.held_nodes.end());
        out.held_nodes.erase(std::unique(out.held_nodes.begin(), out.held_nodes.end()), out.held_nodes.end());
        logger.info("{} nodes known to be held: held at rest in all directions", out.held_nodes.size());
    } else if (options.hold_unmoved > 0.0) {
        out.held_nodes = unmoved_nodes(X, boundary, target, options.hold_unmoved);
        logger.info("hold_unmoved: {} FE surface nodes lie within {:.3e} m of the target at rest: held there in all "
                    "directions{}",
                    out.held_nodes.size(), options.hold_unmoved,
                    options.identification != Identification::Regularised ? ""
                    : hold_exact_rows ? " in the exact rows and the regularised passes after them"
                                      : " in the regularised passes (the exact rows before them slide them as usual)");
    }
    const ControlPoints& points = out.control_points;
    const double k_rest = model.linear_stiffness().diagonal().mean();
    const bool penalty = options.method == RegistrationMethod::Penalty;
    if (penalty) out.penalty_stiffness = options.penalty_stiffness > 0.0 ? options.penalty_stiffness : 10.0 * k_rest;
    logger.info("{} -> {}: {} nodes, {} tetrahedra, {} control points ({} on sharp features{}), {} method",
                problem.source_name, problem.target_name, model.num_nodes(), problem.source.num_tets(),
                points.positions.rows(), out.sharp_points,
                target.point_cloud ? ", a point cloud" : target.closed ? "" : fmt::format(", {} on the rim of the data", out.rim_points),
                penalty ? "penalty" : "constraint");
    RowOptions row_options;
    row_options.mode = options.constraint;
    row_options.fe_surface = options.surface;
    row_options.sharp = options.sharp;
    row_options.use_fe_features = options.sharp.rule != SharpRule::VertexNormal;
    row_options.fill_uncovered_nodes = options.fill_uncovered_nodes;
    row_options.held_nodes = out.held_nodes;
    // Exact rows fit the target's noise, which holds next to them would contradict: with the
    // regularised identification, the holds join its compliant passes (or, when the exact rows
    // do not converge without them, the exact rows too: `hold_exact_rows`).
    row_options.hold_from_start = options.identification != Identification::Regularised || hold_exact_rows;
    row_options.min_normal_cosine = options.normal_compatibility_deg >= 180.0
                                        ? -2.0
                                        : std::cos(options.normal_compatibility_deg * std::numbers::pi / 180.0);
    row_options.max_correction = options.max_correction > 0.0 ? options.max_correction
                                                              : 0.25 * mean_edge_length(X, boundary.faces);
    double exact_compliance = options.compliance;
    out.dense_target = points.positions.rows() > boundary.nodes.size();
    if (out.dense_target && options.adapt_to_dense_targets) {
        // More rows than the FE surface can meet exactly: they slide on the flat FE surface
        // (exactly linear in the nodes; the PN shape's dependence on the vertex normals, which
        // the rows hold fixed, makes Newton diverge with several points per triangle) and are met
        // in the least-squares sense.
        row_options.fe_surface = geometry::SurfaceKind::Flat;
        if (exact_compliance == 0.0) exact_compliance = 1.0 / (kDenseStiffness * k_rest);
        logger.info("the target is denser than the FE surface ({} control points, {} FE surface "
                    "nodes): rows on the flat FE surface, compliance {:.3e} m/N",
                    points.positions.rows(), boundary.nodes.size(), exact_compliance);
    }
    out.surface = row_options.fe_surface;
    const VecX gravity = model.gravity_forces(problem.load_gravity());

    // 3. Where to start: at rest, or from the source moved rigidly onto the target. A rigid
    // motion that explains most of the target's displacement (the RMS distance down to a fifth)
    // is where the first attempt starts; the other start is the second attempt's, taken only if
    // the first does not converge (the rigid part of a large motion costs no strain, but a small
    // one only shifts where the sliding rows start).
    // Or, given `from` (the registration without the holds, for one with them), from there alone.
    std::vector<std::pair<MatX3, std::optional<RigidTransform>>> starts{{from ? *from : X, std::nullopt}};
    out.from_unheld = from != nullptr;
    out.exact_rows_held = hold_exact_rows;
    if (options.rigid_start && out.held_nodes.empty() && !from) {
        const RigidStart fit = rigid_first_guess(target, source_surface);
        const bool first = fit.rms_after <= kRigidStartGain * fit.rms_before;
        logger.info("rigid start: the source moved by {:.3e} m and turned by {:.3g} degrees fits the target "
                    "with an RMS distance of {:.3e} m instead of {:.3e} m: {}",
                    fit.transform.translation.norm(), fit.transform.angle_deg(), fit.rms_after, fit.rms_before,
                    first ? "the first start" : "the second start, if the first fails");
        starts.insert(first ? starts.begin() : starts.end(), {fit.transform.apply(X), fit.transform});
    }

    ApproachOptions approach;
    approach.compliance = 1.0 / (kApproachStiffness * k_rest);
    approach.max_stiffness_decades = options.stiffness_decades;
    approach.line_search = options.line_search;
    approach.solver = options.solver;
    approach.solver.relative_tolerance = std::max(options.solver.relative_tolerance, 1e-6);
    approach.solver.violation_tolerance = 1e-3 * row_options.max_correction;
    const double c = penalty ? 1.0 / out.penalty_stiffness : exact_compliance;
    out.compliance = c;
    const bool reverse = options.direction == BindingDirection::MeshToTarget;
    std::unique_ptr<RowBuilder> rows;
    // Attempts, cheapest first (attempt_plan.hpp): the direct approach from each start, then
    // the stiffness continuation from the starts whose direct approach did not settle.
    AttemptPlan plan(starts.size(), options.stiffness_decades > 0.0);
    const auto start_name = [&](size_t s) {
        return starts[s].second ? "the rigid start" : from ? "where it started" : "rest";
    };
    std::optional<RegistrationResult> exact_failure;  // the attempt whose exact rows came closest
    std::unique_ptr<RowBuilder> exact_failure_rows;   // and its rows
    while (const std::optional<Attempt> a = plan.next()) {
        approach.solver.max_iterations = a->budget_factor * options.solver.max_iterations;
        approach.solver.keep_from_inverting = options.solver.keep_from_inverting || a->keep_from_inverting;
        if (plan.begun() > 1)
            logger.info("registration did not converge ({}); again from {}{}{}", out.solve.message, start_name(a->start),
                        a->budget_factor > 1 ? fmt::format(", the direct approach with a budget of {} iterations",
                                                           approach.solver.max_iterations)
                        : a->stages == ApproachStages::Continuation ? ", with the stiffness continuation"
                        : a->accept_wandering                       ? ""
                                              : ", the approach settled only by a cycle of every node",
                        a->keep_from_inverting ? ", Newton steps kept from inverting elements" : "");
        out.kept_from_inverting = a->keep_from_inverting;
        approach.stages = a->stages;
        approach.accept_wandering = a->accept_wandering;
        out.approach_budget = approach.solver.max_iterations;
        rows = std::make_unique<RowBuilder>(X, boundary.faces, boundary.nodes, target, points, row_options, logger);
        out.rigid_start = starts[a->start].second;
        out.attempts = plan.begun();

        // 4. The approach: every FE surface node slides onto the target on soft rows (springs of
        // 100 mean diag K), which always have a solution; far from the target, closest-point
        // bindings can contradict each other, which exact rows cannot absorb.
        logger.info("approach: the FE surface nodes slide onto the target (soft rows, compliance "
                    "{:.3e} m/N, at most {:.3e} m per row and step)",
                    approach.compliance, row_options.max_correction);
        const ApproachResult approached = run_approach(model, gravity, *rows, starts[a->start].first, approach, logger);
        out.approach_iterations = a->earlier_iterations + approached.iterations;
        out.approach_stages = approached.stages;
        out.approach_settled = approached.settled;
        out.approach_stiffness_factor = approached.stiffness_factor;
        if (!plan.approached(approached)) {
            out.solve = approached.solve;
            out.solve.converged = false;
            out.solve.message = fmt::format("the direct approach did not settle: {}", approached.solve.message);
            continue;
        }

        // 5. The method's rows from the approach's state, to full convergence: exact (or of the
        // compliance asked for), or the penalty springs; re-bound until the bindings come to rest.
        logger.info("{} rows{} from the approach ({} iterations)", penalty ? "penalty" : "exact",
                    c > 0.0 ? fmt::format(" (compliance {:.3e} m/N)", c) : "", out.approach_iterations);
        ExactRowsOptions exact;
        exact.compliance = c;
        exact.mesh_to_target = reverse;
        exact.settled = 1e-9 * bounding_box_diagonal(X);
        exact.creep = 1e-3 * row_options.max_correction;
        exact.rebinding_budget = std::max<Index>(1, options.solver.max_iterations / 2);
        exact.solver = options.solver;
        exact.solver.keep_from_inverting = approach.solver.keep_from_inverting;
        // When full steps fail, damped steps, but not after a first direct approach: a start
        // whose direct approach's exact rows fail gets its continuation, which reaches a better
        // state than damped steps from there (liver2 indented 40 %: 227 % mean von Mises error
        // from its continuation, 312 % from the damped rows of its direct approach).
        exact.damped_step_fraction =
            a->stages != ApproachStages::Direct || a->budget_factor > 1 ? kExactStepFraction : 0.0;
        // The last attempts' exact rows under gravity ramp a load they cannot take at once.
        exact.load_steps = a->budget_factor > 1 && gravity.squaredNorm() > 0.0 && !penalty ? kExactLoadSteps : 0;
        ExactRowsResult exact_result = solve_exact_rows(model, gravity, *rows, approached.solve.positions, exact, logger);
        out.solve = std::move(exact_result.solve);
        out.exact_load_ramped = exact_result.load_ramped;
        out.exact_damped = exact_result.damped;
        if (out.solve.converged) break;
        plan.exact_failed(approached);
        if (!exact_failure || solver::relative_residual(out.solve) < solver::relative_residual(exact_failure->solve)) {
            exact_failure = out;
            exact_failure_rows = std::move(rows);  // the next attempt builds its own
        }
    }
    // When every attempt failed, the one reported is the one whose exact rows came closest (the
    // smallest residual against its load scale), not the last one tried.
    if (!out.solve.converged && exact_failure) {
        const Index attempts = out.attempts;
        out = std::move(*exact_failure);
        out.attempts = attempts;
        rows = std::move(exact_failure_rows);
    }

    // The binding the solve's rows came from (the rows froze on it, or it was the last): which
    // control point each of its first multipliers belongs to. Mesh-to-target rows have none.
    std::vector<BindingRow> solved_rows;
    if (out.solve.converged && !reverse) solved_rows = rows->binding().row_info;
    if (out.solve.converged && rows->control_points().positions.rows() == 0 && !reverse) {
        const std::string message =
            "no control points: every target point lies on the rim of its data (or the stride left none); only the "
            "FE surface nodes slid onto the target, and no force is read per point";
        logger.warn("{}: {}", problem.target_name, message);
        out.warnings.push_back(message);
    }

    // 5b. The regularised identification: the target met within its noise level, the forces
    // sparse over the surface, from the exact solution.
    if (out.solve.converged && options.identification == Identification::Regularised) {
        if (penalty || reverse) fail("the regularised identification takes the constraint method, target to mesh");
        RegularisedOptions regularised;
        regularised.prior_exponent = options.prior_exponent;
        if (options.noise_level > bounding_box_diagonal(X))
            fail("the noise level {:.3e} m is larger than the organ ({:.3e} m across)", options.noise_level, bounding_box_diagonal(X));
        regularised.noise_level =
            options.noise_level >= 0.0 ? options.noise_level : referenced_noise_level(X, boundary.faces, *rows);
        if (!(regularised.noise_level > 1e-9 * bounding_box_diagonal(X))) {
            logger.info("regularised identification: noise level {:.3e} m, nothing to regularise: the exact rows' "
                        "forces stand", regularised.noise_level);
        } else {
            logger.info("regularised identification: noise level {:.3e} m ({})", regularised.noise_level,
                        options.noise_level >= 0.0 ? "given" : "estimated from the target");
            if (options.noise_selection == NoiseSelection::Discrepancy) {
                RegularisedReport report;
                solver::StaticResult r = identify_regularised(model, gravity, *rows, out.solve, solved_rows,
                                                              regularised, options.solver, logger, report);
                out.solve = std::move(r);
                solved_rows = report.rows;
                out.regularised = report;
            } else {
                PlateauResult plateau = identify_regularised_plateau(model, gravity, *rows, out.solve, solved_rows,
                                                                     regularised, options.solver, logger);
                out.solve = std::move(plateau.solve);
                solved_rows = plateau.report.rows;
                out.regularised = plateau.report;
                out.noise_sweep = std::move(plateau.sweep);
                out.noise_sweep_chosen = plateau.chosen ? static_cast<Index>(*plateau.chosen) : -1;
            }
        }
    }

    if (out.regularised && !out.regularised->fallback.empty()) {
        logger.warn("{}: {}", problem.target_name, out.regularised->fallback);
        out.warnings.push_back(out.regularised->fallback);
    }

    // 6. The final binding, and the forces read off it.
    if (reverse) rows->target_to_mesh(out.solve.positions, out.compliance);
    else rows->covered(out.solve.positions, out.compliance);
    out.binding = rows->binding();
    out.control_points = rows->control_points();
    out.sharp_points += rows->cloud_sharp_points();
    out.uncovered_nodes = rows->uncovered_nodes();
    out.uncovered_node_rows = reverse ? 0 : rows->fill_rows();
    out.held_dropped_points = rows->held_dropped_points();
    if (!rows->holding()) out.held_nodes.clear();  // the holds did not take part
    out.point_rows = std::move(solved_rows);
    read_forces(model, gravity, problem, options, out.point_rows, out);
    // Rows met do not mean every point is: a point that took no row (normal-incompatible at the
    // end, or on held nodes) may lie far from a surface that folded away from it.
    const double size = bounding_box_diagonal(X);
    if (has_far_points(out, size)) {
        const double limit = far_point_distance(out, size);
        Index far = 0;
        for (Index i = 0; i < out.point_distance.size(); ++i) far += out.point_distance[i] > limit;
        const std::string message = fmt::format(
            "converged, but {} control points lie more than {:.3g} m ({:.0f} % of the size{}) from the registered "
            "surface, at most {:.3e} m: they took no row there; the surface may have folded away from the target",
            far, limit, 100.0 * kFarPointFraction,
            out.regularised ? fmt::format(" plus {:.0f} times the noise level", kFarPointSigmas) : "", out.max_distance);
        logger.warn("{}: {}", problem.target_name, message);
        out.warnings.push_back(message);
    }
    // Rows met by a body turned inside out somewhere are the model's answer, not an organ's.
    out.inverted_elements = model.count_inverted_elements(out.solve.displacements);
    if (out.solve.converged && out.inverted_elements > 0) {
        const std::string message = fmt::format(
            "converged with {} of {} elements inverted (det F <= 0): the registered shape folds through "
            "zero volume there{}", out.inverted_elements, model.tets().rows(),
            model.material().law == fem::MaterialLaw::Corotational
                ? ", which the co-rotational law allows at a finite energy; the neo-Hookean law (--law "
                  "neo_hookean) resists inversion"
                : "");
        logger.warn("{}: {}", problem.target_name, message);
        out.warnings.push_back(message);
    }
    return out;
}

// The alignment with its k-th candidate pose as the one taken.
AlignmentResult with_pose(const AlignmentResult& a, Index k, double warn_rms_fraction) {
    AlignmentResult out = a;
    const AlignmentCandidate& c = a.candidates[static_cast<size_t>(k)];
    out.transform = c.transform;
    out.axis = c.transform.axis();
    out.angle_deg = c.transform.angle_deg();
    out.start = c.start;
    out.rms_distance = c.full_rms;
    out.far = c.full_rms > warn_rms_fraction * a.size;
    return out;
}

}  // namespace

RegistrationResult register_mesh(const RegistrationProblem& problem, const RegistrationOptions& options,
                                 const Logger& logger) {
    const auto start = std::chrono::steady_clock::now();
    if (options.hold_unmoved < 0.0 || !std::isfinite(options.hold_unmoved))
        fail("hold_unmoved must be a distance >= 0 (m), not {}", options.hold_unmoved);
    if (options.hold_unmoved > 0.0 && options.align)
        fail("hold_unmoved holds the source where the target shows it unmoved, in one frame: it cannot be combined "
             "with align");
    if (options.hold_unmoved > 0.0 && problem.target.faces.rows() == 0 && problem.held_nodes.empty())
        fail("hold_unmoved needs a target surface: {} is a point cloud", problem.target_name);
    if (!problem.held_nodes.empty() && options.align)
        fail("held nodes stay where the source has them, in the target's frame: they cannot be combined with align");
    if (problem.start_positions.rows() > 0 &&
        (problem.start_positions.rows() != problem.source.num_nodes() || !problem.start_positions.allFinite()))
        fail("{}: the start positions must be finite, one per node ({} given for {} nodes)", problem.source_name,
             problem.start_positions.rows(), problem.source.num_nodes());
    for (const Index v : problem.held_nodes)
        if (v < 0 || v >= problem.source.num_nodes())
            fail("{}: held node {} is not one of its {} nodes", problem.source_name, v, problem.source.num_nodes());
    const fem::CorotationalModel model(problem.source, problem.material, problem.source_name);
    const MatX3& X = model.rest_positions();
    const mesh::BoundarySurface boundary = mesh::extract_closed_boundary(X, problem.source.tets, problem.source_name);
    if (!boundary.pinched.empty()) logger.warn("{}: {}", problem.source_name, mesh::describe_pinched(boundary));
    const mesh::SurfaceMesh source_surface = boundary.compact(X);

    // 1. The target, prepared once.
    TargetOptions target_options;
    target_options.align = options.align;
    target_options.alignment = options.alignment;
    target_options.sharp = options.sharp;
    target_options.normal_neighbours = options.normal_neighbours;
    target_options.warn_tied_poses = !options.tied_poses_by_energy;
    const PreparedTarget target = prepare_target(problem.target, problem.target_normals, problem.target_name,
                                                 source_surface, problem.source_name, target_options, logger);
    const Index tied = target.alignment ? std::min(target.alignment->tied_poses, kMostTiedPoses) : 1;
    if (tied <= 1 || !options.tied_poses_by_energy) {
        const MatX3* given_start = problem.start_positions.rows() > 0 ? &problem.start_positions : nullptr;
        RegistrationResult out = register_onto(model, boundary, source_surface, target, problem, options, logger, given_start);
        out.from_unheld = false;
        out.given_start = given_start != nullptr;
        // The regularised identification's exact rows slide the nodes it holds; when they do not
        // converge so (a soft body whose held side the approach cannot settle), the exact rows with
        // the holds from the start, as the exact identification takes them, and its passes from
        // there. If that fails too, the fallback below takes it up.
        // (out.held_nodes is empty here when the holds took no part, as in a failed first try.)
        if (!out.solve.converged && options.identification == Identification::Regularised &&
            (!problem.held_nodes.empty() ||
             (options.hold_unmoved > 0.0 && !unmoved_nodes(X, boundary, target, options.hold_unmoved).empty()))) {
            logger.info("holds: the exact rows without the holds did not converge ({}); again with the nodes held "
                        "from the start", out.solve.message);
            out = register_onto(model, boundary, source_surface, target, problem, options, logger, given_start, true);
            out.from_unheld = false;
            out.given_start = given_start != nullptr;
        }
        // The holds exclude the rigid start and can leave a body that turns about its held part
        // unconverged or folded: then the registration without them (with the rigid start), and the
        // holds again from where it ended, said in a warning. The regularised identification
        // matches within the noise level: only the usual test.
        const double folded = out.regularised ? kFarPointFraction : kHeldFarFraction;
        if (!out.held_nodes.empty() &&
            (!out.solve.converged || out.max_distance > far_point_distance(out, bounding_box_diagonal(X), folded))) {
            const std::string why = out.solve.converged ? fmt::format("converged folded, a control point {:.3e} m off "
                                                                      "the surface", out.max_distance)
                                                        : out.solve.message;
            logger.info("hold_unmoved: the registration with {} nodes held {}; again without the holds",
                        out.held_nodes.size(), why);
            RegistrationOptions free = options;
            free.hold_unmoved = 0.0;
            RegistrationProblem unheld = problem;
            unheld.held_nodes.clear();
            RegistrationResult again = register_onto(model, boundary, source_surface, target, unheld, free, logger);
            if (again.solve.converged) {
                // The holds again, from where the registration without them ended (the rigid
                // start it may have taken is what the holds exclude): kept if it converges unfolded.
                logger.info("hold_unmoved: the holds again, from the registration without them");
                RegistrationResult held = register_onto(model, boundary, source_surface, target, problem, options,
                                                        logger, &again.solve.positions);
                if (held.solve.converged && !held.held_nodes.empty() &&
                    held.max_distance <= far_point_distance(held, bounding_box_diagonal(X), folded)) {
                    out = std::move(held);
                    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                    return out;
                }
                logger.info("hold_unmoved: from there the holds {}", held.solve.converged ? "left it folded" : held.solve.message);
            }
            if (again.solve.converged) {
                const std::string message = fmt::format(
                    "hold_unmoved: the registration with {} nodes held {}; this result is without the holds",
                    out.held_nodes.size(), why);
                logger.warn("{}: {}", problem.target_name, message);
                again.warnings.push_back(message);
                out = std::move(again);
            }
        }
        out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return out;
    }

    // 1b. Several poses fit as well (a symmetric shape): the registration from each, silently,
    // and the one of least potential energy kept; poses whose energies tie are copies of one
    // another under a symmetry of the loads too, and the smallest rotation is kept among them.
    const AlignmentResult& search = *target.alignment;
    logger.info("rigid alignment: {} poses fit as well (a symmetric shape): registering from each{}", search.tied_poses,
                tied < search.tied_poses ? fmt::format(" of the {} best", tied) : "");
    std::optional<RegistrationResult> best;
    std::vector<TiedPoseRegistration> poses;
    Index chosen = 0;
    const auto better = [&](const RegistrationResult& r, double angle) {
        if (!best) return true;
        if (r.solve.converged != best->solve.converged) return r.solve.converged;
        const double e = r.potential_energy, e_best = best->potential_energy;
        const double scale = std::max({std::abs(e), std::abs(e_best), 1e-300});
        if (std::abs(e - e_best) <= kTiedEnergyFraction * scale) return angle < best->alignment->angle_deg;
        return e < e_best;
    };
    for (Index k = 0; k < tied; ++k) {
        TargetOptions pose_options = target_options;
        pose_options.given_alignment = with_pose(search, k, options.alignment.warn_rms_fraction);
        const PreparedTarget posed = prepare_target(problem.target, problem.target_normals, problem.target_name,
                                                    source_surface, problem.source_name, pose_options);
        RegistrationResult r = register_onto(model, boundary, source_surface, posed, problem, options, Logger{});
        const double angle = pose_options.given_alignment->angle_deg;
        poses.push_back({angle, pose_options.given_alignment->rms_distance, r.solve.converged, r.potential_energy});
        logger.info("  pose {}: rotation {:.1f} deg, RMS {:.3e} m: {}", k + 1, angle, poses.back().rms,
                    r.solve.converged ? fmt::format("potential energy {:.6e} J ({} iterations)", r.potential_energy,
                                                    r.solve.iterations)
                                      : fmt::format("did not converge ({})", r.solve.message));
        if (better(r, angle)) {
            best = std::move(r);
            chosen = k;
        }
    }
    RegistrationResult out = std::move(*best);
    out.tied_poses = std::move(poses);
    out.chosen_pose = chosen;
    Index ties = 0;
    for (const TiedPoseRegistration& p : out.tied_poses)
        ties += p.converged && std::abs(p.potential_energy - out.potential_energy) <=
                                   kTiedEnergyFraction * std::max(std::abs(out.potential_energy), 1e-300);
    const std::string why =
        ties > 1 ? fmt::format("{} of them tie in energy too (a symmetry of shape and loads): took the smallest "
                               "rotation among those", ties)
                 : "kept the one of least potential energy";
    const std::string message = fmt::format("rigid alignment: {} poses fit as well (a symmetric shape); registered "
                                            "from {}, {} (pose {}, rotation {:.1f} deg)",
                                            search.tied_poses, tied, why, chosen + 1, out.alignment->angle_deg);
    logger.warn("{}: {}", problem.target_name, message);
    out.warnings.push_back(message);
    logger.info("kept pose {}: {}", chosen + 1,
                out.solve.converged ? fmt::format("converged in {} iterations, mean control distance {:.3e} m",
                                                  out.solve.iterations, out.mean_distance)
                                    : out.solve.message);
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace bcid::registration

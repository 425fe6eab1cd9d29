// Direct simulation: fixed nodes, gravity, contacts (frictionless or Coulomb) with obstacles and
// rigid bodies.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/contact_constraints.hpp>
#include <bcid/constraints/fixed_constraints.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

namespace bcid::simulation {

namespace {

// Automatic load steps: no prescribed point travels more than this fraction of the mean surface
// edge (or of a moving obstacle's radius) per step, and there are at most kMaxAutoSteps.
constexpr double kAutoStepTravel = 0.25;
// An obstacle of radius r (a sphere's, a box's smallest half extent) touches points spaced at
// most r / kSamplesPerRadius on the surface (nodes, and samples between them where the
// triangles are larger), so that it cannot slip between them; at most kMaxSampleLevel divisions
// per edge.
constexpr double kSamplesPerRadius = 2.0;
constexpr int kMaxSampleLevel = 8;
constexpr Index kMaxAutoSteps = 200;
// Automatic steps that did not get through are tried once more, this many times as many.
constexpr Index kRetryStepFactor = 4;
// Contact candidates: surface nodes closer than this fraction of the model size to an obstacle.
// Rows are rebuilt every Newton iteration, so a node that moves closer joins the next one.
constexpr double kDefaultMargin = 0.02;
// A frictional contact is anchored once its node is within this fraction of the margin.
constexpr double kTouchFraction = 1e-3;
// A frictional contact slips when its tangential force is within this fraction of mu lambda_n.
constexpr double kRimTolerance = 1e-6;

// The fixed nodes and, per node, the selector whose motion it follows (its first).
struct SelectedFixed {
    constraints::FixedNodes fixed;
    std::vector<size_t> selector;  ///< per fixed node
};

SelectedFixed select_fixed(const SimulationScene& scene, const MatX3& X, double tol) {
    std::vector<std::pair<Index, size_t>> picked;  // (node, selector)
    for (size_t s = 0; s < scene.fixed.size(); ++s) {
        const std::vector<Index> nodes = select_nodes(scene.fixed[s], X, tol);
        if (nodes.empty())
            fail("fixed[{}] ({}) selects no node of {}", s, describe(scene.fixed[s]), scene.mesh_source);
        for (const Index v : nodes) picked.emplace_back(v, s);
    }
    std::stable_sort(picked.begin(), picked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    picked.erase(std::unique(picked.begin(), picked.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
                 picked.end());
    SelectedFixed out;
    out.fixed.targets.resize(static_cast<Index>(picked.size()), 3);
    for (size_t k = 0; k < picked.size(); ++k) {
        out.fixed.nodes.push_back(picked[k].first);
        out.selector.push_back(picked[k].second);
        out.fixed.targets.row(static_cast<Index>(k)) = X.row(picked[k].first);
    }
    return out;
}

// Per fixed node (rows as selected.fixed.nodes): where scene.fixed_positions puts it at t = 1
// less where its motion alone would (zero for a node without a given position).
MatX3 fixed_end_offsets(const SimulationScene& scene, const SelectedFixed& selected, const MatX3& X) {
    MatX3 offset = MatX3::Zero(static_cast<Index>(selected.fixed.nodes.size()), 3);
    if (scene.fixed_positions.empty()) return offset;
    if (scene.fixed_positions.size() != scene.fixed.size())
        fail("{} fixed position lists for {} fixed selectors", scene.fixed_positions.size(), scene.fixed.size());
    const PrescribedMotion no_motion;
    for (size_t k = 0; k < selected.fixed.nodes.size(); ++k) {
        const size_t s = selected.selector[k];
        const MatX3& positions = scene.fixed_positions[s];
        if (positions.rows() == 0) continue;
        const auto* ids = std::get_if<NodeIdSelector>(&scene.fixed[s]);
        if (ids == nullptr) fail("fixed[{}]: end positions need a selector by node ids", s);
        if (static_cast<Index>(ids->ids.size()) != positions.rows())
            fail("fixed[{}]: {} end positions for {} nodes", s, positions.rows(), ids->ids.size());
        if (!positions.allFinite()) fail("fixed[{}]: an end position is not finite", s);
        const Index node = selected.fixed.nodes[k];
        const auto row = std::find(ids->ids.begin(), ids->ids.end(), node) - ids->ids.begin();
        const PrescribedMotion& motion = scene.fixed_motion.empty() ? no_motion : scene.fixed_motion[s];
        offset.row(static_cast<Index>(k)) = positions.row(row) - motion.apply(X.row(node), 1.0).transpose();
    }
    return offset;
}

// Mean edge length of the boundary faces (m).
double mean_edge(const MatX3& X, const MatX3i& faces) {
    double sum = 0.0;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) sum += (X.row(faces(f, k)) - X.row(faces(f, (k + 1) % 3))).norm();
    return faces.rows() ? sum / static_cast<double>(3 * faces.rows()) : 0.0;
}

// Bilateral rows holding the locked translation axes of the rigid bodies at their start.
constraints::ConstraintSet body_locks(const SimulationScene& scene, const VecX& centers, Index num_dofs,
                                      Index offset) {
    constraints::ConstraintSetBuilder b(num_dofs);
    for (size_t k = 0; k < scene.rigid_bodies.size(); ++k)
        for (int a = 0; a < 3; ++a)
            if (!scene.rigid_bodies[k].free_axes[static_cast<size_t>(a)]) {
                const Index dof = offset + 3 * static_cast<Index>(k) + a;
                b.add_row({{dof, 1.0}}, centers[dof - offset] - scene.rigid_bodies[k].shape.center[a],
                          constraints::ConstraintKind::Bilateral);
            }
    return b.build();
}

}  // namespace

SimulationResult run_simulation(const SimulationScene& scene, const Logger& logger) {
    const auto start = std::chrono::steady_clock::now();
    const fem::CorotationalModel model(scene.mesh, scene.material, scene.mesh_source);
    const MatX3& X = model.rest_positions();
    const double diagonal = bounding_box_diagonal(X);
    const double tol = scene.selection_tolerance > 0.0 ? scene.selection_tolerance : 1e-9 * diagonal;
    for (size_t o = 0; o < scene.obstacles.size(); ++o)
        check_obstacle(scene.obstacles[o], fmt::format("obstacles[{}]", o));
    for (size_t b = 0; b < scene.rigid_bodies.size(); ++b) {
        const RigidBox& body = scene.rigid_bodies[b];
        check_obstacle(body.shape, fmt::format("rigid_bodies[{}] ({})", b, body.name));
        if (!(body.mass > 0.0)) fail("rigid_bodies[{}] ({}): mass must be positive", b, body.name);
    }

    SimulationResult out;
    if (!scene.fixed_motion.empty() && scene.fixed_motion.size() != scene.fixed.size())
        fail("{} fixed motions for {} fixed selectors", scene.fixed_motion.size(), scene.fixed.size());
    if (!scene.obstacle_motion.empty() && scene.obstacle_motion.size() != scene.obstacles.size())
        fail("{} obstacle motions for {} obstacles", scene.obstacle_motion.size(), scene.obstacles.size());
    for (size_t k = 0; k < scene.fixed_motion.size(); ++k) check_motion(scene.fixed_motion[k], fmt::format("fixed[{}]", k));
    for (size_t k = 0; k < scene.obstacle_motion.size(); ++k)
        check_motion(scene.obstacle_motion[k], fmt::format("obstacles[{}]", k));
    const SelectedFixed selected = select_fixed(scene, X, tol);
    constraints::FixedNodes fixed = selected.fixed;
    const MatX3 end_offset = fixed_end_offsets(scene, selected, X);
    if (scene.nodal_forces.rows() != 0 && scene.nodal_forces.rows() != X.rows())
        fail("{} rows of nodal forces for {} nodes of {}", scene.nodal_forces.rows(), X.rows(), scene.mesh_source);
    if (scene.start_positions.rows() != 0 && scene.start_positions.rows() != X.rows())
        fail("{} start positions for {} nodes of {}", scene.start_positions.rows(), X.rows(), scene.mesh_source);
    if (scene.start_positions.rows() != 0 && !scene.start_positions.allFinite())
        fail("the start positions of {}: a value is not finite", scene.mesh_source);
    if (scene.nodal_forces.rows() != 0 && !scene.nodal_forces.allFinite())
        fail("nodal forces on {}: a value is not finite", scene.mesh_source);
    const mesh::BoundarySurface boundary = mesh::extract_boundary(scene.mesh.tets, model.num_nodes());
    const std::vector<Index> surface(boundary.nodes.data(), boundary.nodes.data() + boundary.nodes.size());
    const Index n = model.num_dofs();
    const Index nb = static_cast<Index>(scene.rigid_bodies.size());
    const Index num_dofs = n + 3 * nb;
    if (!scene.obstacle_friction.empty() && scene.obstacle_friction.size() != scene.obstacles.size())
        fail("{} friction coefficients for {} obstacles", scene.obstacle_friction.size(), scene.obstacles.size());
    for (size_t o = 0; o < scene.obstacle_friction.size(); ++o)
        if (!(scene.obstacle_friction[o] >= 0.0) || !std::isfinite(scene.obstacle_friction[o]))
            fail("obstacles[{}]: the friction coefficient must be finite and non-negative, got {}", o,
                 scene.obstacle_friction[o]);
    for (size_t b = 0; b < scene.rigid_bodies.size(); ++b)
        if (!(scene.rigid_bodies[b].friction >= 0.0) || !std::isfinite(scene.rigid_bodies[b].friction))
            fail("rigid_bodies[{}]: the friction coefficient must be finite and non-negative, got {}", b,
                 scene.rigid_bodies[b].friction);
    const double margin = scene.contact_margin > 0.0 ? scene.contact_margin : kDefaultMargin * diagonal;
    // The load path: at load factor t the obstacles and fixed nodes are moved by t of their
    // motions and gravity is t g.
    const PrescribedMotion no_motion;
    std::vector<Obstacle> start_obstacles = scene.obstacles;  // where the obstacles are at t = 0
    std::vector<PrescribedMotion> motions = scene.obstacle_motion;
    motions.resize(scene.obstacles.size());
    const auto obstacle_motion = [&](size_t o) -> const PrescribedMotion& { return motions[o]; };
    const auto fixed_motion = [&](size_t k) -> const PrescribedMotion& {
        return scene.fixed_motion.empty() ? no_motion : scene.fixed_motion[selected.selector[k]];
    };
    // Obstacles smaller than the surface's triangles touch points between the nodes too: a
    // sphere where each face and edge comes nearest to its centre, a box samples on the faces.
    double longest_edge = 0.0;
    for (Index f = 0; f < boundary.faces.rows(); ++f)
        for (int k = 0; k < 3; ++k)
            longest_edge = std::max(longest_edge, (X.row(boundary.faces(f, k)) - X.row(boundary.faces(f, (k + 1) % 3))).norm());
    std::vector<ContactSample> samples;
    std::vector<int> small_spheres;
    for (size_t o = 0; o < scene.obstacles.size(); ++o) {
        const Obstacle& ob = scene.obstacles[o];
        if (const auto* sphere = std::get_if<SphereObstacle>(&ob)) {
            if (kSamplesPerRadius * longest_edge > sphere->radius) small_spheres.push_back(static_cast<int>(o));
        } else if (const auto* box = std::get_if<BoxObstacle>(&ob)) {
            const double r = box->half_extents.minCoeff();
            const int level = static_cast<int>(std::min<double>(kMaxSampleLevel, std::ceil(kSamplesPerRadius * longest_edge / r)));
            const std::vector<ContactSample> more = face_samples(boundary.faces, level, static_cast<int>(o));
            samples.insert(samples.end(), more.begin(), more.end());
        }
    }
    // An obstacle that the surface starts inside is brought in along the load path instead of
    // pushing the surface out in one Newton step: it starts backed off along the mean outward
    // normal of the surface points inside it (a plane along its own normal), far enough to touch
    // none, and moves to where the scene puts it.
    const std::vector<RigidBox> no_bodies;
    const auto inside = [&](const std::vector<Obstacle>& obstacles) {
        const ContactGeometry g{&surface, &obstacles, &no_bodies, num_dofs, n, nullptr, 0.0,
                                samples.empty() ? nullptr : &samples, &boundary.faces,
                                small_spheres.empty() ? nullptr : &small_spheres};
        return penetrations(g, X, VecX());
    };
    const MatX3 rest_normals = geometry::vertex_normals(X, boundary.faces);
    for (size_t o = 0; o < scene.obstacles.size(); ++o) {
        Vec3 direction = Vec3::Zero();
        double depth = 0.0;
        for (const auto& [pair, d] : inside(scene.obstacles)) {
            if (pair.obstacle != static_cast<int>(o)) continue;
            depth = std::max(depth, d);
            if (pair.node >= 0) direction += rest_normals.row(pair.node).transpose();
            else
                for (int a = 0; a < 3; ++a) direction += pair.weights[a] * rest_normals.row(pair.nodes[static_cast<size_t>(a)]).transpose();
        }
        if (depth == 0.0) continue;
        if (const auto* plane = std::get_if<PlaneObstacle>(&scene.obstacles[o])) direction = -plane->normal;
        if (!(direction.norm() > 0.0) || motions[o].angle_deg != 0.0)
            fail("obstacles[{}] ({}): {} starts inside the surface of {} and cannot be brought in along a "
                 "straight path; move it out or give it a motion that ends there",
                 o, obstacle_kind(scene.obstacles[o]), obstacle_kind(scene.obstacles[o]), scene.mesh_source);
        direction.normalize();
        PrescribedMotion back;
        std::vector<Obstacle> trial = scene.obstacles;
        for (double distance = depth + margin;; distance *= 2.0) {
            back.translation = distance * direction;
            trial[o] = moved(scene.obstacles[o], back, 1.0);
            const auto still = inside(trial);
            if (std::none_of(still.begin(), still.end(), [&](const auto& p) { return p.first.obstacle == static_cast<int>(o); }))
                break;
            if (distance > 10.0 * diagonal)
                fail("obstacles[{}] ({}) cannot be backed out of {}", o, obstacle_kind(scene.obstacles[o]), scene.mesh_source);
        }
        start_obstacles[o] = trial[o];
        motions[o].translation -= back.translation;
        logger.info("obstacles[{}] ({}) starts {:.3e} m inside the surface: brought in from {:.3e} m away along the load path",
                    o, obstacle_kind(scene.obstacles[o]), depth, back.translation.norm());
    }
    double travel = 0.0;
    for (size_t o = 0; o < scene.obstacles.size(); ++o) {
        const PrescribedMotion& m = obstacle_motion(o);
        travel = std::max(travel, m.path_length(reference_point(start_obstacles[o])) +
                                      std::abs(m.angle_deg) * 3.14159265358979323846 / 180.0 *
                                          obstacle_radius(start_obstacles[o]));
    }
    for (size_t k = 0; k < fixed.nodes.size(); ++k)
        travel = std::max(travel, fixed_motion(k).path_length(X.row(fixed.nodes[k])) +
                                      end_offset.row(static_cast<Index>(k)).norm());
    // Per step, nothing travels more than a quarter of the mean surface edge, nor a quarter of
    // the radius of a moving obstacle (a small indenter must not pass through the surface within
    // one step).
    double step_travel = kAutoStepTravel * mean_edge(X, boundary.faces);
    for (size_t o = 0; o < scene.obstacles.size(); ++o)
        if (!motions[o].is_identity() && obstacle_radius(start_obstacles[o]) > 0.0)
            step_travel = std::min(step_travel, kAutoStepTravel * obstacle_radius(start_obstacles[o]));
    const bool started = scene.start_positions.rows() != 0;
    const Index steps = scene.load_steps > 0 ? scene.load_steps
                        : started        ? 1
                        : travel > 0.0 ? std::clamp<Index>(static_cast<Index>(std::ceil(travel / step_travel)), 1, kMaxAutoSteps)
                                       : 1;
    std::vector<Obstacle> obstacles = scene.obstacles;
    const auto set_load = [&](double t) {
        for (size_t o = 0; o < obstacles.size(); ++o) obstacles[o] = moved(start_obstacles[o], obstacle_motion(o), t);
        for (size_t k = 0; k < fixed.nodes.size(); ++k)
            fixed.targets.row(static_cast<Index>(k)) =
                fixed_motion(k).apply(X.row(fixed.nodes[k]), t).transpose() + t * end_offset.row(static_cast<Index>(k));
    };
    const ContactGeometry geometry{&surface, &obstacles, &scene.rigid_bodies, num_dofs, n,
                                   &scene.obstacle_friction, kTouchFraction * margin,
                                   samples.empty() ? nullptr : &samples, &boundary.faces,
                                   small_spheres.empty() ? nullptr : &small_spheres};
    FrictionAnchors anchors, committed_anchors;
    logger.info("{}: {} nodes, {} tetrahedra, {} fixed nodes, {} obstacles, {} rigid bodies{}{}",
                scene.mesh_source, model.num_nodes(), scene.mesh.num_tets(), fixed.nodes.size(),
                scene.obstacles.size(), nb, steps > 1 ? fmt::format(", {} load steps", steps) : "",
                samples.empty() && small_spheres.empty() ? "" : ", contact points between the surface nodes");

    solver::ExtraDofs extra;
    extra.initial.resize(3 * nb);
    extra.external_forces.resize(3 * nb);
    extra.proximal_stiffness = VecX::Constant(3 * nb, scene.body_proximal_stiffness);
    for (Index b = 0; b < nb; ++b) {
        extra.initial.segment<3>(3 * b) = scene.rigid_bodies[static_cast<size_t>(b)].shape.center;
        extra.external_forces.segment<3>(3 * b) = scene.rigid_bodies[static_cast<size_t>(b)].mass * scene.gravity;
    }
    if (nb > 0) extra.coupled_nodes = surface;
    std::vector<ContactPair> pairs;  // of the latest contact rows, for the outputs
    Index fixed_rows = 0;
    const auto rows = [&](const MatX3& x, const VecX& centers) {
        const constraints::ConstraintSet fixed_set = constraints::fixed_node_constraints(fixed, x, num_dofs);
        fixed_rows = fixed_set.size();
        ContactRows contact = contact_constraints(geometry, x, centers, margin, &anchors);
        pairs = std::move(contact.pairs);
        return concatenate(concatenate(fixed_set, contact.rows), body_locks(scene, centers, num_dofs, n));
    };
    VecX f_ext = model.gravity_forces(scene.gravity);
    if (scene.nodal_forces.rows() != 0) f_ext += flat(scene.nodal_forces);
    // A sphere, box or rigid body whose centre ends inside the body has been passed through:
    // Newton steps longer than the obstacle carried the surface points near it past it, and once
    // they are past, none is near enough for a contact row, so the body relaxes around it and the
    // solve converges to a state at rest and wrong. Such a load step is refused, so that its
    // increment is halved (from the last equilibrium, where the obstacle pressed the surface, a
    // smaller increment starts Newton nearer its solution). One inside from the start (touching no
    // surface point, so not backed out above) is no solution either; no increment helps it, so it
    // is left to the check of the result.
    const MatX3& start_positions = started ? scene.start_positions : X;
    ContactGeometry at_start = geometry;
    at_start.obstacles = &start_obstacles;
    const std::vector<ObstacleInside> inside_at_start =
        obstacles_inside(at_start, boundary.faces, start_positions, extra.initial);
    const auto from_start = [&](const ObstacleInside& in) {
        return std::any_of(inside_at_start.begin(), inside_at_start.end(), [&](const ObstacleInside& s) {
            return s.obstacle == in.obstacle && s.body == in.body;
        });
    };
    const auto name_of = [&](const ObstacleInside& in) {
        return in.obstacle >= 0
                   ? fmt::format("obstacles[{}] ({})", in.obstacle, obstacle_kind(scene.obstacles[static_cast<size_t>(in.obstacle)]))
                   : fmt::format("rigid body '{}'", scene.rigid_bodies[static_cast<size_t>(in.body)].name);
    };
    // Which obstacle, where, and whether contacts press on it (`pairs` are the solve's last rows).
    const auto passed_through = [&](const ObstacleInside& in, const solver::StaticResult& solved) {
        Index contacts = 0;
        for (size_t k = 0; k < pairs.size(); ++k) {
            const Index row = fixed_rows + static_cast<Index>(k);
            if (pairs[k].obstacle == in.obstacle && pairs[k].body == in.body && row < solved.lambda.size() &&
                solved.constraints.kinds[static_cast<size_t>(row)] == constraints::ConstraintKind::Unilateral &&
                solved.lambda[row] > 0.0)
                ++contacts;
        }
        return fmt::format("{} passed through the surface of {}: its centre ({:.4e}, {:.4e}, {:.4e}) m lies inside the "
                           "deformed surface, with {}",
                           name_of(in), scene.mesh_source, in.center.x(), in.center.y(), in.center.z(),
                           contacts == 0 ? std::string("no contact on it")
                                         : fmt::format("{} contacts pushing the surface out from inside", contacts));
    };
    const auto point_name = [&](const ContactPair& p) {
        return p.node >= 0 ? fmt::format("surface node {}", p.node)
                           : fmt::format("the surface point between nodes {}, {} and {}", p.nodes[0], p.nodes[1], p.nodes[2]);
    };
    const auto obstacle_name = [&](const ContactPair& p) {
        return p.obstacle >= 0 ? name_of({p.obstacle, -1, Vec3::Zero()}) : name_of({-1, p.body, Vec3::Zero()});
    };
    // A surface point with no contact row whose Newton step would take it into the core of a box,
    // sphere or rigid body (first_core_entry) stops where it reaches the obstacle's surface: a
    // step longer than the obstacle carried it past, and a body falling onto a thin plate went
    // through it in one step and came to rest below it with no contact; a cube dropped onto a
    // beam fell through it. Stopped there, the point has a row at the next iteration, on the face
    // it came to.
    solver::StaticOptions newton = scene.solver;
    if (!scene.obstacles.empty() || nb > 0)
        newton.step_limit = [&](const MatX3& x, const VecX& centers, const VecX& dx) {
            const MatX3 x1 = x + as_rows(VecX(dx.head(n)));
            const VecX c1 = centers + dx.tail(3 * nb);
            const CoreEntry entry = first_core_entry(geometry, x, centers, geometry, x1, c1, margin);
            if (!entry.found) return 1.0;
            logger.debug("newton: {:.3g} of the step takes {} to {}, on its way into its core", entry.fraction,
                         point_name(entry.pair), obstacle_name(entry.pair));
            return entry.fraction;
        };
    // Where the last accepted load step left the obstacles, for the check of the next one's path.
    double committed_t = 0.0;
    std::vector<Obstacle> committed_obstacles = start_obstacles;
    const solver::LoadSolve solve_at = [&](double t, const MatX3& from, const VecX& from_extra) {
        set_load(t);
        anchors = committed_anchors;  // a failed attempt leaves no anchors behind
        solver::ExtraDofs e = extra;
        e.initial = from_extra;
        e.external_forces = t * extra.external_forces;
        solver::StaticResult solved = solver::solve_static(model, t * f_ext, rows, newton, logger, from, e);
        if (!solved.converged) return solved;
        if (solved.limited_steps > 0)
            logger.info("newton: {} step{} stopped where a surface point would have passed into an obstacle",
                        solved.limited_steps, solved.limited_steps == 1 ? "" : "s");
        for (const ObstacleInside& in : obstacles_inside(geometry, boundary.faces, solved.positions, solved.extra))
            if (!from_start(in)) {
                solved.converged = false;
                solved.message = passed_through(in, solved);
                return solved;
            }
        // A moving obstacle jumps from where the last load step left it to where this one puts it
        // before Newton starts, and Newton's steps (limited above) do not see that jump: an
        // indenter moved by more than its thickness in one load step passed the surface and
        // touched nothing. Each surface point at the last equilibrium, taken in the frame of the
        // obstacle as it moves, may not go through the obstacle's core; if one does, the load step
        // is refused and its increment halved. (The points' own paths are not checked here: a
        // beam that wraps over a ball has tip nodes whose straight path from rest runs through it.)
        ContactGeometry before = geometry;
        before.obstacles = &committed_obstacles;
        const CoreEntry crossed = first_core_entry(before, from, from_extra, geometry, from, from_extra,
                                                   -std::numeric_limits<double>::infinity());
        if (crossed.found) {
            solved.converged = false;
            solved.message = fmt::format("{} moved past {} between load factors {:.4g} and {:.4g}",
                                         obstacle_name(crossed.pair), point_name(crossed.pair), committed_t, t);
        }
        return solved;
    };
    // Load steps never smaller than the first one halved max_step_halvings times: a soft organ
    // under gravity against a limit point crept on in steps halved after every success, down to
    // 1e-13 of the load, for minutes.
    const auto follow_path = [&](Index path_steps) {
        solver::ContinuationOptions stepping{path_steps, scene.max_step_halvings};
        stepping.min_increment =
            std::ldexp(1.0 / static_cast<double>(path_steps), -static_cast<int>(scene.max_step_halvings));
        anchors = committed_anchors = FrictionAnchors{};
        out.steps_stopped_at_obstacles = 0;
        committed_t = 0.0;
        committed_obstacles = start_obstacles;
        return solver::solve_continuation(solve_at, start_positions, extra.initial, stepping, logger,
                                          [&](double t, const solver::StaticResult& accepted) {
                                              out.steps_stopped_at_obstacles += accepted.limited_steps;
                                              committed_anchors = anchors;
                                              committed_t = t;
                                              committed_obstacles = obstacles;
                                          });
    };
    solver::ContinuationResult path = follow_path(steps);
    // The steps bcid chose that did not get through (an organ pressed by an indenter can reach a
    // contact state, on one path, that Newton does not leave at the smallest increment, where a
    // path of smaller steps passes: a 11 cm kidney indented by 30 %, 11 automatic steps failed at
    // 79 % of the motion, 22, 44 and 88 steps converge): the whole path once more from the start,
    // with kRetryStepFactor times the steps. Steps the scene gives are kept as given.
    if (!path.converged && scene.load_steps <= 0 && !started && travel > 0.0 && steps < kMaxAutoSteps) {
        const Index more = std::min(kMaxAutoSteps, kRetryStepFactor * steps);
        logger.info("the load path did not get through in {} steps ({}); again from the start in {}", steps,
                    path.message.empty() ? path.last.message : path.message, more);
        solver::ContinuationResult again = follow_path(more);
        again.total_iterations += path.total_iterations;
        if (!again.converged && again.message.empty()) again.message = again.last.message;
        if (!again.converged)
            again.message = fmt::format("{} steps and again {} from the start: {}", steps, more, again.message);
        path = std::move(again);
    }
    out.solve = path.last;
    if (!path.converged && path.attempts.size() > 1) out.solve.message = path.message;
    if (!out.solve.converged && model.material().law == fem::MaterialLaw::Corotational && !scene.obstacles.empty() &&
        out.solve.message.find("neo_hookean") == std::string::npos)
        out.solve.message += "; with obstacles, the neo-Hookean law (material.law \"neo_hookean\") can converge where "
                             "the co-rotational one does not";
    out.load_steps = path.attempts;
    out.total_iterations = path.total_iterations;
    out.load_factor = path.load_factor;
    set_load(path.converged ? 1.0 : path.attempts.back().load_factor);
    rows(out.solve.positions, out.solve.extra);  // the pairs of the final rows
    out.obstacles = obstacles;
    if (out.solve.converged && !inside_at_start.empty()) {
        // Wherever it ends (the surface can pass it on the way out too), the result is no solution.
        const ObstacleInside& in = inside_at_start.front();
        out.solve.converged = false;
        out.solve.message = fmt::format("{} is inside {} from the start: its centre ({:.4e}, {:.4e}, {:.4e}) m lies "
                                        "inside the surface, where no contact reaches it: move it out of the body",
                                        name_of(in), scene.mesh_source, in.center.x(), in.center.y(), in.center.z());
    } else if (out.solve.converged) {
        // solve_at has checked every accepted load step; the result is checked again so that no
        // other way to a converged result (a later change of the load path) can skip the rule.
        const std::vector<ObstacleInside> inside_at_end =
            obstacles_inside(geometry, boundary.faces, out.solve.positions, out.solve.extra);
        if (!inside_at_end.empty()) {
            out.solve.converged = false;
            out.solve.message = passed_through(inside_at_end.front(), out.solve);
        }
    }

    out.displacement = out.solve.displacements;
    out.von_mises = out.solve.element_von_mises.size() == model.tets().rows()
                        ? model.von_mises_field(out.solve.element_von_mises)
                        : model.von_mises_stress(out.solve.displacements);
    out.strain_energy = out.solve.strain_energy;
    out.potential_energy = out.strain_energy - f_ext.dot(flat(out.solve.displacements));
    out.fixed_force = MatX3::Zero(model.num_nodes(), 3);
    out.contact_force = MatX3::Zero(model.num_nodes(), 3);
    out.friction_force = MatX3::Zero(model.num_nodes(), 3);
    out.obstacle_forces.assign(scene.obstacles.size(), Vec3::Zero());
    const constraints::ConstraintSet& set = out.solve.constraints;
    const VecX& lambda = out.solve.lambda;
    for (Index r = 0; r < set.size(); ++r) {
        const bool is_contact = r >= fixed_rows && r < fixed_rows + static_cast<Index>(pairs.size());
        const auto kind = set.kinds[static_cast<size_t>(r)];
        if (is_contact && kind == constraints::ConstraintKind::Unilateral && lambda[r] > 0.0) ++out.contacts;
        const int obstacle = is_contact ? pairs[static_cast<size_t>(r - fixed_rows)].obstacle : -1;
        for (SparseRowMatrix::InnerIterator it(set.jacobian, r); it; ++it) {
            if (it.col() >= n) continue;
            if (obstacle >= 0) out.obstacle_forces[static_cast<size_t>(obstacle)][it.col() % 3] += it.value() * lambda[r];
            MatX3& target = is_contact ? out.contact_force : out.fixed_force;
            target(it.col() / 3, it.col() % 3) += it.value() * lambda[r];
            if (kind == constraints::ConstraintKind::Friction)
                out.friction_force(it.col() / 3, it.col() % 3) += it.value() * lambda[r];
        }
    }
    // One count per frictional contact that carries load: inside its disk or on the rim.
    for (Index r = 0; r < set.size(); ++r) {
        if (set.kinds[static_cast<size_t>(r)] != constraints::ConstraintKind::Friction) continue;
        const Index last = set.friction_group_end(r);
        const double bound = set.friction[r] * std::max(0.0, lambda[set.friction_normal[static_cast<size_t>(r)]]);
        if (bound > 0.0) {
            const double tangential = lambda.segment(r, last - r + 1).norm();
            ++(tangential < bound * (1.0 - kRimTolerance) ? out.sticking_contacts : out.slipping_contacts);
        }
        r = last;
    }
    out.constraint_force = out.fixed_force + out.contact_force;
    out.constraint_kind = VecXi::Zero(model.num_nodes());
    for (Index i = 0; i < model.num_nodes(); ++i)
        if (out.contact_force.row(i).squaredNorm() > 0.0)
            out.constraint_kind[i] = static_cast<int>(NodeConstraintKind::Contact);
    for (const Index i : fixed.nodes) out.constraint_kind[i] = static_cast<int>(NodeConstraintKind::Fixed);
    out.fixed_nodes = fixed.nodes;
    out.max_penetration = max_penetration(geometry, out.solve.positions, out.solve.extra);
    for (Index b = 0; b < nb; ++b) {
        const RigidBox& body = scene.rigid_bodies[static_cast<size_t>(b)];
        RigidBodyState state;
        state.name = body.name;
        state.center = out.solve.extra.segment<3>(3 * b);
        state.rotation = body.shape.rotation;
        state.contact_force = out.solve.extra_constraint_forces.segment<3>(3 * b);
        for (int a = 0; a < 3; ++a)  // the lock rows' reactions are not contact forces
            if (!body.free_axes[static_cast<size_t>(a)]) state.contact_force[a] = 0.0;
        state.weight = body.mass * scene.gravity.norm();
        if (out.solve.last_step.size() == num_dofs) state.last_step = out.solve.last_step.segment<3>(n + 3 * b);
        out.total_body_weight += state.weight;
        out.bodies.push_back(state);
    }
    if (!out.solve.converged)
        for (Index b = 0; b < nb; ++b) {
            // A body whose weight no contact balances has not come to rest: say which one.
            const RigidBodyState& state = out.bodies[static_cast<size_t>(b)];
            const Vec3 unbalanced = scene.rigid_bodies[static_cast<size_t>(b)].mass * scene.gravity + state.contact_force;
            Vec3 free_unbalanced = unbalanced;
            for (int a = 0; a < 3; ++a)
                if (!scene.rigid_bodies[static_cast<size_t>(b)].free_axes[static_cast<size_t>(a)]) free_unbalanced[a] = 0.0;
            if (free_unbalanced.norm() > 1e-3 * std::max(state.weight, 1e-300))
                out.solve.message += fmt::format(
                    "; rigid body '{}' does not come to rest: {:.3e} N of its {:.3e} N weight is not "
                    "carried by contacts (last step {:.3e} m); is it above the mesh?",
                    state.name, free_unbalanced.norm(), state.weight, state.last_step.norm());
        }
    out.total_weight = (model.lumped_masses().sum() * scene.gravity).norm();
    out.total_constraint_force = sum_of_rows(out.constraint_force);
    out.inverted_elements = model.count_inverted_elements(out.displacement);
    if (out.solve.converged && out.inverted_elements > 0) {
        // The co-rotational law has an equilibrium with elements turned inside out: the model's
        // answer, not a body's. (A neo-Hookean solve never converges with one inverted.)
        out.warnings.push_back(fmt::format(
            "converged with {} of {} elements inverted (det F <= 0): the {} law gives an element "
            "passed through zero volume a finite energy, so this equilibrium is not a physical shape; "
            "the neo-Hookean law (material.law \"neo_hookean\") resists inversion",
            out.inverted_elements, model.tets().rows(), fem::to_string(model.material().law)));
        logger.warn("{}", out.warnings.back());
    }
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace bcid::simulation

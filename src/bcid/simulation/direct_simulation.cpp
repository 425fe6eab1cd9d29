// Direct simulation: fixed nodes, gravity, contacts (frictionless or Coulomb) with obstacles and
// rigid bodies.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/contact_constraints.hpp>
#include <bcid/simulation/fixed_constraints.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bcid::simulation {

namespace {

// Contact candidates: surface nodes closer than this fraction of the model size to an obstacle.
// Rows are rebuilt every Newton iteration, so a node that moves closer joins the next one.
constexpr double kDefaultMargin = 0.02;
// A frictional contact is anchored once its node is within this fraction of the margin.
constexpr double kTouchFraction = 1e-3;
// A frictional contact slips when its tangential force is within this fraction of mu lambda_n.
constexpr double kRimTolerance = 1e-6;

FixedNodes select_fixed(const SimulationScene& scene, const MatX3& X, double tol) {
    FixedNodes fixed;
    for (size_t s = 0; s < scene.fixed.size(); ++s) {
        const std::vector<Index> nodes = select_nodes(scene.fixed[s], X, tol);
        if (nodes.empty())
            fail("fixed[{}] ({}) selects no node of {}", s, describe(scene.fixed[s]), scene.mesh_source);
        fixed.nodes.insert(fixed.nodes.end(), nodes.begin(), nodes.end());
    }
    std::sort(fixed.nodes.begin(), fixed.nodes.end());
    fixed.nodes.erase(std::unique(fixed.nodes.begin(), fixed.nodes.end()), fixed.nodes.end());
    fixed.targets.resize(static_cast<Index>(fixed.nodes.size()), 3);
    for (size_t k = 0; k < fixed.nodes.size(); ++k) fixed.targets.row(static_cast<Index>(k)) = X.row(fixed.nodes[k]);
    return fixed;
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
    const double diagonal = (X.colwise().maxCoeff() - X.colwise().minCoeff()).norm();
    const double tol = scene.selection_tolerance > 0.0 ? scene.selection_tolerance : 1e-9 * diagonal;
    for (size_t o = 0; o < scene.obstacles.size(); ++o)
        check_obstacle(scene.obstacles[o], fmt::format("obstacles[{}]", o));
    for (size_t b = 0; b < scene.rigid_bodies.size(); ++b) {
        const RigidBox& body = scene.rigid_bodies[b];
        check_obstacle(body.shape, fmt::format("rigid_bodies[{}] ({})", b, body.name));
        if (!(body.mass > 0.0)) fail("rigid_bodies[{}] ({}): mass must be positive", b, body.name);
    }

    SimulationResult out;
    const FixedNodes fixed = select_fixed(scene, X, tol);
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
    const ContactGeometry geometry{&surface, &scene.obstacles, &scene.rigid_bodies, num_dofs, n,
                                   &scene.obstacle_friction, kTouchFraction * margin};
    FrictionAnchors anchors;
    logger.info("{}: {} nodes, {} tetrahedra, {} fixed nodes, {} obstacles, {} rigid bodies",
                scene.mesh_source, model.num_nodes(), scene.mesh.num_tets(), fixed.nodes.size(),
                scene.obstacles.size(), nb);

    ExtraDofs extra;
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
        const constraints::ConstraintSet fixed_set = fixed_node_constraints(fixed, x, num_dofs);
        fixed_rows = fixed_set.size();
        ContactRows contact = contact_constraints(geometry, x, centers, margin, &anchors);
        pairs = std::move(contact.pairs);
        return concatenate(concatenate(fixed_set, contact.rows), body_locks(scene, centers, num_dofs, n));
    };
    const VecX f_ext = model.gravity_forces(scene.gravity);
    out.solve = solve_static(model, f_ext, rows, scene.solver, logger, {}, extra);
    rows(out.solve.positions, out.solve.extra);  // the pairs of the final rows

    out.displacement = out.solve.displacements;
    out.von_mises = model.von_mises_stress(out.solve.displacements);
    out.strain_energy = model.evaluate(out.solve.displacements, fem::Tangent::Consistent, false).strain_energy;
    out.potential_energy = out.strain_energy - f_ext.dot(flat(out.solve.displacements));
    out.fixed_force = MatX3::Zero(model.num_nodes(), 3);
    out.contact_force = MatX3::Zero(model.num_nodes(), 3);
    out.friction_force = MatX3::Zero(model.num_nodes(), 3);
    const constraints::ConstraintSet& set = out.solve.constraints;
    const VecX& lambda = out.solve.lambda;
    for (Index r = 0; r < set.size(); ++r) {
        const bool is_contact = r >= fixed_rows && r < fixed_rows + static_cast<Index>(pairs.size());
        const auto kind = set.kinds[static_cast<size_t>(r)];
        if (is_contact && kind == constraints::ConstraintKind::Unilateral && lambda[r] > 0.0) ++out.contacts;
        for (SparseRowMatrix::InnerIterator it(set.jacobian, r); it; ++it) {
            if (it.col() >= n) continue;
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
    out.total_constraint_force = out.constraint_force.colwise().sum().transpose();
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace bcid::simulation

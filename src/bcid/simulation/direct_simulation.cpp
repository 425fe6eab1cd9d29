// Direct simulation with fixed nodes and gravity.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/simulation/fixed_constraints.hpp>

#include <algorithm>
#include <chrono>

namespace bcid::simulation {

SimulationResult run_simulation(const SimulationScene& scene, const Logger& logger) {
    const auto start = std::chrono::steady_clock::now();
    const fem::CorotationalModel model(scene.mesh, scene.material, scene.mesh_source);
    const MatX3& X = model.rest_positions();
    const double diagonal = (X.colwise().maxCoeff() - X.colwise().minCoeff()).norm();
    const double tol = scene.selection_tolerance > 0.0 ? scene.selection_tolerance : 1e-9 * diagonal;

    SimulationResult out;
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
    logger.info("{}: {} nodes, {} tetrahedra, {} fixed nodes", scene.mesh_source, model.num_nodes(),
                scene.mesh.num_tets(), fixed.nodes.size());

    const VecX f_ext = model.gravity_forces(scene.gravity);
    out.solve = solve_static(
        model, f_ext, [&](const MatX3& x) { return fixed_node_constraints(fixed, x); },
        scene.solver, logger);
    out.displacement = out.solve.displacements;
    out.von_mises = model.von_mises_stress(out.solve.displacements);
    out.constraint_force = out.solve.constraint_forces;
    out.constraint_kind = VecXi::Zero(model.num_nodes());
    for (const Index i : fixed.nodes) out.constraint_kind[i] = static_cast<int>(NodeConstraintKind::Fixed);
    out.fixed_nodes = fixed.nodes;
    out.total_weight = (model.lumped_masses().sum() * scene.gravity).norm();
    out.total_constraint_force = out.constraint_force.colwise().sum().transpose();
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace bcid::simulation

// The direct simulation: a scene (mesh, material, gravity, fixed nodes) solved to static
// equilibrium; it produces the ground truth that registrations are compared against.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/fem/material.hpp>
#include <bcid/mesh/tet_mesh.hpp>
#include <bcid/simulation/node_selection.hpp>
#include <bcid/simulation/static_solve.hpp>

#include <string>
#include <vector>

namespace bcid::simulation {

/// Everything a direct simulation needs (SI units).
struct SimulationScene {
    mesh::TetMesh mesh;
    std::string mesh_source = "mesh";  ///< file name, for messages
    fem::Material material;
    Vec3 gravity = Vec3(0.0, -9.81, 0.0);
    std::vector<NodeSelector> fixed;   ///< each selector must select at least one node
    double selection_tolerance = 0.0;  ///< m; <= 0: 1e-9 of the bounding-box diagonal
    StaticOptions solver;
};

/// Constraint kind per node in outputs.
enum class NodeConstraintKind : int { None = 0, Fixed = 1, Contact = 2 };

/// Results of a direct simulation.
struct SimulationResult {
    StaticResult solve;
    MatX3 displacement;                 ///< (#V x 3) m
    fem::VonMisesField von_mises;       ///< Pa
    MatX3 constraint_force;             ///< (#V x 3) N, zero where no constraint acts
    VecXi constraint_kind;              ///< (#V) NodeConstraintKind
    std::vector<Index> fixed_nodes;
    double total_weight = 0.0;          ///< |sum m_i g| (N)
    Vec3 total_constraint_force = Vec3::Zero();  ///< sum of constraint forces (N)
    double wall_time_s = 0.0;
};

/// Solves the scene; throws bcid::Error for an invalid mesh or material or a selector that
/// selects no node. Non-convergence is reported in result.solve (converged false, message).
SimulationResult run_simulation(const SimulationScene& scene, const Logger& logger = {});

}  // namespace bcid::simulation

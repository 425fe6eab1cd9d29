// The direct simulation: a scene (mesh, material, gravity, fixed nodes) solved to static
// equilibrium; it produces the ground truth that registrations are compared against.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/fem/material.hpp>
#include <bcid/mesh/tet_mesh.hpp>
#include <bcid/simulation/node_selection.hpp>
#include <bcid/simulation/obstacles.hpp>
#include <bcid/simulation/prescribed_motion.hpp>
#include <bcid/solver/continuation.hpp>
#include <bcid/solver/static_solve.hpp>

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
    /// Motion of each fixed selector's nodes along the load path (empty: every fixed node held
    /// at rest; else one per selector). A node selected twice follows its first selector.
    std::vector<PrescribedMotion> fixed_motion;
    /// Where each fixed selector's nodes end (empty: none does; else one per selector, 0 rows for
    /// a selector without). Rows follow a NodeIdSelector's ids; a node goes to its row at load
    /// factor 1 on the path motion(X, t) + t (row - motion(X, 1)). Only for NodeIdSelectors.
    std::vector<MatX3> fixed_positions;
    /// External nodal forces (N), ramped with the load like gravity (0 rows: none; else #V x 3).
    MatX3 nodal_forces;
    /// Where Newton starts (m; 0 rows: the rest shape; else #V x 3). With a start and automatic
    /// load steps the whole load is solved in one step from there: for loads whose equilibrium
    /// from rest is not unique (dead forces that hold a body, as bcid export writes them).
    MatX3 start_positions;
    double selection_tolerance = 0.0;  ///< m; <= 0: 1e-9 of the bounding-box diagonal
    std::vector<Obstacle> obstacles;   ///< rigid obstacles, at rest (t = 0)
    /// Motion of each obstacle along the load path (empty: all fixed; else one per obstacle).
    std::vector<PrescribedMotion> obstacle_motion;
    /// Coulomb friction coefficient per obstacle (empty: all frictionless); rigid bodies carry
    /// their own (RigidBox::friction).
    std::vector<double> obstacle_friction;
    std::vector<RigidBox> rigid_bodies;  ///< rigid boxes with mass, under gravity
    /// Surface nodes closer than this to an obstacle or body get a contact row each Newton
    /// iteration (m); <= 0: 2 % of the bounding-box diagonal.
    double contact_margin = 0.0;
    /// Proximal stiffness of the rigid bodies (N/m, see ExtraDofs); <= 0: 1e-3 of mean diag K.
    double body_proximal_stiffness = 0.0;
    /// Load steps: gravity, the prescribed motions and the release of nodes that start inside an
    /// obstacle are ramped linearly over this many equal steps (each halved when it does not
    /// converge or ends with an obstacle inside the body). 0: automatic, one step when nothing
    /// moves and nothing starts inside an obstacle, otherwise enough that no prescribed point
    /// travels more than a quarter of the mean surface edge per step.
    Index load_steps = 0;
    Index max_step_halvings = 6;  ///< see solver::ContinuationOptions
    /// Newton's options; a scene halves the steps that undo the previous one by default (contacts
    /// that come and go with each iteration: an 11k-tet liver indented by 6 cm took 977 Newton
    /// iterations and 177 s without, 148 and 27 s with, to the same equilibrium).
    solver::StaticOptions solver = [] {
        solver::StaticOptions o;
        o.halve_reversing_steps = true;
        o.extend_while_converging = true;
        return o;
    }();
};

/// Constraint kind per node in outputs.
enum class NodeConstraintKind : int { None = 0, Fixed = 1, Contact = 2 };

/// Final state of one rigid body.
struct RigidBodyState {
    std::string name;
    Vec3 center = Vec3::Zero();      ///< m
    Mat3 rotation = Mat3::Identity();
    Vec3 velocity = Vec3::Zero();    ///< m/s; zero at the quasi-static equilibrium
    Vec3 last_step = Vec3::Zero();   ///< translation of the last Newton step (m)
    Vec3 contact_force = Vec3::Zero();  ///< total force of the mesh on the body (N)
    double weight = 0.0;             ///< m |g| (N)
};

/// Results of a direct simulation.
struct SimulationResult {
    solver::StaticResult solve;         ///< the last load step's solve
    std::vector<solver::ContinuationRecord> load_steps;  ///< every attempted load step
    Index total_iterations = 0;         ///< Newton iterations over all load steps
    /// Newton steps of the accepted load steps that stopped where a surface point reached an
    /// obstacle it would have gone into (solver::StaticOptions::step_limit)
    Index steps_stopped_at_obstacles = 0;
    double load_factor = 0.0;           ///< the last load factor reached (1: the whole load)
    std::vector<Obstacle> obstacles;    ///< the obstacles where the last step left them
    std::vector<Vec3> obstacle_forces;  ///< (#obstacles) total contact force on the mesh (N)
    MatX3 displacement;                 ///< (#V x 3) m
    fem::VonMisesField von_mises;       ///< Pa
    MatX3 fixed_force;                  ///< (#V x 3) reactions of fixed nodes (N)
    MatX3 contact_force;                ///< (#V x 3) contact forces on the mesh, normal + friction (N)
    MatX3 friction_force;               ///< (#V x 3) the friction part of contact_force (N)
    MatX3 constraint_force;             ///< (#V x 3) fixed + contact (N), zero elsewhere
    VecXi constraint_kind;              ///< (#V) NodeConstraintKind
    std::vector<Index> fixed_nodes;
    Index contacts = 0;                 ///< contacts (normal rows) with lambda > 0
    Index sticking_contacts = 0;        ///< frictional contacts inside their Coulomb disk
    Index slipping_contacts = 0;        ///< frictional contacts on its rim
    double max_penetration = 0.0;       ///< m, over every surface node and obstacle
    std::vector<RigidBodyState> bodies;
    double total_weight = 0.0;          ///< |sum m_i g| of the mesh (N)
    double strain_energy = 0.0;         ///< of the mesh at equilibrium (J)
    double potential_energy = 0.0;      ///< strain energy - work of gravity on the mesh, f . u (J)
    double total_body_weight = 0.0;     ///< sum of the rigid bodies' weights (N)
    Vec3 total_constraint_force = Vec3::Zero();  ///< sum of constraint forces on the mesh (N)
    Index inverted_elements = 0;        ///< tets with det F <= 0 where the solve ended
    std::vector<std::string> warnings;  ///< what a converged result should be read with
    double wall_time_s = 0.0;
};

/// Solves the scene by the quasi-static Newton method; rigid bodies take a proximal step each
/// iteration (see ExtraDofs) and end in static equilibrium. Throws bcid::Error for an invalid
/// mesh, material, obstacle or body, or a selector that selects no node. Non-convergence is
/// reported in result.solve (converged false, message), and so is an equilibrium with the centre
/// of a sphere, box or rigid body inside the body (the surface passed through it) or one that
/// starts inside it: no contact reaches it there, and the state is no solution.
SimulationResult run_simulation(const SimulationScene& scene, const Logger& logger = {});

}  // namespace bcid::simulation

// Frictionless node-to-obstacle contact rows: g = signed distance >= 0, lambda >= 0 (N).
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/simulation/obstacles.hpp>

#include <vector>

namespace bcid::simulation {

/// What a contact row joins: a surface node and either a fixed obstacle or a rigid body.
struct ContactPair {
    Index node = 0;
    int obstacle = -1;  ///< index into the obstacles, or -1
    int body = -1;      ///< index into the rigid bodies, or -1
};

/// Contact rows and the pair behind each row.
struct ContactRows {
    constraints::ConstraintSet rows;
    std::vector<ContactPair> pairs;
};

/// Where the contact problem stands: the nodes that may touch, the obstacles, the rigid bodies
/// at their current centres, and the dof layout (3#V node dofs, then 3 per body).
struct ContactGeometry {
    const std::vector<Index>* surface_nodes = nullptr;
    const std::vector<Obstacle>* obstacles = nullptr;
    const std::vector<RigidBox>* bodies = nullptr;
    Index num_dofs = 0;
    Index body_dof_offset = 0;
};

/// One unilateral row per (surface node, obstacle or body) pair closer than `margin` (m):
/// g = phi(x_i) with J = n^T on the node (and -n^T on the body's translation), so that lambda
/// is the normal contact force (N) pushing the node out. `body_centers` (3 per body) are the
/// bodies' current centres.
ContactRows contact_constraints(const ContactGeometry& geometry, const MatX3& positions,
                                const VecX& body_centers, double margin);

/// Largest penetration max(0, -phi) over every surface node and every obstacle and body (m).
double max_penetration(const ContactGeometry& geometry, const MatX3& positions,
                       const VecX& body_centers);

/// The obstacle a rigid body is at centre `center`.
BoxObstacle body_at(const RigidBox& body, const Vec3& center);

}  // namespace bcid::simulation

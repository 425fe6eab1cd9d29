// Node-to-obstacle contact rows: g = signed distance >= 0, lambda >= 0 (N), and optional Coulomb
// friction rows anchored where the contact was made.
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/simulation/obstacles.hpp>

#include <array>
#include <map>
#include <tuple>
#include <vector>

namespace bcid::simulation {

/// What a contact row joins: a surface node (or a point between surface nodes) and either a
/// fixed obstacle or a rigid body.
struct ContactPair {
    /// The surface node; negative for a point between nodes, then a key that names the point
    /// (a face sample, or the point of a face or edge nearest a sphere) from one row to the next.
    Index node = 0;
    int obstacle = -1;  ///< index into the obstacles, or -1
    int body = -1;      ///< index into the rigid bodies, or -1
    std::array<Index, 3> nodes{};  ///< a point between nodes: x = sum_a weights[a] x_{nodes[a]}
    Vec3 weights = Vec3::Zero();
};

/// A point on the surface between its nodes, x = sum_a weights[a] x_{nodes[a]}, that touches one
/// obstacle: an obstacle smaller than the surface's triangles would slip between the nodes.
struct ContactSample {
    std::array<Index, 3> nodes{};
    Vec3 weights = Vec3::Zero();  ///< barycentric, sum 1
    int obstacle = 0;             ///< the obstacle it may touch
};

/// Samples on the edges and inside the faces (#F x 3 node indices) of a surface, on the
/// barycentric grid of `level` divisions per edge (level - 1 per edge, each edge once, and the
/// interior points of each face; none for level <= 1), for `obstacle`.
std::vector<ContactSample> face_samples(const MatX3i& faces, int level, int obstacle);

/// Contact rows and the pair behind each row (a contact with friction has three rows: its normal
/// row, then two friction rows).
struct ContactRows {
    constraints::ConstraintSet rows;
    std::vector<ContactPair> pairs;  ///< per row
};

/// Where each frictional contact was made, for its friction rows: the point on the obstacle
/// (for a rigid body, relative to the body's centre), set the first time the node comes within
/// the touch distance and kept while the node stays within the margin (a single quasi-static
/// load step: a sticking node stays at its anchor, a slipping one is pulled back towards it by
/// mu lambda_n).
struct FrictionAnchors {
    std::map<std::tuple<Index, int, int>, Vec3> points;  ///< (node, obstacle, body) -> anchor (m)
};

/// Where the contact problem stands: the nodes that may touch, the obstacles, the rigid bodies
/// at their current centres, and the dof layout (3#V node dofs, then 3 per body).
struct ContactGeometry {
    const std::vector<Index>* surface_nodes = nullptr;
    const std::vector<Obstacle>* obstacles = nullptr;
    const std::vector<RigidBox>* bodies = nullptr;
    Index num_dofs = 0;
    Index body_dof_offset = 0;
    /// Coulomb coefficient per obstacle (null or empty: frictionless); a rigid body's is its own.
    const std::vector<double>* obstacle_friction = nullptr;
    /// A frictional contact is anchored once its node is this close (m).
    double touch_distance = 0.0;
    /// Points between the surface nodes that touch one obstacle each. Null: nodes only.
    const std::vector<ContactSample>* samples = nullptr;
    /// The surface's faces (#F x 3 node indices) and the spheres that touch them where they come
    /// nearest: for each such sphere, each face whose nearest point to the centre lies inside it
    /// and each edge whose nearest point lies inside it gets a contact point there (a sphere
    /// smaller than the triangles cannot pass between the nodes). Null: nodes only.
    const MatX3i* faces = nullptr;
    const std::vector<int>* nearest_point_spheres = nullptr;
};

/// One unilateral row per (surface node, obstacle or body) pair closer than `margin` (m):
/// g = phi(x_i) with J = n^T on the node (and -n^T on the body's translation), so that lambda
/// is the normal contact force (N) pushing the node out. `body_centers` (3 per body) are the
/// bodies' current centres. With `anchors` and a positive friction coefficient, an anchored pair
/// adds two friction rows g_k = t_k . (x_i - a) (t_1, t_2 an orthonormal tangent basis of the
/// normal, a the anchor; -t_k on the body's translation), lambda_k the tangential force (N).
ContactRows contact_constraints(const ContactGeometry& geometry, const MatX3& positions,
                                const VecX& body_centers, double margin,
                                FrictionAnchors* anchors = nullptr);

/// An orthonormal pair of unit tangents of the unit normal n (a fixed function of n).
std::pair<Vec3, Vec3> tangent_basis(const Vec3& n);

/// Every (contact point, obstacle or body) pair inside its obstacle and how deep (m, > 0).
std::vector<std::pair<ContactPair, double>> penetrations(const ContactGeometry& geometry, const MatX3& positions,
                                                         const VecX& body_centers);

/// Largest penetration max(0, -phi) over every surface node and every obstacle and body (m).
double max_penetration(const ContactGeometry& geometry, const MatX3& positions,
                       const VecX& body_centers);

/// A sphere, box or rigid body whose centre lies inside the deformable body.
struct ObstacleInside {
    int obstacle = -1;           ///< index into the obstacles, or -1
    int body = -1;               ///< index into the rigid bodies, or -1
    Vec3 center = Vec3::Zero();  ///< its centre (m)
};

/// The spheres, boxes and rigid bodies (at `body_centers`, 3 per body) whose centre lies inside
/// the closed outward surface `faces` (#F x 3 node indices) at `positions` (#V x 3, m): a rigid
/// solid cannot be there, so the surface has slipped past it (planes, half-spaces without a
/// centre, are not checked).
std::vector<ObstacleInside> obstacles_inside(const ContactGeometry& geometry, const MatX3i& faces,
                                             const MatX3& positions, const VecX& body_centers);

/// Where a contact point first reaches the core of a box, sphere or rigid body on its straight
/// path from one state to another. The core is what lies deeper than half the obstacle's
/// inradius: the ball of half the radius, the box shrunk by half its smallest half extent. A point
/// that stops short of it is still on the side it came in by (the nearest face is the one it
/// crossed), and its row pushes it back out there; one carried past it is pushed out of the far
/// side, or passes the obstacle wholly and has no row at all: a body then falls through a thin
/// plate or a small ball in one Newton step (planes, half-spaces, have no far side: not followed).
struct CoreEntry {
    bool found = false;
    /// Of the path, in [0, 1]: where the point reaches the obstacle's surface on its way into the
    /// core (0 for one that starts inside the obstacle). A step stopped there leaves the point
    /// on the face it came to, whose row then holds it; stopped deeper, a point that came in near
    /// an edge can be nearer a side face, and be pushed out there.
    double fraction = 1.0;
    double core_fraction = 1.0;  ///< where it reaches the core
    ContactPair pair;            ///< the point and the obstacle or body
};

/// The first entry (the least `fraction`) of a point that goes on into a core, over every surface
/// node, face sample and sphere's nearest face point
/// (those of `before`; a point between nodes keeps its weights) on the paths from `before`
/// (positions, body centres 3 per body, obstacles) to `after`, each taken in its obstacle's own
/// frame (an obstacle that moves between the two states carries its frame with it). A point that
/// starts inside the core is not followed, nor one that starts nearer its obstacle than
/// `follow_beyond` (m): give the contact margin to follow only the points that have no row.
CoreEntry first_core_entry(const ContactGeometry& before, const MatX3& positions_before, const VecX& centers_before,
                           const ContactGeometry& after, const MatX3& positions_after, const VecX& centers_after,
                           double follow_beyond);

/// The obstacle a rigid body is at centre `center`.
BoxObstacle body_at(const RigidBox& body, const Vec3& center);

}  // namespace bcid::simulation

// Binding of the control points (target vertices) to the PN surface of the FE mesh and the
// sliding constraint rows delta_i = dot(q_i - J_i x, n_s) (method.md, "Binding").
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/point_tree.hpp>
#include <bcid/registration/mesh_features.hpp>

#include <limits>
#include <vector>

namespace bcid::registration {

/// Bilateral: each control point keeps the FE surface through it (the paper's sliding
/// constraint). Unilateral: it only pushes the surface inwards (contact-like), never pulls.
enum class ConstraintMode { Bilateral, Unilateral };

/// The points the FE surface must reach and, per point, the directions of its rows (empty: one
/// row along the PN normal at its binding; see sharp_feature_directions).
struct ControlPoints {
    MatX3 positions;                               ///< (#C x 3) q_i (m)
    std::vector<std::vector<Vec3>> directions;     ///< (#C) unit directions, or empty
    MatX3 normals;                                 ///< (#C x 3) unit target normals, or empty
    /// (#C) the unit normals of the target faces around each point; when given, a point binds
    /// to faces compatible with any of them instead of with its averaged normal
    std::vector<std::vector<Vec3>> normal_cones;
};

/// One constraint row: its control point and direction (unit, pointing out of the FE body).
struct BindingRow {
    Index control_point = 0;
    Vec3 direction = Vec3::Zero();
};

/// The rows of one binding and where each control point bound.
struct Binding {
    constraints::ConstraintSet rows;          ///< g = dot(q_i - q_s, n) >= or = 0, J = -n^T J_i
    std::vector<BindingRow> row_info;         ///< (#rows)
    std::vector<geometry::ClosestPoint> closest;  ///< (#C) q_s on the FE surface
    std::vector<char> active;                 ///< (#C) 1 if the point has rows
};

/// Binds every control point to its closest point q_s on `surface` (whose faces index the FE
/// nodes; update it to the current positions first) and builds rows over `num_dofs` dofs:
/// g = dot(q_i - q_s, n) with J = -n^T J_i (J_i the surface's mapping row), so that lambda > 0
/// pushes the FE surface inwards (-n) and lambda < 0 pulls it out. `compliance` (m/N) makes
/// each row soft: g + c lambda = 0 (the penalty method with stiffness 1 / c). With target
/// normals given, a point binds only to faces whose normal is within acos(min_normal_cosine) of
/// its own (normal-compatible ICP: far from the target, the plain closest point of a point
/// inside the body is often on a wrong-facing side); with no such face it gets no row this
/// time: Binding::active says which points have rows. A point
/// with several directions (a sharp feature) uses them only once it is within sharp_distance
/// (m) of its binding; further away the match is not yet the feature and it takes one row
/// along the binding normal, like a smooth point. With the FE surface's own sharp features, a
/// point on a target corner (three or more directions) binds to the nearest FE corner node, and
/// one on a target edge (two) to the nearest point of the FE sharp edges, feature to feature,
/// when that feature lies within sharp_distance (a corner: twice that).
Binding bind_control_points(const geometry::PnSurface& surface, const ControlPoints& points,
                            Index num_dofs, ConstraintMode mode, double compliance = 0.0,
                            double min_normal_cosine = -1.0,
                            double sharp_distance = std::numeric_limits<double>::infinity(),
                            const MeshFeatures* features = nullptr);

/// The reverse binding, used to approach the target: each FE surface node x_v (`nodes`, with
/// the unit normals of its incident FE faces `node_normals`, #nodes sets) binds to its closest
/// point p on the target surface among faces oriented like one of them, one row g = dot(p - x_v, n_p), J = -n_p^T at the node
/// (exact: x_v is a node). Where p is a sharp feature of the target, the node takes one row per
/// face normal there instead: on an edge between faces whose normals differ by more than
/// acos(sharp_cosine), both; on a vertex, its `vertex_directions` (sharp_feature_directions).
/// Nodes with no compatible face get an empty row; so do nodes beyond the target's data (with
/// `rim`, #target vertices, of a target that has one): their closest point, compatible or of
/// any orientation, lies on an open edge or a rim vertex, or the compatible one is further than
/// the nearest one by more than `beyond` (m): the surface beyond the rim is not observed.
Binding bind_mesh_nodes(const geometry::PnSurface& target, const MatX3& positions,
                        const std::vector<Index>& nodes, const std::vector<std::vector<Vec3>>& node_normals,
                        Index num_dofs,
                        double compliance, double min_normal_cosine,
                        const std::vector<std::vector<Vec3>>& vertex_directions, double sharp_cosine,
                        const std::vector<char>* rim = nullptr, double beyond = 0.0);

/// The reverse binding onto a point cloud: each FE surface node x_v binds to the nearest of its
/// `neighbours` nearest cloud points whose normal is within acos(min_normal_cosine) of one of the
/// node's face normals, one row g = dot(q - x_v, n_q) along that point's normal (its tangent
/// plane); none when the nearest point of all is on the cloud's rim (`rim`, #points), or the
/// compatible one is further than the nearest one by more than `beyond` (m): the node is beyond
/// the data; or when none is compatible.
Binding bind_mesh_nodes_to_points(const geometry::PointTree& tree, const MatX3& points, const MatX3& normals,
                                  const std::vector<char>& rim, const MatX3& positions,
                                  const std::vector<Index>& nodes,
                                  const std::vector<std::vector<Vec3>>& node_normals, Index num_dofs,
                                  double compliance, double min_normal_cosine, double beyond,
                                  Index neighbours = 8);

}  // namespace bcid::registration

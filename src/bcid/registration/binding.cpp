// Closest-point binding and sliding rows.
#include <bcid/registration/binding.hpp>

#include <algorithm>

namespace bcid::registration {

namespace {
// A point on a target corner binds to the nearest FE corner within this many sharp_distance. At
// twice it (half the mean edge, with the registration's sharp_distance of a quarter edge) the
// nearest FE corner is the point's own: any other node lies about an edge away. A reach of one
// sharp_distance missed the FE corner that the approach had left slid along a face by a little
// more than that, and the point then pinned whatever material point lay under it (the paper's
// scenario 1 with its target's vertices moved by 2e-8 m: 18 of 30 registrations off its
// optimum; 3-4 with this reach). Points on target edges keep one sharp_distance: the same reach
// for them bound cloud points and soft organs' creases to the wrong FE creases.
constexpr double kCornerReach = 2.0;

// True when the closest point cp on target lies where the target's data ends: on an open edge
// or on a vertex of the rim.
bool outside_data(const geometry::PnSurface& target, const geometry::ClosestPoint& cp, const std::vector<char>& rim) {
    if (cp.feature == geometry::Feature::Vertex) {
        int a = 0;
        cp.barycentric.maxCoeff(&a);
        return rim[static_cast<size_t>(target.faces()(cp.face, a))] != 0;
    }
    if (cp.feature == geometry::Feature::Edge) {
        int edge = 0;
        cp.barycentric.minCoeff(&edge);
        return target.neighbour(cp.face, edge) < 0;
    }
    return false;
}
}  // namespace

Binding bind_control_points(const geometry::PnSurface& surface, const ControlPoints& points,
                            Index num_dofs, ConstraintMode mode, double compliance,
                            double min_normal_cosine, double sharp_distance,
                            const MeshFeatures* features) {
    Binding out;
    // Normal-compatible closest points: only faces oriented like the point's own surface.
    out.closest = points.normal_cones.empty()
                      ? surface.closest_points(points.positions, points.normals, min_normal_cosine)
                      : surface.closest_points(points.positions, points.normal_cones, min_normal_cosine);
    out.active.assign(static_cast<size_t>(points.positions.rows()), 1);
    constraints::ConstraintSetBuilder builder(num_dofs);
    const auto kind = mode == ConstraintMode::Bilateral ? constraints::ConstraintKind::Bilateral
                                                        : constraints::ConstraintKind::Unilateral;
    std::vector<std::pair<Index, double>> entries;
    // The rows keep one layout for the whole registration: point i always owns the same rows
    // (one, or one per sharp direction), so multipliers carry over from one binding to the next.
    // A row with nothing to hold this time (no compatible face; the extra rows of a sharp point
    // still far from its feature) is empty: zero Jacobian, zero violation, zero force.
    for (Index i = 0; i < points.positions.rows(); ++i) {
        const geometry::ClosestPoint& cp = out.closest[static_cast<size_t>(i)];
        const auto& dirs = points.directions.empty() ? std::vector<Vec3>{} : points.directions[static_cast<size_t>(i)];
        const size_t count = std::max<size_t>(1, dirs.size());
        const Vec3 q = points.positions.row(i);
        if (cp.face < 0) {
            out.active[static_cast<size_t>(i)] = 0;
            for (size_t k = 0; k < count; ++k) {
                builder.add_row({}, 0.0, kind, compliance);
                out.row_info.push_back({i, Vec3::Zero()});
            }
            continue;
        }
        const geometry::MappingRow J = surface.mapping_row(cp);
        const auto add = [&](const Vec3& n) {
            entries.clear();
            const Eigen::Matrix<double, 1, 9> row = -n.transpose() * J.weights;
            for (int a = 0; a < 3; ++a)
                for (int k = 0; k < 3; ++k) entries.emplace_back(3 * J.vertices[static_cast<size_t>(a)] + k, row(3 * a + k));
            builder.add_row(entries, n.dot(q - cp.point), kind, compliance);
            out.row_info.push_back({i, n});
        };
        // Feature to feature: a target corner to an FE corner, a target edge to an FE edge.
        bool bound_to_feature = false;
        if (features && dirs.size() >= 2) {
            const MatX3& x = surface.positions();
            std::vector<std::pair<Index, double>> nodes;  // (node, weight) of the feature point
            if (dirs.size() >= 3 && !features->corners.empty()) {
                const Index c = closest_corner(*features, x, q);
                nodes = {{c, 1.0}};
            } else {
                std::array<Index, 2> e{};
                double t = 0.0;
                // Past the end of an FE crease the target's crease has no FE crease to slide
                // on (it is sharper in the target than the FE surface ever was): bound at the
                // chain's end node its rows could not close the gap along the crease, so it takes
                // the surface's closest point below instead.
                if (closest_on_edges(*features, x, q, e, t)) {
                    const bool past_end = (t == 0.0 && features->is_end(e[0])) || (t == 1.0 && features->is_end(e[1]));
                    if (!past_end) nodes = {{e[0], 1.0 - t}, {e[1], t}};
                }
            }
            Vec3 p = Vec3::Zero();
            for (const auto& [node, w] : nodes) p += w * Vec3(x.row(node));
            if (!nodes.empty() && (q - p).norm() <= (dirs.size() >= 3 ? kCornerReach : 1.0) * sharp_distance) {
                for (const Vec3& n : dirs) {
                    entries.clear();
                    for (const auto& [node, w] : nodes)
                        for (int k = 0; k < 3; ++k) entries.emplace_back(3 * node + k, -w * n[k]);
                    builder.add_row(entries, n.dot(q - p), kind, compliance);
                    out.row_info.push_back({i, n});
                }
                out.closest[static_cast<size_t>(i)].point = p;
                bound_to_feature = true;
            }
        }
        if (bound_to_feature) continue;
        if (dirs.empty() || (q - cp.point).norm() > sharp_distance) {
            add(cp.normal);
            for (size_t k = 1; k < count; ++k) {
                builder.add_row({}, 0.0, kind, compliance);
                out.row_info.push_back({i, Vec3::Zero()});
            }
        } else {
            for (const Vec3& n : dirs) add(n);
        }
    }
    out.rows = builder.build();
    return out;
}

Binding bind_mesh_nodes(const geometry::PnSurface& target, const MatX3& positions,
                        const std::vector<Index>& nodes, const std::vector<std::vector<Vec3>>& node_normals,
                        Index num_dofs,
                        double compliance, double min_normal_cosine,
                        const std::vector<std::vector<Vec3>>& vertex_directions, double sharp_cosine,
                        const std::vector<char>* rim, double beyond) {
    Binding out;
    MatX3 queries(static_cast<Index>(nodes.size()), 3);
    for (size_t k = 0; k < nodes.size(); ++k) queries.row(static_cast<Index>(k)) = positions.row(nodes[k]);
    out.closest = target.closest_points(queries, node_normals, min_normal_cosine);
    out.active.assign(nodes.size(), 1);
    // Where the target has a rim, a node whose closest point of any orientation lies on it is
    // beyond the data (its compatible match, if any, is somewhere else on the surface).
    std::vector<geometry::ClosestPoint> nearest;
    if (rim && std::any_of(rim->begin(), rim->end(), [](char c) { return c != 0; }))
        nearest = target.closest_points(queries);
    constraints::ConstraintSetBuilder builder(num_dofs);
    for (size_t k = 0; k < nodes.size(); ++k) {
        const geometry::ClosestPoint& cp = out.closest[k];
        const Index v = nodes[k];
        if (cp.face >= 0 && !nearest.empty() &&
            (outside_data(target, cp, *rim) || outside_data(target, nearest[k], *rim) ||
             (cp.point - Vec3(queries.row(static_cast<Index>(k)))).norm() >
                 (nearest[k].point - Vec3(queries.row(static_cast<Index>(k)))).norm() + beyond))
            out.closest[k].face = -1;
        if (cp.face < 0) {
            out.active[k] = 0;
            builder.add_row({}, 0.0, constraints::ConstraintKind::Bilateral, compliance);
            out.row_info.push_back({static_cast<Index>(k), Vec3::Zero()});
            continue;
        }
        // The directions of this node's rows: the normal, or the faces' normals at a feature.
        std::vector<Vec3> dirs;
        const MatX3i& faces = target.faces();
        const Vec3 x = positions.row(v);
        if (cp.feature == geometry::Feature::Vertex) {
            int a = 0;
            cp.barycentric.maxCoeff(&a);
            const auto& d = vertex_directions[static_cast<size_t>(faces(cp.face, a))];
            dirs.assign(d.begin(), d.end());
        } else if (cp.feature == geometry::Feature::Edge) {
            int edge = 0;
            cp.barycentric.minCoeff(&edge);
            const int g = target.neighbour(cp.face, edge);
            const auto face_normal = [&](Index f) {
                const Vec3 p0 = target.positions().row(faces(f, 0));
                return Vec3((Vec3(target.positions().row(faces(f, 1))) - p0)
                                .cross(Vec3(target.positions().row(faces(f, 2))) - p0)
                                .normalized());
            };
            if (g >= 0) {
                const Vec3 n1 = face_normal(cp.face), n2 = face_normal(g);
                if (n1.dot(n2) < sharp_cosine) dirs = {n1, n2};
            }
        }
        if (dirs.empty()) dirs.push_back(cp.normal);
        for (const Vec3& n : dirs) {
            builder.add_row({{3 * v, -n.x()}, {3 * v + 1, -n.y()}, {3 * v + 2, -n.z()}},
                            n.dot(cp.point - x),
                            constraints::ConstraintKind::Bilateral, compliance);
            out.row_info.push_back({static_cast<Index>(k), n});
        }
    }
    out.rows = builder.build();
    return out;
}

Binding bind_mesh_nodes_to_points(const geometry::PointTree& tree, const MatX3& points, const MatX3& normals,
                                  const std::vector<char>& rim, const MatX3& positions,
                                  const std::vector<Index>& nodes,
                                  const std::vector<std::vector<Vec3>>& node_normals, Index num_dofs,
                                  double compliance, double min_normal_cosine, double beyond, Index neighbours) {
    Binding out;
    out.closest.resize(nodes.size());
    out.active.assign(nodes.size(), 0);
    constraints::ConstraintSetBuilder builder(num_dofs);
    for (size_t k = 0; k < nodes.size(); ++k) {
        const Index v = nodes[k];
        const Vec3 x = positions.row(v);
        Index match = -1;
        const std::vector<Index> near = tree.nearest(x, neighbours);
        // A node whose nearest point is on the rim is beyond the data.
        for (const Index j : near) {
            if (rim[static_cast<size_t>(near.front())]) break;
            if ((Vec3(points.row(j)) - x).norm() > (Vec3(points.row(near.front())) - x).norm() + beyond) break;
            const Vec3 n = normals.row(j);
            const bool compatible = node_normals[k].empty() ||
                                    std::any_of(node_normals[k].begin(), node_normals[k].end(),
                                                [&](const Vec3& m) { return m.dot(n) >= min_normal_cosine; });
            if (compatible) {
                match = j;
                break;
            }
        }
        if (match < 0 || rim[static_cast<size_t>(match)]) {
            builder.add_row({}, 0.0, constraints::ConstraintKind::Bilateral, compliance);
            out.row_info.push_back({static_cast<Index>(k), Vec3::Zero()});
            continue;
        }
        const Vec3 q = points.row(match), n = normals.row(match);
        geometry::ClosestPoint& cp = out.closest[k];
        cp.face = match;  // the point's index: a cloud has no faces
        cp.point = q;
        cp.normal = n;
        cp.barycentric = Vec3(1.0, 0.0, 0.0);
        cp.feature = geometry::Feature::Vertex;
        cp.signed_distance = n.dot(x - q);
        out.active[k] = 1;
        builder.add_row({{3 * v, -n.x()}, {3 * v + 1, -n.y()}, {3 * v + 2, -n.z()}}, n.dot(q - x),
                        constraints::ConstraintKind::Bilateral, compliance);
        out.row_info.push_back({static_cast<Index>(k), n});
    }
    out.rows = builder.build();
    return out;
}

}  // namespace bcid::registration

// Node-to-obstacle and node-to-rigid-body contact rows.
#include <bcid/simulation/contact_constraints.hpp>

#include <bcid/geometry/closest_point.hpp>
#include <bcid/geometry/point_feature_distance.hpp>
#include <bcid/geometry/winding_number.hpp>

#include <algorithm>
#include <set>

namespace bcid::simulation {

BoxObstacle body_at(const RigidBox& body, const Vec3& center) {
    BoxObstacle box = body.shape;
    box.center = center;
    return box;
}

namespace {

Vec3 point_position(const ContactPair& p, const MatX3& positions) {
    if (p.node >= 0) return positions.row(p.node);
    Vec3 x = Vec3::Zero();
    for (int a = 0; a < 3; ++a) x += p.weights[a] * Vec3(positions.row(p.nodes[static_cast<size_t>(a)]));
    return x;
}

template <typename Visit>
void for_each_pair(const ContactGeometry& g, const MatX3& positions, const VecX& centers, Visit visit) {
    for (const Index node : *g.surface_nodes) {
        const Vec3 x = positions.row(node);
        for (size_t o = 0; o < g.obstacles->size(); ++o)
            visit(ContactPair{node, static_cast<int>(o), -1}, signed_distance((*g.obstacles)[o], x));
        for (size_t b = 0; b < g.bodies->size(); ++b) {
            const Obstacle box = body_at((*g.bodies)[b], centers.segment<3>(3 * static_cast<Index>(b)));
            visit(ContactPair{node, -1, static_cast<int>(b)}, signed_distance(box, x));
        }
    }
    const Index num_samples = g.samples ? static_cast<Index>(g.samples->size()) : 0;
    for (Index k = 0; k < num_samples; ++k) {
        const ContactSample& s = (*g.samples)[static_cast<size_t>(k)];
        ContactPair p{-1 - k, s.obstacle, -1, s.nodes, s.weights};
        visit(p, signed_distance((*g.obstacles)[static_cast<size_t>(s.obstacle)], point_position(p, positions)));
    }
    if (!g.faces || !g.nearest_point_spheres) return;
    // Keys after the samples': faces, then edges (a, b) as a * #V + b.
    const Index num_faces = g.faces->rows(), num_nodes = positions.rows();
    for (const int o : *g.nearest_point_spheres) {
        const Vec3 c = std::get<SphereObstacle>((*g.obstacles)[static_cast<size_t>(o)]).center;
        std::set<std::pair<Index, Index>> edges;
        for (Index f = 0; f < num_faces; ++f) {
            const std::array<Index, 3> v{(*g.faces)(f, 0), (*g.faces)(f, 1), (*g.faces)(f, 2)};
            const geometry::TriangleClosestPoint cp = geometry::closest_point_on_triangle(
                c, positions.row(v[0]), positions.row(v[1]), positions.row(v[2]));
            const int zeros = (cp.barycentric.array() == 0.0).count();
            if (zeros >= 2) continue;  // a vertex: its node's row
            ContactPair p{-1 - num_samples - f, o, -1, v, cp.barycentric};
            if (zeros == 1) {
                int k = 0;
                cp.barycentric.minCoeff(&k);
                const Index a = std::min(v[static_cast<size_t>((k + 1) % 3)], v[static_cast<size_t>((k + 2) % 3)]);
                const Index b = std::max(v[static_cast<size_t>((k + 1) % 3)], v[static_cast<size_t>((k + 2) % 3)]);
                if (!edges.insert({a, b}).second) continue;  // the same point, from the other face
                p.node = -1 - num_samples - num_faces - (a * num_nodes + b);
            }
            visit(p, signed_distance((*g.obstacles)[static_cast<size_t>(o)], cp.point));
        }
    }
}

// The curvature of a sphere's contact row at a point between the nodes: the Hessian of the
// centre's distance to the face's plane (a point inside a face) or to the edge's line (a point on
// an edge), which is the row's own second derivative there (the point slides as the nodes move).
void add_sphere_feature_curvature(constraints::ConstraintSetBuilder& builder, Index row, const ContactPair& pair,
                                  const MatX3& positions, const Vec3& center) {
    std::array<Index, 3> nodes{};
    int count = 0;
    for (int a = 0; a < 3; ++a)
        if (pair.weights[a] != 0.0) nodes[static_cast<size_t>(count++)] = pair.nodes[static_cast<size_t>(a)];
    const auto add = [&](const auto& hessian, int n) {
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b)
                builder.add_curvature(row, 3 * nodes[static_cast<size_t>(a)], -1, hessian.template block<3, 3>(3 * a, 3 * b),
                                      3 * nodes[static_cast<size_t>(b)]);
    };
    if (count == 3)
        add(geometry::point_plane_distance(center, positions.row(nodes[0]), positions.row(nodes[1]), positions.row(nodes[2])).hessian, 3);
    else if (count == 2)
        add(geometry::point_line_distance(center, positions.row(nodes[0]), positions.row(nodes[1])).hessian, 2);
}

}  // namespace

std::vector<ContactSample> face_samples(const MatX3i& faces, int level, int obstacle) {
    std::vector<ContactSample> out;
    if (level <= 1) return out;
    const double k = static_cast<double>(level);
    std::vector<std::pair<Index, Index>> edges;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            const Index u = faces(f, a), v = faces(f, (a + 1) % 3);
            edges.emplace_back(std::min(u, v), std::max(u, v));
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (const auto& [u, v] : edges)
        for (int i = 1; i < level; ++i)
            out.push_back({{u, v, v}, Vec3(1.0 - i / k, i / k, 0.0), obstacle});
    for (Index f = 0; f < faces.rows(); ++f)
        for (int i = 1; i < level; ++i)
            for (int j = 1; i + j < level; ++j)
                out.push_back({{faces(f, 0), faces(f, 1), faces(f, 2)}, Vec3(1.0 - (i + j) / k, i / k, j / k), obstacle});
    return out;
}

std::pair<Vec3, Vec3> tangent_basis(const Vec3& n) {
    int axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    const Vec3 t1 = n.cross(Vec3::Unit(axis)).normalized();
    return {t1, n.cross(t1)};
}

ContactRows contact_constraints(const ContactGeometry& geometry, const MatX3& positions,
                                const VecX& body_centers, double margin, FrictionAnchors* anchors) {
    ContactRows out;
    constraints::ConstraintSetBuilder builder(geometry.num_dofs);
    std::map<std::tuple<Index, int, int>, Vec3> kept;  // the anchors of the pairs still near
    const auto row_entries = [&](const ContactPair& pair, const Vec3& direction) {
        std::vector<std::pair<Index, double>> entries;
        if (pair.node >= 0) {
            for (int a = 0; a < 3; ++a) entries.emplace_back(3 * pair.node + a, direction[a]);
        } else {
            for (int v = 0; v < 3; ++v)
                if (pair.weights[v] != 0.0)
                    for (int a = 0; a < 3; ++a)
                        entries.emplace_back(3 * pair.nodes[static_cast<size_t>(v)] + a, pair.weights[v] * direction[a]);
        }
        if (pair.body >= 0)
            for (int a = 0; a < 3; ++a)
                entries.emplace_back(geometry.body_dof_offset + 3 * pair.body + a, -direction[a]);
        return entries;
    };
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair& pair, const SignedDistance& d) {
        if (d.distance >= margin) return;
        const Index normal_row = builder.add_row(row_entries(pair, d.normal), d.distance,
                                                 constraints::ConstraintKind::Unilateral);
        if (d.hessian.cwiseAbs().maxCoeff() > 0.0 && pair.node >= 0) {
            builder.add_curvature(normal_row, 3 * pair.node,
                                  pair.body >= 0 ? geometry.body_dof_offset + 3 * pair.body : -1, d.hessian);
        } else if (pair.obstacle >= 0 && std::holds_alternative<SphereObstacle>((*geometry.obstacles)[static_cast<size_t>(pair.obstacle)])) {
            add_sphere_feature_curvature(builder, normal_row, pair, positions,
                                         std::get<SphereObstacle>((*geometry.obstacles)[static_cast<size_t>(pair.obstacle)]).center);
        }
        out.pairs.push_back(pair);
        const double mu = pair.body >= 0 ? (*geometry.bodies)[static_cast<size_t>(pair.body)].friction
                          : geometry.obstacle_friction && !geometry.obstacle_friction->empty()
                              ? (*geometry.obstacle_friction)[static_cast<size_t>(pair.obstacle)]
                              : 0.0;
        if (!anchors || !(mu > 0.0)) return;
        const Vec3 x = point_position(pair, positions);
        const Vec3 center = pair.body >= 0 ? Vec3(body_centers.segment<3>(3 * pair.body)) : Vec3::Zero();
        const auto key = std::make_tuple(pair.node, pair.obstacle, pair.body);
        auto found = anchors->points.find(key);
        if (found == anchors->points.end()) {
            if (d.distance > geometry.touch_distance) return;  // near, not touching yet
            found = anchors->points.emplace(key, Vec3(x - d.distance * d.normal - center)).first;
        }
        kept.insert(*found);
        const Vec3 anchor = found->second + center;
        const auto [t1, t2] = tangent_basis(d.normal);
        for (const Vec3& t : {t1, t2}) {
            builder.add_friction_row(row_entries(pair, t), t.dot(x - anchor), normal_row, mu);
            out.pairs.push_back(pair);
        }
    });
    if (anchors) anchors->points = std::move(kept);
    out.rows = builder.build();
    return out;
}

std::vector<std::pair<ContactPair, double>> penetrations(const ContactGeometry& geometry, const MatX3& positions,
                                                         const VecX& body_centers) {
    std::vector<std::pair<ContactPair, double>> out;
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair& pair, const SignedDistance& d) {
        if (d.distance < 0.0) out.emplace_back(pair, -d.distance);
    });
    return out;
}

double max_penetration(const ContactGeometry& geometry, const MatX3& positions,
                       const VecX& body_centers) {
    double worst = 0.0;
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair&, const SignedDistance& d) {
        worst = std::max(worst, -d.distance);
    });
    return worst;
}

namespace {

// The point x in the frame of a box or sphere (its centre at the origin, a box's axes the frame's).
Vec3 in_frame(const Obstacle& obstacle, const Vec3& x) {
    if (const auto* box = std::get_if<BoxObstacle>(&obstacle)) return box->rotation.transpose() * (x - box->center);
    return x - std::get<SphereObstacle>(obstacle).center;
}

// Where the segment a + s d (s in [0, 1], in the obstacle's frame) enters the obstacle shrunk by
// `shrink` (m), or a negative value when it does not or starts inside it.
double entry(const Obstacle& obstacle, const Vec3& a, const Vec3& d, double shrink) {
    if (const auto* sphere = std::get_if<SphereObstacle>(&obstacle)) {
        const double rho = sphere->radius - shrink;
        const double c = a.squaredNorm() - rho * rho, dd = d.squaredNorm(), ad = a.dot(d);
        if (c <= 0.0 || !(dd > 0.0)) return -1.0;
        const double disc = ad * ad - dd * c;
        if (disc < 0.0) return -1.0;
        const double s = (-ad - std::sqrt(disc)) / dd;
        return s >= 0.0 && s <= 1.0 ? s : -1.0;
    }
    const Vec3 h = std::get<BoxObstacle>(obstacle).half_extents.array() - shrink;
    if ((a.cwiseAbs().array() <= h.array()).all()) return -1.0;
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (std::abs(a[k]) > h[k]) return -1.0;
            continue;
        }
        double s0 = (-h[k] - a[k]) / d[k], s1 = (h[k] - a[k]) / d[k];
        if (s0 > s1) std::swap(s0, s1);
        lo = std::max(lo, s0);
        hi = std::min(hi, s1);
        if (lo > hi) return -1.0;
    }
    return lo;
}

// Half the inradius: what the core leaves off the obstacle.
double core_shrink(const Obstacle& obstacle) {
    if (const auto* sphere = std::get_if<SphereObstacle>(&obstacle)) return 0.5 * sphere->radius;
    return 0.5 * std::get<BoxObstacle>(obstacle).half_extents.minCoeff();
}

}  // namespace

CoreEntry first_core_entry(const ContactGeometry& before, const MatX3& positions_before, const VecX& centers_before,
                           const ContactGeometry& after, const MatX3& positions_after, const VecX& centers_after,
                           double follow_beyond) {
    CoreEntry first;
    // d0: the pair's distance at positions_before, as for_each_pair found it.
    const auto follow = [&](const ContactPair& pair, const SignedDistance& d0, const Obstacle& from, const Obstacle& to) {
        if (std::holds_alternative<PlaneObstacle>(from) || d0.distance < follow_beyond) return;
        const Vec3 x0 = point_position(pair, positions_before), x1 = point_position(pair, positions_after);
        const Vec3 a = in_frame(from, x0), d = in_frame(to, x1) - a;
        const double core = entry(from, a, d, core_shrink(from));
        if (core < 0.0) return;
        // Where it reaches the surface on its way in (it may start inside, nearer than the core).
        const double surface = std::max(0.0, std::min(core, entry(from, a, d, 0.0)));
        if (!first.found || surface < first.fraction) first = CoreEntry{true, surface, core, pair};
    };
    for_each_pair(before, positions_before, centers_before, [&](const ContactPair& pair, const SignedDistance& d0) {
        if (pair.body >= 0) {
            const RigidBox& body = (*before.bodies)[static_cast<size_t>(pair.body)];
            follow(pair, d0, body_at(body, centers_before.segment<3>(3 * pair.body)),
                   body_at(body, centers_after.segment<3>(3 * pair.body)));
        } else {
            follow(pair, d0, (*before.obstacles)[static_cast<size_t>(pair.obstacle)],
                   (*after.obstacles)[static_cast<size_t>(pair.obstacle)]);
        }
    });
    return first;
}

std::vector<ObstacleInside> obstacles_inside(const ContactGeometry& geometry, const MatX3i& faces,
                                             const MatX3& positions, const VecX& body_centers) {
    std::vector<ObstacleInside> out;
    for (size_t o = 0; o < geometry.obstacles->size(); ++o) {
        const Obstacle& obstacle = (*geometry.obstacles)[o];
        if (std::holds_alternative<PlaneObstacle>(obstacle)) continue;
        const Vec3 center = std::holds_alternative<SphereObstacle>(obstacle) ? std::get<SphereObstacle>(obstacle).center
                                                                              : std::get<BoxObstacle>(obstacle).center;
        if (geometry::inside_closed_surface(center, positions, faces)) out.push_back({static_cast<int>(o), -1, center});
    }
    for (size_t b = 0; b < geometry.bodies->size(); ++b) {
        const Vec3 center = body_centers.segment<3>(3 * static_cast<Index>(b));
        if (geometry::inside_closed_surface(center, positions, faces)) out.push_back({-1, static_cast<int>(b), center});
    }
    return out;
}

}  // namespace bcid::simulation

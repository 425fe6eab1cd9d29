// Node-to-obstacle and node-to-rigid-body contact rows.
#include <bcid/simulation/contact_constraints.hpp>

#include <algorithm>

namespace bcid::simulation {

BoxObstacle body_at(const RigidBox& body, const Vec3& center) {
    BoxObstacle box = body.shape;
    box.center = center;
    return box;
}

namespace {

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
}

}  // namespace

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
        for (int a = 0; a < 3; ++a) entries.emplace_back(3 * pair.node + a, direction[a]);
        if (pair.body >= 0)
            for (int a = 0; a < 3; ++a)
                entries.emplace_back(geometry.body_dof_offset + 3 * pair.body + a, -direction[a]);
        return entries;
    };
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair& pair, const SignedDistance& d) {
        if (d.distance >= margin) return;
        const Index normal_row = builder.add_row(row_entries(pair, d.normal), d.distance,
                                                 constraints::ConstraintKind::Unilateral);
        if (d.hessian.cwiseAbs().maxCoeff() > 0.0)
            builder.add_curvature(normal_row, 3 * pair.node,
                                  pair.body >= 0 ? geometry.body_dof_offset + 3 * pair.body : -1, d.hessian);
        out.pairs.push_back(pair);
        const double mu = pair.body >= 0 ? (*geometry.bodies)[static_cast<size_t>(pair.body)].friction
                          : geometry.obstacle_friction && !geometry.obstacle_friction->empty()
                              ? (*geometry.obstacle_friction)[static_cast<size_t>(pair.obstacle)]
                              : 0.0;
        if (!anchors || !(mu > 0.0)) return;
        const Vec3 x = positions.row(pair.node);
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

double max_penetration(const ContactGeometry& geometry, const MatX3& positions,
                       const VecX& body_centers) {
    double worst = 0.0;
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair&, const SignedDistance& d) {
        worst = std::max(worst, -d.distance);
    });
    return worst;
}

}  // namespace bcid::simulation

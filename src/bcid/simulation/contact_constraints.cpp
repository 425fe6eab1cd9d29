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

ContactRows contact_constraints(const ContactGeometry& geometry, const MatX3& positions,
                                const VecX& body_centers, double margin) {
    ContactRows out;
    constraints::ConstraintSetBuilder builder(geometry.num_dofs);
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair& pair, const SignedDistance& d) {
        if (d.distance >= margin) return;
        std::vector<std::pair<Index, double>> entries;
        for (int a = 0; a < 3; ++a) entries.emplace_back(3 * pair.node + a, d.normal[a]);
        if (pair.body >= 0)
            for (int a = 0; a < 3; ++a)
                entries.emplace_back(geometry.body_dof_offset + 3 * pair.body + a, -d.normal[a]);
        builder.add_row(entries, d.distance, constraints::ConstraintKind::Unilateral);
        out.pairs.push_back(pair);
    });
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

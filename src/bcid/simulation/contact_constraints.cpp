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

Vec3 sample_position(const ContactSample& s, const MatX3& positions) {
    Vec3 x = Vec3::Zero();
    for (int a = 0; a < 3; ++a) x += s.weights[a] * Vec3(positions.row(s.nodes[static_cast<size_t>(a)]));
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
    if (!g.samples) return;
    for (size_t k = 0; k < g.samples->size(); ++k) {
        const ContactSample& s = (*g.samples)[k];
        visit(ContactPair{-1 - static_cast<Index>(k), s.obstacle, -1},
              signed_distance((*g.obstacles)[static_cast<size_t>(s.obstacle)], sample_position(s, positions)));
    }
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
            const ContactSample& s = (*geometry.samples)[static_cast<size_t>(-1 - pair.node)];
            for (int v = 0; v < 3; ++v)
                for (int a = 0; a < 3; ++a)
                    entries.emplace_back(3 * s.nodes[static_cast<size_t>(v)] + a, s.weights[v] * direction[a]);
        }
        if (pair.body >= 0)
            for (int a = 0; a < 3; ++a)
                entries.emplace_back(geometry.body_dof_offset + 3 * pair.body + a, -direction[a]);
        return entries;
    };
    for_each_pair(geometry, positions, body_centers, [&](const ContactPair& pair, const SignedDistance& phi) {
        SignedDistance d = phi;
        if (geometry.gap_offsets && pair.obstacle >= 0) {
            const auto offset = geometry.gap_offsets->find({pair.node, pair.obstacle});
            if (offset != geometry.gap_offsets->end()) d.distance += offset->second;
        }
        if (d.distance >= margin) return;
        const Index normal_row = builder.add_row(row_entries(pair, d.normal), d.distance,
                                                 constraints::ConstraintKind::Unilateral);
        if (d.hessian.cwiseAbs().maxCoeff() > 0.0 && pair.node >= 0) {
            builder.add_curvature(normal_row, 3 * pair.node,
                                  pair.body >= 0 ? geometry.body_dof_offset + 3 * pair.body : -1, d.hessian);
        } else if (d.hessian.cwiseAbs().maxCoeff() > 0.0) {
            const ContactSample& s = (*geometry.samples)[static_cast<size_t>(-1 - pair.node)];
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    if (s.weights[a] * s.weights[b] != 0.0)
                        builder.add_curvature(normal_row, 3 * s.nodes[static_cast<size_t>(a)], -1,
                                              s.weights[a] * s.weights[b] * d.hessian, 3 * s.nodes[static_cast<size_t>(b)]);
        }
        out.pairs.push_back(pair);
        const double mu = pair.body >= 0 ? (*geometry.bodies)[static_cast<size_t>(pair.body)].friction
                          : geometry.obstacle_friction && !geometry.obstacle_friction->empty()
                              ? (*geometry.obstacle_friction)[static_cast<size_t>(pair.obstacle)]
                              : 0.0;
        if (!anchors || !(mu > 0.0)) return;
        const Vec3 x = pair.node >= 0 ? Vec3(positions.row(pair.node))
                                      : sample_position((*geometry.samples)[static_cast<size_t>(-1 - pair.node)], positions);
        const Vec3 center = pair.body >= 0 ? Vec3(body_centers.segment<3>(3 * pair.body)) : Vec3::Zero();
        const auto key = std::make_tuple(pair.node, pair.obstacle, pair.body);
        auto found = anchors->points.find(key);
        if (found == anchors->points.end()) {
            if (d.distance > geometry.touch_distance) return;  // near, not touching yet
            found = anchors->points.emplace(key, Vec3(x - phi.distance * d.normal - center)).first;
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

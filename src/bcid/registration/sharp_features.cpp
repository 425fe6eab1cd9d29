// Clustering of incident face normals per vertex.
#include <bcid/registration/sharp_features.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace bcid::registration {

SharpRule parse_sharp_rule(const std::string& text) {
    if (text == "vertex_normal") return SharpRule::VertexNormal;
    if (text == "face_normals") return SharpRule::FaceNormals;
    if (text == "hold") return SharpRule::Hold;
    fail("unknown sharp-feature rule '{}' (expected vertex_normal, face_normals or hold)", text);
}

std::string to_string(SharpRule rule) {
    switch (rule) {
        case SharpRule::VertexNormal: return "vertex_normal";
        case SharpRule::FaceNormals: return "face_normals";
        case SharpRule::Hold: return "hold";
    }
    return "face_normals";
}

std::vector<std::vector<Vec3>> sharp_feature_directions(const mesh::SurfaceMesh& target,
                                                        const SharpFeatureOptions& options) {
    const Index nv = target.num_vertices();
    std::vector<std::vector<Vec3>> out(static_cast<size_t>(nv));
    if (options.rule == SharpRule::VertexNormal) return out;
    // Area-weighted face normals (the cross product, |.| = 2 area).
    const Index nf = target.num_faces();
    std::vector<Vec3> normal(static_cast<size_t>(nf));
    std::vector<std::vector<Index>> incident(static_cast<size_t>(nv));
    std::map<std::pair<Index, Index>, std::vector<Index>> edge_faces;
    for (Index f = 0; f < nf; ++f) {
        const Vec3 p0 = target.positions.row(target.faces(f, 0));
        normal[static_cast<size_t>(f)] = (Vec3(target.positions.row(target.faces(f, 1))) - p0)
                                             .cross(Vec3(target.positions.row(target.faces(f, 2))) - p0);
        for (int a = 0; a < 3; ++a) {
            incident[static_cast<size_t>(target.faces(f, a))].push_back(f);
            Index u = target.faces(f, a), w = target.faces(f, (a + 1) % 3);
            if (u > w) std::swap(u, w);
            edge_faces[{u, w}].push_back(f);
        }
    }
    const double cos_limit = std::cos(options.angle_deg * std::numbers::pi / 180.0);
    const auto smooth_edge = [&](const std::vector<Index>& fs) {
        return fs.size() == 2 && normal[static_cast<size_t>(fs[0])].normalized().dot(
                                     normal[static_cast<size_t>(fs[1])].normalized()) >= cos_limit;
    };
    for (Index v = 0; v < nv; ++v) {
        // The faces around v, joined across their smooth edges at v: each group is a sector
        // between sharp edges.
        const std::vector<Index>& fan = incident[static_cast<size_t>(v)];
        std::vector<size_t> group(fan.size());
        for (size_t i = 0; i < fan.size(); ++i) group[i] = i;
        const auto root = [&](size_t i) {
            while (group[i] != i) i = group[i] = group[group[i]];
            return i;
        };
        for (size_t i = 0; i < fan.size(); ++i)
            for (int a = 0; a < 3; ++a) {
                const Index w = target.faces(fan[i], a);
                if (w == v) continue;
                const auto& fs = edge_faces[{std::min(v, w), std::max(v, w)}];
                if (!smooth_edge(fs)) continue;
                for (const Index g : fs) {
                    const auto it = std::find(fan.begin(), fan.end(), g);
                    if (it != fan.end()) group[root(i)] = root(static_cast<size_t>(it - fan.begin()));
                }
            }
        std::map<size_t, Vec3> sectors;
        for (size_t i = 0; i < fan.size(); ++i) {
            auto [it, fresh] = sectors.try_emplace(root(i), Vec3::Zero());
            it->second += normal[static_cast<size_t>(fan[i])];
        }
        // One sharp edge ending at v leaves one sector: v is smooth.
        if (sectors.size() < 2) continue;
        auto& dirs = out[static_cast<size_t>(v)];
        if (options.rule == SharpRule::Hold || sectors.size() > 3) {
            dirs = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
        } else {
            for (const auto& [r, n] : sectors) dirs.push_back(n.normalized());
        }
    }
    return out;
}

}  // namespace bcid::registration

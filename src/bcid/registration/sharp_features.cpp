// Clustering of incident face normals per vertex.
#include <bcid/registration/sharp_features.hpp>

#include <bcid/core/error.hpp>

#include <cmath>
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
    std::vector<std::vector<Vec3>> incident(static_cast<size_t>(nv));
    for (Index f = 0; f < target.num_faces(); ++f) {
        const Vec3 p0 = target.positions.row(target.faces(f, 0));
        const Vec3 n = (Vec3(target.positions.row(target.faces(f, 1))) - p0)
                           .cross(Vec3(target.positions.row(target.faces(f, 2))) - p0);
        for (int a = 0; a < 3; ++a) incident[static_cast<size_t>(target.faces(f, a))].push_back(n);
    }
    const double cos_limit = std::cos(options.angle_deg * std::numbers::pi / 180.0);
    for (Index v = 0; v < nv; ++v) {
        std::vector<Vec3> clusters;  // area-weighted sums
        for (const Vec3& n : incident[static_cast<size_t>(v)]) {
            bool joined = false;
            for (Vec3& c : clusters)
                if (c.normalized().dot(n.normalized()) >= cos_limit) {
                    c += n;
                    joined = true;
                    break;
                }
            if (!joined) clusters.push_back(n);
        }
        if (clusters.size() < 2) continue;
        auto& dirs = out[static_cast<size_t>(v)];
        if (options.rule == SharpRule::Hold || clusters.size() > 3) {
            dirs = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
        } else {
            for (const Vec3& c : clusters) dirs.push_back(c.normalized());
        }
    }
    return out;
}

}  // namespace bcid::registration

// Sharp-feature directions of a target: the normals of the sectors between its sharp edges.
#include <bcid/registration/sharp_features.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>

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
    // Area-weighted face normals (the cross product, |.| = 2 area), summed per sector.
    const Index nf = target.num_faces();
    std::vector<Vec3> normal(static_cast<size_t>(nf)), unit(static_cast<size_t>(nf));
    for (Index f = 0; f < nf; ++f) {
        const Vec3 p0 = target.positions.row(target.faces(f, 0));
        normal[static_cast<size_t>(f)] = (Vec3(target.positions.row(target.faces(f, 1))) - p0)
                                             .cross(Vec3(target.positions.row(target.faces(f, 2))) - p0);
        unit[static_cast<size_t>(f)] = normal[static_cast<size_t>(f)].normalized();
    }
    const geometry::CornerSectors sectors = geometry::corner_sectors(
        target.faces, nv, unit, std::cos(options.angle_deg * std::numbers::pi / 180.0));
    std::vector<std::vector<Vec3>> sums(static_cast<size_t>(nv));
    for (Index v = 0; v < nv; ++v) sums[static_cast<size_t>(v)].assign(static_cast<size_t>(sectors.count[static_cast<size_t>(v)]), Vec3::Zero());
    for (Index f = 0; f < nf; ++f)
        for (int a = 0; a < 3; ++a)
            sums[static_cast<size_t>(target.faces(f, a))][static_cast<size_t>(sectors.sector[static_cast<size_t>(f)][static_cast<size_t>(a)])] +=
                normal[static_cast<size_t>(f)];
    const double sharp_cosine = std::cos(options.angle_deg * std::numbers::pi / 180.0);
    std::map<std::pair<Index, Index>, int> edge_uses;
    for (Index f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) ++edge_uses[std::minmax(target.faces(f, k), target.faces(f, (k + 1) % 3))];
    std::vector<char> on_open_edge(static_cast<size_t>(nv), 0);
    for (const auto& [edge, uses] : edge_uses)
        if (uses == 1) on_open_edge[static_cast<size_t>(edge.first)] = on_open_edge[static_cast<size_t>(edge.second)] = 1;
    for (Index v = 0; v < nv; ++v) {
        // An open edge (a hole, the rim of a partial view) splits a fan too, into sectors that
        // can face the same way: there, those within the sharp angle of each other are one
        // direction (a closed fan's sectors are split by creases only and stay as they are).
        std::vector<Vec3> sector_normals;
        for (const Vec3& n : sums[static_cast<size_t>(v)]) {
            if (!on_open_edge[static_cast<size_t>(v)]) {
                sector_normals.push_back(n);
                continue;
            }
            auto same = std::find_if(sector_normals.begin(), sector_normals.end(),
                                     [&](const Vec3& m) { return m.normalized().dot(n.normalized()) >= sharp_cosine; });
            if (same != sector_normals.end()) *same += n;
            else sector_normals.push_back(n);
        }
        // One sharp edge ending at v leaves one sector: v is smooth.
        if (sector_normals.size() < 2) continue;
        auto& dirs = out[static_cast<size_t>(v)];
        if (options.rule == SharpRule::Hold || sector_normals.size() > 3) {
            dirs = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
        } else {
            for (const Vec3& n : sector_normals) dirs.push_back(n.normalized());
        }
    }
    return out;
}

}  // namespace bcid::registration

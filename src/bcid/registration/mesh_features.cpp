// Sharp edges by dihedral angle; brute-force nearest feature queries (features are few).
#include <bcid/registration/mesh_features.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace bcid::registration {

MeshFeatures mesh_features(const MatX3& positions, const MatX3i& faces, double angle_deg) {
    MeshFeatures out;
    std::map<std::pair<Index, Index>, std::vector<Index>> edge_faces;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            Index a = faces(f, k), b = faces(f, (k + 1) % 3);
            if (a > b) std::swap(a, b);
            edge_faces[{a, b}].push_back(f);
        }
    const auto normal = [&](Index f) {
        const Vec3 p0 = positions.row(faces(f, 0));
        return Vec3((Vec3(positions.row(faces(f, 1))) - p0).cross(Vec3(positions.row(faces(f, 2))) - p0).normalized());
    };
    const double cos_limit = std::cos(angle_deg * std::numbers::pi / 180.0);
    std::map<Index, int> degree;
    for (const auto& [edge, fs] : edge_faces) {
        if (fs.size() != 2 || normal(fs[0]).dot(normal(fs[1])) >= cos_limit) continue;
        out.edges.push_back({edge.first, edge.second});
        ++degree[edge.first];
        ++degree[edge.second];
    }
    for (const auto& [node, d] : degree) {
        if (d >= 3) out.corners.push_back(node);
        if (d == 1) out.ends.push_back(node);
    }
    return out;
}

bool MeshFeatures::is_end(Index node) const { return std::binary_search(ends.begin(), ends.end(), node); }

bool closest_on_edges(const MeshFeatures& features, const MatX3& positions, const Vec3& q,
                      std::array<Index, 2>& edge, double& t) {
    Index best_k = -1;
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < features.edges.size(); ++k) {
        const auto& e = features.edges[k];
        const Vec3 a = positions.row(e[0]), b = positions.row(e[1]);
        const Vec3 d = b - a;
        const double s = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        const double dist = (a + s * d - q).squaredNorm();
        if (dist < best) {
            best = dist;
            best_k = static_cast<Index>(k);
            t = s;
        }
    }
    if (best_k < 0) return false;
    edge = features.edges[static_cast<size_t>(best_k)];
    return true;
}

Index closest_corner(const MeshFeatures& features, const MatX3& positions, const Vec3& q) {
    Index best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (const Index c : features.corners) {
        const double d = (Vec3(positions.row(c)) - q).squaredNorm();
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

}  // namespace bcid::registration

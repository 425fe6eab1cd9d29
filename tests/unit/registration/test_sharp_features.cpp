#include <bcid/registration/sharp_features.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

namespace bcid::registration {
namespace {

mesh::SurfaceMesh box_surface() {
    const mesh::TetMesh m = mesh::make_beam({4, 4, 4}, Vec3(1, 1, 1));
    return mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
}

TEST(SharpFeatures, BoxEdgesTakeTwoDirectionsCornersThreeFacesNone) {
    const mesh::SurfaceMesh s = box_surface();
    const auto dirs = sharp_feature_directions(s, {});
    int corners = 0, edges = 0, faces = 0;
    for (Index v = 0; v < s.num_vertices(); ++v) {
        const Vec3 x = s.positions.row(v);
        int on = 0;
        for (int a = 0; a < 3; ++a) on += (x[a] < 1e-12 || x[a] > 1 - 1e-12);
        const size_t n = dirs[static_cast<size_t>(v)].size();
        if (on == 3) { EXPECT_EQ(n, 3u); ++corners; }
        if (on == 2) { EXPECT_EQ(n, 2u); ++edges; }
        if (on == 1) { EXPECT_EQ(n, 0u); ++faces; }
        for (const Vec3& d : dirs[static_cast<size_t>(v)]) EXPECT_NEAR(d.cwiseAbs().maxCoeff(), 1.0, 1e-12);
    }
    EXPECT_EQ(corners, 8);
    EXPECT_EQ(edges, 12 * 2);
    EXPECT_EQ(faces, 6 * 4);
}

TEST(SharpFeatures, RulesAndThreshold) {
    const mesh::SurfaceMesh s = box_surface();
    for (const auto& d : sharp_feature_directions(s, {SharpRule::VertexNormal, 45.0})) EXPECT_TRUE(d.empty());
    for (const auto& d : sharp_feature_directions(s, {SharpRule::Hold, 45.0}))
        EXPECT_TRUE(d.empty() || d.size() == 3u);
    // A 90-degree edge is not sharp for a 100-degree threshold.
    for (const auto& d : sharp_feature_directions(s, {SharpRule::FaceNormals, 100.0})) EXPECT_TRUE(d.empty());
    EXPECT_EQ(parse_sharp_rule("hold"), SharpRule::Hold);
    EXPECT_THROW(parse_sharp_rule("sharp"), Error);
}

}  // namespace
}  // namespace bcid::registration

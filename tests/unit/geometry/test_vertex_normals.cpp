#include <bcid/geometry/vertex_normals.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include "support/surface_meshes.hpp"

namespace bcid::geometry {
namespace {

constexpr double kTol = 1e-14;

// The corner of a unit cube at the origin, seen from outside: three faces, the x = 0 and y = 0
// faces as one triangle each and the z = 0 face split into `z_split` triangles.
struct CubeCorner {
    MatX3 positions;
    MatX3i faces;
    explicit CubeCorner(int z_split) {
        // 0: corner; 1, 2, 3: the axis points; 4..: points on the z = 0 face's far edge.
        positions.resize(4 + z_split - 1, 3);
        positions.row(0) << 0, 0, 0;
        positions.row(1) << 1, 0, 0;
        positions.row(2) << 0, 1, 0;
        positions.row(3) << 0, 0, 2;  // the x and y faces twice the z face's area
        faces.resize(2 + z_split, 3);
        faces.row(0) << 0, 3, 2;  // x = 0 face, normal -x
        faces.row(1) << 0, 1, 3;  // y = 0 face, normal -y
        // z = 0 face, normal -z: a fan from the corner across the segment (0, 1) -> (1, 0).
        int previous = 2;
        for (int k = 1; k < z_split; ++k) {
            const double s = double(k) / z_split;
            positions.row(3 + k) << s, 1 - s, 0;
            faces.row(1 + k) << 0, previous, 3 + k;
            previous = 3 + k;
        }
        faces.row(1 + z_split) << 0, previous, 1;
    }
};

TEST(VertexNormals, AngleWeightingIgnoresTheTriangulation) {
    // Each of the three faces has a right angle at the corner, however large it is and however
    // the z face is split: the angle-weighted normal is -(1, 1, 1)/sqrt 3 (an area- or
    // count-weighted one is not).
    for (const int split : {1, 2, 5}) {
        const CubeCorner c(split);
        const MatX3 n = vertex_normals(c.positions, c.faces);
        EXPECT_LT((n.row(0).transpose() - Vec3(-1, -1, -1) / std::sqrt(3.0)).norm(), kTol)
            << "z face split into " << split;
    }
}

TEST(VertexNormals, SphereNormalsAreNearlyRadialAndUnit) {
    const auto s = test::icosphere(2);
    const MatX3 n = vertex_normals(s.positions, s.faces);
    for (Index v = 0; v < n.rows(); ++v) {
        EXPECT_NEAR(n.row(v).norm(), 1.0, kTol);
        EXPECT_GT(n.row(v).dot(s.positions.row(v).normalized()), 0.999);
    }
    // Icosahedron vertices are symmetric: exactly radial.
    for (Index v = 0; v < 12; ++v)
        EXPECT_LT((n.row(v) - s.positions.row(v).normalized()).norm(), kTol);
}

TEST(VertexNormals, UnusedVerticesGetZeroRows) {
    const CubeCorner c(1);
    MatX3 positions(c.positions.rows() + 1, 3);
    positions << c.positions, 5, 5, 5;
    const MatX3 n = vertex_normals(positions, c.faces);
    EXPECT_EQ(n.row(n.rows() - 1).norm(), 0.0);
}

TEST(VertexNormals, FaceNormalFollowsOrientation) {
    EXPECT_LT((face_normal(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 3, 0)) - Vec3::UnitZ()).norm(),
              kTol);
    EXPECT_LT((face_normal(Vec3(0, 0, 0), Vec3(0, 3, 0), Vec3(2, 0, 0)) + Vec3::UnitZ()).norm(),
              kTol);
}

TEST(VertexNormals, DegenerateOrCancellingInputIsAnError) {
    CubeCorner c(1);
    c.positions.row(3) << 0, 0, 0;  // faces 0 and 1 collapse
    EXPECT_THROW(vertex_normals(c.positions, c.faces), Error);
    // Two copies of a triangle with opposite orientation: the normals cancel at every vertex.
    MatX3 p(3, 3);
    p << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    MatX3i f(2, 3);
    f << 0, 1, 2, 0, 2, 1;
    EXPECT_THROW(vertex_normals(p, f), Error);
}

}  // namespace
}  // namespace bcid::geometry

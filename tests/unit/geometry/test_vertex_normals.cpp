#include <bcid/geometry/vertex_normals.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include "support/surface_meshes.hpp"

namespace bcid::geometry {
namespace vertex_normals_test {
namespace {

constexpr double kTol = 1e-14;
constexpr double kCos45 = 0.70710678118654752;  // creases at 45 degrees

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

// A box: a corner has three sectors, a vertex on an edge two, one inside a face one; corners
// of the same face that meet across no crease share a sector.
TEST(CornerSectors, BoxCornersEdgesAndFaces) {
    const mesh::TetMesh beam = mesh::make_beam({3, 3, 4}, Vec3(1.0, 1.0, 1.5));
    const mesh::SurfaceMesh box = mesh::extract_boundary(beam.tets, beam.num_nodes()).compact(beam.rest_positions);
    const CornerSectors s = corner_sectors(box.faces, box.num_vertices(), face_normals(box.positions, box.faces), kCos45);
    for (Index v = 0; v < box.num_vertices(); ++v) {
        const Vec3 p = box.positions.row(v);
        int on_sides = 0;  // how many of the box's side planes the vertex lies on
        for (int a = 0; a < 3; ++a) on_sides += std::abs(p[a]) < kTol || std::abs(p[a] - (a == 2 ? 1.5 : 1.0)) < kTol;
        EXPECT_EQ(s.count[static_cast<size_t>(v)], on_sides) << "vertex " << v;
    }
    const std::vector<Vec3> n = face_normals(box.positions, box.faces);
    for (Index f = 0; f < box.num_faces(); ++f)
        for (Index g = 0; g < box.num_faces(); ++g)
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    if (box.faces(f, a) == box.faces(g, b)) {
                        const bool same_side = n[static_cast<size_t>(f)].dot(n[static_cast<size_t>(g)]) > 1.0 - kTol;
                        EXPECT_EQ(s.sector[static_cast<size_t>(f)][static_cast<size_t>(a)] ==
                                      s.sector[static_cast<size_t>(g)][static_cast<size_t>(b)],
                                  same_side);
                    }
}

// A smooth sphere has one sector everywhere at 45 degrees; at a limit below its dihedral angles
// every edge is a crease and each face is a sector of its own.
TEST(CornerSectors, SmoothSurfaceHasOneSectorUnlessTheLimitIsBelowItsAngles) {
    const mesh::SurfaceMesh sphere = test::icosphere(2);
    const std::vector<Vec3> n = face_normals(sphere.positions, sphere.faces);
    const CornerSectors smooth = corner_sectors(sphere.faces, sphere.num_vertices(), n, kCos45);
    for (const int c : smooth.count) EXPECT_EQ(c, 1);
    const CornerSectors all_creases = corner_sectors(sphere.faces, sphere.num_vertices(), n, 1.0);
    std::vector<int> incident(static_cast<size_t>(sphere.num_vertices()), 0);
    for (Index f = 0; f < sphere.num_faces(); ++f)
        for (int a = 0; a < 3; ++a) ++incident[static_cast<size_t>(sphere.faces(f, a))];
    EXPECT_EQ(all_creases.count, incident);
}

}  // namespace
}  // namespace vertex_normals_test
}  // namespace bcid::geometry

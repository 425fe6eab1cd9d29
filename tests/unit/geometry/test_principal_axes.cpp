#include <bcid/geometry/principal_axes.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "support/tiny_meshes.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

namespace bcid::geometry {
namespace principal_axes_test {
namespace {

constexpr double kTolerance = 1e-12;

mesh::SurfaceMesh box_surface(const std::array<int, 3>& nodes, const Vec3& size) {
    const mesh::TetMesh m = mesh::make_beam(nodes, size);
    return mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
}

// A box's surface: axes along its edges, longest first, centroid at its centre, and the moments
// of the area (not of the vertices): the same for a coarse and a fine triangulation.
TEST(PrincipalAxes, OfABoxSurfaceWhateverItsTriangulation) {
    const Vec3 size(0.02, 0.01, 0.06);
    const PrincipalAxes coarse =
        principal_axes(box_surface({2, 2, 2}, size).positions, box_surface({2, 2, 2}, size).faces);
    const mesh::SurfaceMesh fine_surface = box_surface({5, 3, 12}, size);
    const PrincipalAxes fine = principal_axes(fine_surface.positions, fine_surface.faces);
    for (const PrincipalAxes& p : {coarse, fine}) {
        EXPECT_LT((p.centroid - 0.5 * size).norm(), kTolerance);
        EXPECT_NEAR(std::abs(p.axes(2, 0)), 1.0, kTolerance);  // longest along z
        EXPECT_NEAR(std::abs(p.axes(0, 1)), 1.0, kTolerance);  // then x
        EXPECT_NEAR(p.axes.determinant(), 1.0, kTolerance);
        EXPECT_GT(p.moments[0], p.moments[1]);
        EXPECT_GT(p.moments[1], p.moments[2]);
    }
    EXPECT_LT((coarse.moments - fine.moments).norm(), kTolerance);
    // The vertices alone weigh the fine grid's dense faces more.
    EXPECT_GT((principal_axes(fine_surface.positions).moments - fine.moments).norm(), 1e-6);
}

// Points: the covariance's eigenvectors, rotated with the points.
TEST(PrincipalAxes, OfPointsFollowARotation) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    MatX3 p(500, 3);
    for (Index i = 0; i < p.rows(); ++i) p.row(i) << 3.0 * n(rng), 2.0 * n(rng), 0.5 * n(rng);
    const Mat3 r = test::random_rotation(rng);
    const PrincipalAxes a = principal_axes(p);
    const PrincipalAxes b = principal_axes(MatX3(p * r.transpose()));
    EXPECT_LT((b.moments - a.moments).norm(), 1e-10);
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(std::abs((r * a.axes.col(k)).dot(b.axes.col(k))), 1.0, 1e-10);
    EXPECT_LT((b.centroid - r * a.centroid).norm(), 1e-10);
    EXPECT_NEAR(b.axes.determinant(), 1.0, kTolerance);
}

TEST(PrincipalAxes, RejectsEmptyInput) {
    EXPECT_THROW(principal_axes(MatX3(0, 3)), Error);
    EXPECT_THROW(principal_axes(MatX3::Zero(3, 3), MatX3i(MatX3i::Zero(0, 3))), Error);
}

}  // namespace
}  // namespace principal_axes_test
}  // namespace bcid::geometry

// Tests of surface_distance: zero for one surface, a scaled cube by hand, the directions.
#include <bcid/metrics/surface_distance.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "support/tiny_meshes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace surface_distance_test {
namespace {

constexpr double kTolerance = 1e-12;  // m

mesh::SurfaceMesh cube_surface(double side) {
    const mesh::TetMesh m = test::cube_five_tets(side);
    return mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
}

TEST(SurfaceDistance, SameSurfaceIsZero) {
    const mesh::SurfaceMesh s = cube_surface(0.01);
    const SurfaceDistance d = surface_distance(s, s);
    EXPECT_NEAR(d.mean, 0.0, kTolerance);
    EXPECT_NEAR(d.hausdorff, 0.0, kTolerance);
}

TEST(SurfaceDistance, CubeScaledAboutItsCentre) {
    // Cube [0, 1] and cube [-0.05, 1.05] (x 1.1 about the centre), both with corners only:
    // inner corners are 0.05 from the outer faces, outer corners sqrt(3) 0.05 from the inner
    // cube's corners.
    const mesh::SurfaceMesh inner = cube_surface(1.0);
    mesh::SurfaceMesh outer = inner;
    outer.positions = (1.1 * (inner.positions.array() - 0.5) + 0.5).matrix();
    const SurfaceDistance d = surface_distance(inner, outer);
    EXPECT_EQ(d.truth_to_registered.distance.size(), 8);
    EXPECT_NEAR(d.truth_to_registered.mean, 0.05, kTolerance);
    EXPECT_NEAR(d.truth_to_registered.max, 0.05, kTolerance);
    EXPECT_NEAR(d.registered_to_truth.mean, std::sqrt(3.0) * 0.05, kTolerance);
    EXPECT_NEAR(d.registered_to_truth.max, std::sqrt(3.0) * 0.05, kTolerance);
    EXPECT_NEAR(d.mean, 0.5 * (1.0 + std::sqrt(3.0)) * 0.05, kTolerance);
    EXPECT_NEAR(d.hausdorff, std::sqrt(3.0) * 0.05, kTolerance);
}

TEST(SurfaceDistance, TranslationAlongAnAxis) {
    // Cube of 10 mm shifted by 2 mm along x: the four corners on the trailing face are 2 mm
    // from the shifted cube, the four on the leading face lie on its side faces (distance 0);
    // the same holds the other way round.
    const mesh::SurfaceMesh a = cube_surface(0.01);
    mesh::SurfaceMesh b = a;
    b.positions.col(0).array() += 0.002;
    const SurfaceDistance d = surface_distance(a, b);
    EXPECT_NEAR(d.hausdorff, 0.002, kTolerance);
    EXPECT_NEAR(d.truth_to_registered.mean, 0.001, kTolerance);
    EXPECT_NEAR(d.registered_to_truth.mean, 0.001, kTolerance);
    EXPECT_NEAR(d.mean, 0.001, kTolerance);
}

TEST(SurfaceDistance, EmptySurfaceThrows) {
    mesh::SurfaceMesh empty;
    empty.positions.resize(0, 3);
    empty.faces.resize(0, 3);
    EXPECT_THROW(surface_distance(cube_surface(1.0), empty), Error);
}

}  // namespace
}  // namespace surface_distance_test
}  // namespace bcid::metrics

// Solid angles of triangles and winding numbers of closed surfaces: inside, outside, orientation.
#include <bcid/geometry/winding_number.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "support/surface_meshes.hpp"

namespace bcid::geometry {
namespace winding_number_test {
namespace {

constexpr double kTol = 1e-12;
constexpr double kPi = std::numbers::pi;

TEST(WindingNumber, ATriangleOfAnOctantSubtendsAnEighthOfTheSphere) {
    const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
    // Normal (y - x) x (z - x) = (1, 1, 1): the origin lies behind it.
    EXPECT_NEAR(solid_angle(Vec3::Zero(), x, y, z), 4.0 * kPi / 8.0, kTol);
    EXPECT_NEAR(solid_angle(Vec3::Zero(), x, z, y), -4.0 * kPi / 8.0, kTol);
    // In its plane, and at a vertex: no solid angle and no NaN.
    EXPECT_NEAR(solid_angle(Vec3(2, -1, 0), x, y, 2 * x), 0.0, kTol);
    EXPECT_EQ(solid_angle(x, x, y, z), 0.0);
    // Just behind its centre it fills a hemisphere.
    const Vec3 c = (x + y + z) / 3.0, n = Vec3::Ones().normalized();
    EXPECT_NEAR(solid_angle(c - 1e-9 * n, x, y, z), 2.0 * kPi, 1e-6);
}

TEST(WindingNumber, OneInsideAClosedSurfaceAndZeroOutside) {
    const mesh::SurfaceMesh ball = test::icosphere(2, 1.0);
    const double inner = 0.9;  // below every facet of the icosphere (they are 0.98 from its centre)
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    int inside = 0, outside = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const Vec3 q(u(rng), u(rng), u(rng));
        if (q.norm() > inner && q.norm() < 1.0) continue;  // between the facets and the sphere
        const double w = winding_number(q, ball.positions, ball.faces);
        if (q.norm() <= inner) {
            EXPECT_NEAR(w, 1.0, kTol) << q.transpose();
            EXPECT_TRUE(inside_closed_surface(q, ball.positions, ball.faces));
            ++inside;
        } else {
            EXPECT_NEAR(w, 0.0, kTol) << q.transpose();
            EXPECT_FALSE(inside_closed_surface(q, ball.positions, ball.faces));
            ++outside;
        }
    }
    EXPECT_GT(inside, 5);
    EXPECT_GT(outside, 50);
}

TEST(WindingNumber, TheBoundaryOfATetMeshEnclosesItsInterior) {
    // A box of 4 x 3 x 5 nodes and its boundary faces, outward, as the simulation takes them.
    const mesh::TetMesh beam = mesh::make_beam({4, 3, 5}, Vec3(0.03, 0.02, 0.04));
    const mesh::BoundarySurface boundary = mesh::extract_boundary(beam.tets, beam.num_nodes());
    EXPECT_NEAR(winding_number(Vec3(0.01, 0.01, 0.02), beam.rest_positions, boundary.faces), 1.0, kTol);
    EXPECT_NEAR(winding_number(Vec3(0.01, 0.03, 0.02), beam.rest_positions, boundary.faces), 0.0, kTol);
    // Flipping every face turns inside into -1.
    MatX3i flipped = boundary.faces;
    flipped.col(1).swap(flipped.col(2));
    EXPECT_NEAR(winding_number(Vec3(0.01, 0.01, 0.02), beam.rest_positions, flipped), -1.0, kTol);
    EXPECT_FALSE(inside_closed_surface(Vec3(0.01, 0.01, 0.02), beam.rest_positions, flipped));
}

}  // namespace
}  // namespace winding_number_test
}  // namespace bcid::geometry

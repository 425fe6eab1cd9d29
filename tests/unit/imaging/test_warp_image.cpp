// Tests of warp_image: the identity, a rigid translation, oblique grids, labels, errors.
#include <bcid/core/error.hpp>
#include <bcid/imaging/warp_image.hpp>

#include "imaging_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::imaging::test {
namespace {

// Affine in world coordinates: trilinear interpolation reproduces it exactly.
float affine(const Vec3& x) { return static_cast<float>(100 + 2e3 * x.x() - 3e3 * x.y() + 1e3 * x.z()); }

Image3 axis_aligned() {
    return image_of({40, 40, 40}, Vec3::Zero(), Vec3::Constant(0.001), Mat3::Identity(), affine);
}

TEST(WarpImage, IdentityReproducesTheImage) {
    const Image3 image = axis_aligned();
    const mesh::TetMesh ball = ball_mesh(3, 0.012, grid_centre(image));
    WarpReport report;
    const Image3 out = warp_image(ball.rest_positions, ball.rest_positions, ball.tets, image, image, {},
                                  "identity", &report);
    EXPECT_GT(report.inside_voxels, 5000);
    EXPECT_GT(report.outside_voxels, 30000);
    for (std::size_t v = 0; v < image.values.size(); ++v)
        ASSERT_NEAR(out.values[v], image.values[v], 1e-3) << v;
}

TEST(WarpImage, RigidTranslationMatchesTheShiftedImage) {
    const Image3 image = axis_aligned();
    const mesh::TetMesh ball = ball_mesh(3, 0.012, grid_centre(image));
    const Vec3 t(0.003, -0.002, 0.001);  // whole voxels
    const MatX3 moved = ball.rest_positions.rowwise() + t.transpose();
    const Image3 out = warp_image(ball.rest_positions, moved, ball.tets, image, image, {}, "shift");
    // Everywhere (inside and outside the mesh: the extension of a uniform motion is uniform),
    // where the pulled-back point is in the image: out(x) = image(x - t).
    const GridTransform g(image);
    Index checked = 0;
    for (Index v = 0; v < image.num_voxels(); ++v) {
        const Vec3 x = g.world(Vec3(static_cast<double>(v % 40), static_cast<double>((v / 40) % 40),
                                    static_cast<double>(v / 1600)));
        const Vec3 ijk = g.index(x - t);
        if (ijk.minCoeff() < 0 || ijk.maxCoeff() > 39) continue;
        ASSERT_NEAR(out.values[static_cast<std::size_t>(v)], affine(x - t), 2e-3) << v;
        ++checked;
    }
    EXPECT_GT(checked, 50000);
    // Labels move with nearest sampling: a labelled ball lands on the moved ball exactly.
    const Vec3 c = grid_centre(image);
    const Image3 labels = image_of(image.size, image.origin, image.spacing, image.direction,
                                   [&](const Vec3& x) { return (x - c).norm() < 0.008 ? 3.0f : 0.0f; });
    WarpOptions nearest;
    nearest.interpolation = Interpolation::Nearest;
    const Image3 moved_labels = warp_image(ball.rest_positions, moved, ball.tets, labels, labels, nearest, "labels");
    const Image3 expected = image_of(image.size, image.origin, image.spacing, image.direction,
                                     [&](const Vec3& x) { return (x - c - t).norm() < 0.008 ? 3.0f : 0.0f; });
    EXPECT_EQ(moved_labels.values, expected.values);
}

TEST(WarpImage, HonoursAnObliqueReferenceGrid) {
    const Image3 image = axis_aligned();
    const Image3 reference = image_of({25, 30, 20}, Vec3(0.008, 0.006, 0.011), Vec3(0.0007, 0.0009, 0.0011),
                                      rotation(25.0, Vec3(2, 1, 1)), [](const Vec3&) { return 0.0f; });
    const mesh::TetMesh ball = ball_mesh(3, 0.012, grid_centre(image));
    const Image3 out = warp_image(ball.rest_positions, ball.rest_positions, ball.tets, image, reference, {}, "oblique");
    EXPECT_TRUE(same_grid(out, reference));
    const GridTransform g(reference);
    for (Index v = 0; v < reference.num_voxels(); v += 7) {
        const Vec3 x = g.world(Vec3(static_cast<double>(v % 25), static_cast<double>((v / 25) % 30),
                                    static_cast<double>(v / 750)));
        const Vec3 ijk = GridTransform(image).index(x);
        if (ijk.minCoeff() < -0.5 || ijk.maxCoeff() > 39.5) {  // beyond the image: the outside value
            ASSERT_EQ(out.values[static_cast<std::size_t>(v)], 0.0f) << v;
            continue;
        }
        // Within half a voxel past the outermost centres, the border voxel's value extends.
        const Vec3 inside = ijk.cwiseMax(0.0).cwiseMin(39.0);
        ASSERT_NEAR(out.values[static_cast<std::size_t>(v)], affine(GridTransform(image).world(inside)), 2e-3) << v;
    }
}

TEST(WarpImage, MismatchedMeshesAreErrors) {
    const Image3 image = axis_aligned();
    const mesh::TetMesh ball = ball_mesh(1, 0.01, grid_centre(image));
    const MatX3 fewer = ball.rest_positions.topRows(3);
    const std::string m = error_of([&] { (void)warp_image(ball.rest_positions, fewer, ball.tets, image, image, {}, "w"); });
    EXPECT_NE(m.find("w: the source mesh has 43 nodes, the registered one 3"), std::string::npos) << m;
}

}  // namespace
}  // namespace bcid::imaging::test

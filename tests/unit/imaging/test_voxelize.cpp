// Tests of voxelize: a ball's volume on a fine (and an oblique) grid, visits of voxels, errors.
#include <bcid/core/error.hpp>
#include <bcid/imaging/voxelize.hpp>

#include "imaging_test_support.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace bcid::imaging::test {
namespace {

constexpr double kRadius = 0.010;  // m

double label_volume(const Image3& labels) {
    Index n = 0;
    for (const float v : labels.values) n += v != 0.0f;
    return static_cast<double>(n) * labels.voxel_volume();
}

TEST(Voxelize, BallVolumeWithinOnePercent) {
    const double exact = 4.0 / 3.0 * std::numbers::pi * kRadius * kRadius * kRadius;
    for (const Mat3& direction : {Mat3(Mat3::Identity()), rotation(40.0, Vec3(1, -1, 2))}) {
        const Image3 grid = image_of({96, 96, 96}, Vec3(-0.012, -0.012, -0.012), Vec3::Constant(0.00025),
                                     direction, [](const Vec3&) { return 0.0f; });
        const mesh::TetMesh ball = ball_mesh(4, kRadius, grid_centre(grid));
        const Image3 labels = voxelize(ball.rest_positions, ball.tets, grid, 2.0f, "ball.vtu");
        EXPECT_NEAR(label_volume(labels), exact, 0.01 * exact);
        // Every label voxel is inside the ball, every voxel well inside is labelled.
        const GridTransform g(labels);
        const Vec3 c = grid_centre(grid);
        for (Index v = 0; v < labels.num_voxels(); v += 37) {
            const Vec3 x = g.world(Vec3(static_cast<double>(v % 96), static_cast<double>((v / 96) % 96),
                                        static_cast<double>(v / (96 * 96))));
            const double r = (x - c).norm();
            if (labels.values[static_cast<std::size_t>(v)] == 2.0f) {
                EXPECT_LE(r, kRadius + 1e-12);
            }
            if (r < 0.98 * kRadius) {
                EXPECT_EQ(labels.values[static_cast<std::size_t>(v)], 2.0f);
            }
        }
    }
}

TEST(Voxelize, EachCentreIsVisitedOnceWithItsBarycentricCoordinates) {
    const Image3 grid = image_of({40, 40, 40}, Vec3::Zero(), Vec3::Constant(0.001), Mat3::Identity(),
                                 [](const Vec3&) { return 0.0f; });
    const mesh::TetMesh ball = ball_mesh(2, 0.015, Vec3::Constant(0.0195));
    std::vector<int> visits(static_cast<std::size_t>(grid.num_voxels()), 0);
    const GridTransform g(grid);
    for_each_voxel_in_mesh(ball.rest_positions, ball.tets, grid, [&](Index v, Index t, const Vec4& b) {
        ++visits[static_cast<std::size_t>(v)];
        EXPECT_NEAR(b.sum(), 1.0, 1e-12);
        EXPECT_GE(b.minCoeff(), -1e-12);
        Vec3 x = Vec3::Zero();
        for (int a = 0; a < 4; ++a) x += b[a] * ball.rest_positions.row(ball.tets(t, a)).transpose();
        const Vec3 centre = g.world(Vec3(static_cast<double>(v % 40), static_cast<double>((v / 40) % 40),
                                         static_cast<double>(v / 1600)));
        EXPECT_LE((x - centre).norm(), 1e-12);
    });
    EXPECT_EQ(*std::max_element(visits.begin(), visits.end()), 1);
}

TEST(Voxelize, NoOverlapIsAnError) {
    const Image3 grid = image_of({10, 10, 10}, Vec3::Zero(), Vec3::Constant(0.001), Mat3::Identity(),
                                 [](const Vec3&) { return 0.0f; });
    const mesh::TetMesh far = ball_mesh(1, 0.002, Vec3(1.0, 1.0, 1.0));
    const std::string m = error_of([&] { (void)voxelize(far.rest_positions, far.tets, grid, 1.0f, "far.vtu"); });
    EXPECT_NE(m.find("far.vtu"), std::string::npos) << m;
    EXPECT_NE(m.find("no voxel centre"), std::string::npos) << m;
}

}  // namespace
}  // namespace bcid::imaging::test

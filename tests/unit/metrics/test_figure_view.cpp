// Tests of figure_view: orthonormal right-handed views, the beam's axes, the rectangle fit.
#include <bcid/metrics/figure_view.hpp>

#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <random>

namespace bcid::metrics {
namespace {

constexpr double kTolerance = 1e-12;

TEST(FigureView, BeamAlongZLoadedAlongYIsSeenFromTheSide) {
    const mesh::TetMesh beam = mesh::make_beam({3, 3, 7}, Vec3(0.01, 0.01, 0.06));
    MatX3 f = MatX3::Zero(beam.num_nodes(), 3);
    f.col(1).setConstant(1e-3);  // supports push up
    f.col(2).setConstant(1e-2);  // a larger axial component must not become "up"
    f.topRows(beam.num_nodes() / 2).col(2) *= -1.0;
    const View v = choose_view(beam.rest_positions, f, 0.0, 0.0);
    EXPECT_NEAR(v.right.dot(Vec3::UnitZ()), 1.0, kTolerance);
    EXPECT_NEAR(v.up.dot(Vec3::UnitY()), 1.0, kTolerance);
    EXPECT_NEAR(v.toward.dot(-Vec3::UnitX()), 1.0, kTolerance);
    // Supports pulling down turn the picture over.
    EXPECT_NEAR(choose_view(beam.rest_positions, -f, 0.0, 0.0).up.dot(Vec3::UnitY()), -1.0,
                kTolerance);
    // Raised by 25 degrees: the viewer is above (toward has a +y part).
    EXPECT_GT(choose_view(beam.rest_positions, f, 30.0, 25.0).toward.y(), 0.4);
}

TEST(FigureView, AnyInputGivesARightHandedOrthonormalFrame) {
    std::mt19937 rng{0};
    std::normal_distribution<double> n(0.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        MatX3 x(12, 3), f(12, 3);
        for (Index i = 0; i < x.size(); ++i) {
            x.data()[i] = n(rng);
            f.data()[i] = trial % 4 == 0 ? 0.0 : n(rng);  // also without forces
        }
        const View v = choose_view(x, f, 37.0, -20.0);
        EXPECT_NEAR(v.right.norm(), 1.0, 1e-9);
        EXPECT_NEAR(v.up.norm(), 1.0, 1e-9);
        EXPECT_NEAR(v.right.dot(v.up), 0.0, 1e-9);
        EXPECT_TRUE(v.right.cross(v.up).isApprox(v.toward, 1e-9));
    }
}

TEST(FigureView, FitCentresTheBoxAndKeepsTheAspectRatio) {
    const ScreenFit fit = fit_to_rectangle(Vec3(0, 0, 0), Vec3(2, 1, 0), 10, 20, 400, 100);
    EXPECT_NEAR(fit.scale, 100.0, kTolerance);  // limited by the height
    EXPECT_TRUE(fit.pixel(Vec3(1, 0.5, 7)).isApprox(Vec2(210, 70)));
    EXPECT_TRUE(fit.pixel(Vec3(0, 1, 0)).isApprox(Vec2(110, 20)));  // up is up on screen
}

}  // namespace
}  // namespace bcid::metrics

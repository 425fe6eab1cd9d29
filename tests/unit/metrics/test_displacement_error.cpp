// Tests of displacement_error: zero for identical positions, a known translation, shapes.
#include <bcid/metrics/displacement_error.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <random>

namespace bcid::metrics {
namespace displacement_error_test {
namespace {

constexpr double kTolerance = 1e-15;  // m

MatX3 random_positions(Index n) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    MatX3 x(n, 3);
    for (Index i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
    return x;
}

TEST(MetricsDisplacementError, IdenticalPositionsGiveZero) {
    const MatX3 x = random_positions(20);
    const DisplacementError e = displacement_error(x, x);
    EXPECT_EQ(e.mean, 0.0);
    EXPECT_EQ(e.max, 0.0);
    EXPECT_EQ(e.distance.size(), 20);
}

TEST(MetricsDisplacementError, TranslationByThreeFourZeroMillimetresIsFive) {
    const MatX3 x = random_positions(20);
    MatX3 y = x;
    y.rowwise() += Eigen::RowVector3d(0.003, 0.004, 0.0);
    const DisplacementError e = displacement_error(x, y);
    EXPECT_NEAR(e.mean, 0.005, kTolerance);
    EXPECT_NEAR(e.max, 0.005, kTolerance);
    EXPECT_NEAR(e.rms, 0.005, kTolerance);
}

TEST(MetricsDisplacementError, OneMovedNode) {
    const MatX3 x = random_positions(4);
    MatX3 y = x;
    y(2, 1) += 0.008;
    const DisplacementError e = displacement_error(x, y);
    EXPECT_NEAR(e.mean, 0.002, kTolerance);
    EXPECT_NEAR(e.max, 0.008, kTolerance);
    EXPECT_NEAR(e.rms, 0.004, kTolerance);
    EXPECT_EQ(e.max_node, 2);
}

TEST(MetricsDisplacementError, MismatchedNodeCountsThrow) {
    try {
        displacement_error(random_positions(5), random_positions(6));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("5 nodes"), std::string::npos) << e.what();
    }
    EXPECT_THROW(displacement_error(MatX3(0, 3), MatX3(0, 3)), Error);
}

}  // namespace
}  // namespace displacement_error_test
}  // namespace bcid::metrics

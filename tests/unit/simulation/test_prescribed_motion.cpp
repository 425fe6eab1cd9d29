// Prescribed rigid motions along the load path and the obstacles they move.
#include <bcid/simulation/prescribed_motion.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <numbers>

namespace bcid::simulation {
namespace prescribed_motion_test {
namespace {

constexpr double kTol = 1e-14;

PrescribedMotion quarter_turn() {
    PrescribedMotion m;
    m.axis = Vec3::UnitY();
    m.angle_deg = 90.0;
    m.center = Vec3(0, 0, 1);
    m.translation = Vec3(0.5, 0, 0);
    return m;
}

TEST(PrescribedMotion, IdentityAtRestFullMotionAtTheEnd) {
    const PrescribedMotion m = quarter_turn();
    const Vec3 x(0, 0, 2);  // one unit from the centre along z
    EXPECT_LT((m.apply(x, 0.0) - x).norm(), kTol);
    // A quarter turn about y takes z to x, then the translation.
    EXPECT_LT((m.apply(x, 1.0) - Vec3(1.5, 0, 1)).norm(), kTol);
    EXPECT_LT((m.rotation(0.5) * m.rotation(0.5) - m.rotation(1.0)).norm(), kTol);
    EXPECT_NEAR(m.path_length(x), 0.5 + std::numbers::pi / 2, kTol);
    EXPECT_FALSE(m.is_identity());
    EXPECT_TRUE(PrescribedMotion{}.is_identity());
}

TEST(PrescribedMotion, MovesEachKindOfObstacle) {
    const PrescribedMotion m = quarter_turn();
    const Obstacle p = moved(PlaneObstacle{Vec3(0, 0, 2), Vec3::UnitZ()}, m, 1.0);
    EXPECT_LT((std::get<PlaneObstacle>(p).point - Vec3(1.5, 0, 1)).norm(), kTol);
    EXPECT_LT((std::get<PlaneObstacle>(p).normal - Vec3::UnitX()).norm(), kTol);
    const Obstacle s = moved(SphereObstacle{Vec3(0, 0, 2), 0.1}, m, 1.0);
    EXPECT_LT((std::get<SphereObstacle>(s).center - Vec3(1.5, 0, 1)).norm(), kTol);
    EXPECT_EQ(std::get<SphereObstacle>(s).radius, 0.1);
    const Obstacle b = moved(BoxObstacle{Vec3(0, 0, 2), Mat3::Identity(), Vec3(1, 2, 3)}, m, 1.0);
    EXPECT_LT((std::get<BoxObstacle>(b).rotation - m.rotation(1.0)).norm(), kTol);
    EXPECT_EQ(std::get<BoxObstacle>(b).half_extents, Vec3(1, 2, 3));
}

TEST(PrescribedMotion, NonFiniteOrAxislessMotionsAreErrors) {
    PrescribedMotion m = quarter_turn();
    m.axis = Vec3::Zero();
    EXPECT_THROW(check_motion(m, "fixed[0]"), Error);
    m = quarter_turn();
    m.translation.x() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(check_motion(m, "fixed[0]"), Error);
    EXPECT_NO_THROW(check_motion(quarter_turn(), "fixed[0]"));
}

}  // namespace
}  // namespace prescribed_motion_test
}  // namespace bcid::simulation

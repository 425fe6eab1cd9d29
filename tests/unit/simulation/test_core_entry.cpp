// Where contact points reach the core of an obstacle on straight paths (first_core_entry): the
// rule that keeps a Newton step or a load step from carrying a surface past a thin obstacle.
#include <bcid/simulation/contact_constraints.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace bcid::simulation {
namespace {

constexpr double kAll = -std::numeric_limits<double>::infinity();  // follow every point

// One surface node (node 0) and the obstacles and bodies of a test, before and after a path.
struct OnePoint {
    std::vector<Index> nodes{0};
    std::vector<Obstacle> obstacles, obstacles_after;
    std::vector<RigidBox> bodies;
    ContactGeometry geometry(const std::vector<Obstacle>& o) const {
        return ContactGeometry{&nodes, &o, &bodies, 3 + 3 * static_cast<Index>(bodies.size()), 3};
    }
    CoreEntry along(const Vec3& a, const Vec3& b, double follow_beyond = kAll, const VecX& centers = VecX(),
                    const VecX& centers_after = VecX()) const {
        MatX3 x0(1, 3), x1(1, 3);
        x0.row(0) = a;
        x1.row(0) = b;
        return first_core_entry(geometry(obstacles), x0, centers,
                                geometry(obstacles_after.empty() ? obstacles : obstacles_after), x1,
                                centers_after.size() ? centers_after : centers, follow_beyond);
    }
};

// A plate 2 mm thick (y), 4 x 4 cm wide, at the origin: its core is |y| <= 0.5 mm.
BoxObstacle plate() { return BoxObstacle{Vec3::Zero(), Mat3::Identity(), Vec3(0.02, 0.001, 0.02)}; }

TEST(CoreEntry, APathThroughAThinPlateIsFoundWhereItReachesThePlatesMiddle) {
    OnePoint g;
    g.obstacles = {plate()};
    const CoreEntry through = g.along(Vec3(0.003, 0.01, -0.004), Vec3(0.003, -0.01, -0.004));
    ASSERT_TRUE(through.found);
    EXPECT_NEAR(through.core_fraction, (0.01 - 0.0005) / 0.02, 1e-14);
    EXPECT_NEAR(through.fraction, (0.01 - 0.001) / 0.02, 1e-14);  // where it reaches the top face
    EXPECT_EQ(through.pair.node, 0);
    EXPECT_EQ(through.pair.obstacle, 0);
    EXPECT_EQ(through.pair.body, -1);
    // Stopping in the plate's outer half (a row pushes it back out on top), passing beside the
    // plate, and starting in the core are not passing through.
    EXPECT_FALSE(g.along(Vec3(0.003, 0.01, 0), Vec3(0.003, 0.0007, 0)).found);
    EXPECT_FALSE(g.along(Vec3(0.03, 0.01, 0), Vec3(0.03, -0.01, 0)).found);
    EXPECT_FALSE(g.along(Vec3(0.0, 0.0002, 0), Vec3(0.0, -0.01, 0)).found);
    // A path that slides along the top face stays out of the core, however long.
    EXPECT_FALSE(g.along(Vec3(-0.019, 0.0009, 0), Vec3(0.019, 0.0009, 0.01)).found);
    // A turned plate is taken in its own frame: turned 90 degrees about z, its thin axis is x.
    g.obstacles = {BoxObstacle{Vec3::Zero(), Eigen::AngleAxisd(0.5 * 3.14159265358979323846, Vec3::UnitZ()).toRotationMatrix(),
                               Vec3(0.02, 0.001, 0.02)}};
    EXPECT_FALSE(g.along(Vec3(0.003, 0.01, 0), Vec3(0.003, -0.01, 0)).found);
    const CoreEntry turned = g.along(Vec3(0.01, 0.003, 0), Vec3(-0.01, 0.003, 0));
    ASSERT_TRUE(turned.found);
    EXPECT_NEAR(turned.core_fraction, 0.475, 1e-12);
    EXPECT_NEAR(turned.fraction, 0.45, 1e-12);
    // A point that starts inside the plate, short of its core, and goes on through: found at 0.
    g.obstacles = {plate()};
    const CoreEntry inside = g.along(Vec3(0, 0.0008, 0), Vec3(0, -0.01, 0));
    ASSERT_TRUE(inside.found);
    EXPECT_EQ(inside.fraction, 0.0);
    EXPECT_NEAR(inside.core_fraction, 0.0003 / 0.0108, 1e-12);
}

TEST(CoreEntry, AChordThroughABallIsFoundOnlyWhenItComesWithinHalfTheRadius) {
    OnePoint g;
    g.obstacles = {SphereObstacle{Vec3(0.0, 0.0, 0.0), 0.01}};
    // Passing 3 mm from the centre: x^2 + 3^2 = 5^2 at x = 4 mm, 0.4 of the way from x = 20 mm.
    const CoreEntry near = g.along(Vec3(0.02, 0.003, 0), Vec3(-0.02, 0.003, 0));
    ASSERT_TRUE(near.found);
    EXPECT_NEAR(near.core_fraction, 0.4, 1e-13);
    // It reaches the ball where x^2 + 3^2 = 10^2, x = sqrt(91) mm.
    EXPECT_NEAR(near.fraction, (0.02 - std::sqrt(91.0) * 1e-3) / 0.04, 1e-13);
    // 6 mm from the centre, 4 mm deep into the ball: a chord of a surface that slides over it.
    EXPECT_FALSE(g.along(Vec3(0.02, 0.006, 0), Vec3(-0.02, 0.006, 0)).found);
    // Of two points the first to arrive; of two obstacles, the one reached first.
    g.obstacles.push_back(BoxObstacle{Vec3(0.0, 0.02, 0.0), Mat3::Identity(), Vec3(0.02, 0.001, 0.02)});
    const CoreEntry first = g.along(Vec3(0.0, 0.03, 0), Vec3(0.0, -0.03, 0));
    ASSERT_TRUE(first.found);
    EXPECT_EQ(first.pair.obstacle, 1);
    EXPECT_NEAR(first.fraction, (0.03 - 0.021) / 0.06, 1e-13);
}

TEST(CoreEntry, OnlyPointsFartherThanTheGivenDistanceAreFollowed) {
    OnePoint g;
    g.obstacles = {plate()};
    // 1.5 mm above the plate's top: followed beyond 1 mm, not beyond 2 mm (it has a row).
    EXPECT_TRUE(g.along(Vec3(0, 0.0025, 0), Vec3(0, -0.01, 0), 0.001).found);
    EXPECT_FALSE(g.along(Vec3(0, 0.0025, 0), Vec3(0, -0.01, 0), 0.002).found);
}

TEST(CoreEntry, AMovingObstacleIsTakenInItsOwnFrame) {
    OnePoint g;
    g.obstacles = {plate()};
    // The plate moves 2 cm up past a point that stays where it is: in the plate's frame, the
    // point goes down through it.
    g.obstacles_after = {BoxObstacle{Vec3(0, 0.02, 0), Mat3::Identity(), Vec3(0.02, 0.001, 0.02)}};
    const CoreEntry jumped = g.along(Vec3(0, 0.01, 0), Vec3(0, 0.01, 0));
    ASSERT_TRUE(jumped.found);
    EXPECT_NEAR(jumped.core_fraction, 0.475, 1e-13);
    EXPECT_NEAR(jumped.fraction, 0.45, 1e-13);
    // A point carried along with the plate does not pass through it.
    EXPECT_FALSE(g.along(Vec3(0, 0.01, 0), Vec3(0, 0.03, 0)).found);
    // A rigid body is followed at its centres before and after.
    OnePoint b;
    RigidBox body;
    body.shape = plate();
    b.bodies = {body};
    VecX before = Vec3::Zero(), after = Vec3(0, 0.02, 0);
    const CoreEntry lifted = b.along(Vec3(0, 0.01, 0), Vec3(0, 0.01, 0), kAll, before, after);
    ASSERT_TRUE(lifted.found);
    EXPECT_EQ(lifted.pair.body, 0);
    EXPECT_EQ(lifted.pair.obstacle, -1);
    EXPECT_NEAR(lifted.fraction, 0.45, 1e-13);
    EXPECT_FALSE(b.along(Vec3(0, 0.01, 0), Vec3(0, 0.01, 0), kAll, before, before).found);
    // A plane is a half-space: nothing passes it wholly, and it is not followed.
    OnePoint p;
    p.obstacles = {PlaneObstacle{Vec3::Zero(), Vec3::UnitY()}};
    EXPECT_FALSE(p.along(Vec3(0, 0.01, 0), Vec3(0, -1.0, 0)).found);
}

}  // namespace
}  // namespace bcid::simulation

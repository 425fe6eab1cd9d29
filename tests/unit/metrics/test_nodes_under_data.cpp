// Tests of nodes_under_data: distances to a point cloud and to triangles by hand, degenerate
// triangles skipped, the tolerance.
#include <bcid/metrics/nodes_under_data.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace nodes_under_data_test {
namespace {

constexpr double kTolerance = 1e-12;

// The triangle (0 0 0), (1 0 0), (0 1 0) in the plane z = 0 (m).
MatX3 triangle_points() {
    MatX3 p(3, 3);
    p << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
    return p;
}

MatX3i one_face() {
    MatX3i f(1, 3);
    f << 0, 1, 2;
    return f;
}

TEST(NodesUnderData, DistanceToPointsAndTriangles) {
    MatX3 q(3, 3);
    q << 0.25, 0.25, 0.1,  // above the face: 0.1 m from it, sqrt(0.135) from the corners
        2.0, 0.0, 0.0,     // 1 m beyond the corner (1 0 0)
        0.0, 0.0, -0.3;    // 0.3 m below the corner (0 0 0)
    const VecX surface = distance_to_data(q, triangle_points(), one_face());
    EXPECT_NEAR(surface[0], 0.1, kTolerance);
    EXPECT_NEAR(surface[1], 1.0, kTolerance);
    EXPECT_NEAR(surface[2], 0.3, kTolerance);
    const VecX cloud = distance_to_data(q, triangle_points(), MatX3i(0, 3));  // points only
    EXPECT_NEAR(cloud[0], std::sqrt(0.25 * 0.25 * 2.0 + 0.1 * 0.1), kTolerance);
    EXPECT_NEAR(cloud[1], 1.0, kTolerance);
    // A vertex of no face is a point of a cloud but not of a surface.
    MatX3 p(4, 3);
    p << triangle_points(), 2.0, 0.0, 0.0;
    EXPECT_NEAR(distance_to_data(q, p, one_face())[1], 1.0, kTolerance);
    EXPECT_EQ(distance_to_data(q, p, MatX3i(0, 3))[1], 0.0);
}

TEST(NodesUnderData, DegenerateTrianglesAreSkipped) {
    MatX3 p(5, 3);
    p << triangle_points(), 5.0, 0.0, 0.0, 6.0, 0.0, 0.0;  // 3, 4 collinear with 1
    MatX3i faces(3, 3);
    faces << 0, 1, 2,  // the good face
        1, 3, 4,       // zero area
        3, 3, 4;       // a repeated vertex
    MatX3 q(2, 3);
    q << 0.25, 0.25, 0.1, 5.5, 0.0, 0.2;
    const VecX d = distance_to_data(q, p, faces);
    EXPECT_NEAR(d[0], 0.1, kTolerance);
    EXPECT_NEAR(d[1], std::sqrt(0.5 * 0.5 + 0.2 * 0.2), kTolerance);  // to the points 3 and 4
}

TEST(NodesUnderData, KeepsTheNodesWithinTheTolerance) {
    MatX3 x(4, 3);
    x << 0.25, 0.25, 0.1, 0.25, 0.25, 0.3, 0.1, 0.1, -0.25, 3.0, 3.0, 0.0;
    const std::vector<Index> nodes{3, 2, 1, 0};
    EXPECT_EQ(nodes_under_data(x, nodes, triangle_points(), one_face(), 0.25),
              (std::vector<Index>{2, 0}));  // their order, 0.25 m itself included
    EXPECT_EQ(nodes_under_data(x, nodes, triangle_points(), one_face(), 0.0).size(), 0U);
    EXPECT_EQ(nodes_under_data(x, nodes, triangle_points(), one_face(), 10.0), nodes);
    EXPECT_TRUE(nodes_under_data(x, {}, triangle_points(), one_face(), 1.0).empty());
}

TEST(NodesUnderData, BadInput) {
    const MatX3 x = MatX3::Zero(2, 3);
    EXPECT_THROW(nodes_under_data(x, {0}, triangle_points(), one_face(), -1.0), Error);
    EXPECT_THROW(nodes_under_data(x, {2}, triangle_points(), one_face(), 1.0), Error);
    EXPECT_THROW(distance_to_data(x, MatX3(0, 3), MatX3i(0, 3)), Error);
    MatX3i bad(1, 3);
    bad << 0, 1, 3;
    EXPECT_THROW(distance_to_data(x, triangle_points(), bad), Error);
    MatX3 nan = triangle_points();
    nan(1, 2) = std::nan("");
    EXPECT_THROW(distance_to_data(x, nan, MatX3i(0, 3)), Error);
}

}  // namespace
}  // namespace nodes_under_data_test
}  // namespace bcid::metrics

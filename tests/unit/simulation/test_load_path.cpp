// Load paths: an indenter smaller than the surface's triangles pushed in (into a block, and deep
// into a coarse egg without passing through its surface; one moved into the body in one step is
// no solution), a sphere that starts deep inside the body let out, an end turned by a quarter
// turn, gravity in steps.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/geometry/closest_point.hpp>
#include <bcid/geometry/winding_number.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <numbers>

#include "support/tiny_meshes.hpp"

namespace bcid::simulation {
namespace load_path_test {
namespace {

constexpr double kBalanceTol = 1e-8;     // of the indenter's force
constexpr double kPenetrationTol = 1e-9; // m, at the contact points
constexpr double kFollowTol = 0.2;       // of the indentation depth
constexpr double kPrescribedTol = 1e-12; // m
constexpr double kSameStateTol = 1e-9;   // of the largest displacement

// A block 0.02 x 0.01 x 0.02 m on 4 x 3 x 4 nodes (triangles with 6.7 mm legs) or as many as
// given, held on its bottom face, no gravity.
SimulationScene coarse_block(const std::array<int, 3>& nodes = {4, 3, 4}) {
    SimulationScene s;
    s.mesh = mesh::make_beam(nodes, Vec3(0.02, 0.01, 0.02));
    s.material = fem::Material{3000.0, 0.45, 1000.0};
    s.gravity = Vec3::Zero();
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, -1), Vec3(1, 0, 1)});
    return s;
}

// test::coarse_egg on 4 x 4 x 4 nodes, 30 x 20 x 18 mm (108 surface triangles with 3.5-9 mm
// legs), held below z = -6.2 mm, no gravity.
SimulationScene coarse_egg() {
    SimulationScene s;
    s.mesh = test::coarse_egg(4, Vec3(0.015, 0.01, 0.009));
    s.material = fem::Material{3000.0, 0.45, 1000.0};
    s.gravity = Vec3::Zero();
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, -1), Vec3(1, 1, -0.0062)});
    return s;
}

// The point of the deformed surface nearest to c (m).
Vec3 nearest_surface_point(const SimulationScene& s, const SimulationResult& r, const Vec3& c) {
    const mesh::BoundarySurface boundary = mesh::extract_boundary(s.mesh.tets, s.mesh.num_nodes());
    Vec3 best = Vec3::Zero();
    double best_distance = std::numeric_limits<double>::infinity();
    for (Index f = 0; f < boundary.faces.rows(); ++f) {
        const auto cp = geometry::closest_point_on_triangle(c, r.solve.positions.row(boundary.faces(f, 0)),
                                                            r.solve.positions.row(boundary.faces(f, 1)),
                                                            r.solve.positions.row(boundary.faces(f, 2)));
        if (cp.squared_distance < best_distance) {
            best_distance = cp.squared_distance;
            best = cp.point;
        }
    }
    return best;
}

TEST(LoadPath, AnIndenterSmallerThanTheTrianglesPushesTheSurfaceIn) {
    SimulationScene s = coarse_block();
    const double radius = 0.002, depth = 0.4 * 0.01;  // 40 % of the thickness
    s.obstacles.push_back(SphereObstacle{Vec3(0.01, 0.01 + radius, 0.01), radius});
    PrescribedMotion down;
    down.translation = Vec3(0, -depth, 0);
    s.obstacle_motion.push_back(down);
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.load_steps.size(), 1u);
    EXPECT_NEAR(r.load_factor, 1.0, 0.0);
    const Vec3 push = r.obstacle_forces[0];
    EXPECT_LT(push.y(), 0.0);  // pushes the block down
    // The sphere's force is carried by the held bottom.
    const Vec3 held = r.fixed_force.colwise().sum().transpose();
    EXPECT_LT((held + push).norm(), kBalanceTol * push.norm());
    EXPECT_LT(r.max_penetration, 0.1 * depth);  // between the contact points, a little
    // No node lies under the sphere's centre: points between the nodes hold it. The deformed
    // surface touches the sphere (nearest point one radius from its centre, not inside it) at
    // its underside (not through it), pushed down by most of the depth (the coarse facets under
    // the ball tilt, so they touch it a little above its lowest point).
    const Vec3 center = std::get<SphereObstacle>(r.obstacles[0]).center;
    EXPECT_LT((center - Vec3(0.01, 0.01 + radius - depth, 0.01)).norm(), kPrescribedTol);
    const Vec3 touch = nearest_surface_point(s, r, center);
    EXPECT_NEAR((touch - center).norm(), radius, kPenetrationTol);
    EXPECT_LT(touch.y(), center.y() - 0.5 * radius);
    EXPECT_LT(touch.y(), 0.01 - (1.0 - kFollowTol) * depth);
    const auto& set = r.solve.constraints;
    for (Index k = 0; k < set.size(); ++k)
        if (set.kinds[static_cast<size_t>(k)] == constraints::ConstraintKind::Unilateral && r.solve.lambda[k] > 0.0) {
            EXPECT_LT(std::abs(set.violation[k]), kPenetrationTol) << "contact row " << k;
        }
}

TEST(LoadPath, ASpherePushedDeepIntoACoarseBodyStaysOutsideIt) {
    // A ball of 2 mm pushed 9 mm, half the egg's height, down onto its top. Near the end of the
    // path, Newton's steps of several mm within one load step carried the surface points near the
    // ball past it: the ball ended inside the egg with no contact and the egg back at rest,
    // reported converged. The load steps that let it through are refused and halved.
    SimulationScene s = coarse_egg();
    const double radius = 0.002, depth = 0.009;
    s.obstacles.push_back(SphereObstacle{Vec3(0.001, 0.00037, 0.009 + radius), radius});
    PrescribedMotion down;
    down.translation = Vec3(0, 0, -depth);
    s.obstacle_motion.push_back(down);
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_NEAR(r.load_factor, 1.0, 0.0);
    const Vec3 center = std::get<SphereObstacle>(r.obstacles[0]).center;
    const mesh::BoundarySurface boundary = mesh::extract_boundary(s.mesh.tets, s.mesh.num_nodes());
    EXPECT_LT(geometry::winding_number(center, r.solve.positions, boundary.faces), 0.5);  // outside
    // It presses the egg down, and the held bottom carries that force.
    EXPECT_GT(r.contacts, 0);
    const Vec3 push = r.obstacle_forces[0];
    EXPECT_LT(push.z(), 0.0);
    const Vec3 held = r.fixed_force.colwise().sum().transpose();
    EXPECT_LT((held + push).norm(), kBalanceTol * push.norm());
    // The surface touches the ball under it, pushed down by most of the depth.
    const Vec3 touch = nearest_surface_point(s, r, center);
    EXPECT_NEAR((touch - center).norm(), radius, kPenetrationTol);
    EXPECT_LT(touch.z(), center.z() - 0.5 * radius);
    EXPECT_LT(touch.z(), 0.009 - (1.0 - kFollowTol) * depth);
}

TEST(LoadPath, ASphereMovedIntoTheBodyInOneStepIsNotConverged) {
    // In one load step, without halving, the ball goes from above the egg to its middle: the
    // surface cannot follow it there and the body stays at rest around it.
    SimulationScene s = coarse_egg();
    const double radius = 0.002;
    s.obstacles.push_back(SphereObstacle{Vec3(0.001, 0.00037, 0.009 + radius), radius});
    PrescribedMotion in;
    in.translation = Vec3(-0.001, -0.00037, -0.009 - radius);
    s.obstacle_motion.push_back(in);
    s.load_steps = 1;
    s.max_step_halvings = 0;
    const SimulationResult r = run_simulation(s);
    EXPECT_FALSE(r.solve.converged);
    EXPECT_NE(r.solve.message.find("obstacles[0] (sphere) passed through the surface"), std::string::npos)
        << r.solve.message;
    EXPECT_NE(r.solve.message.find("with no contact on it"), std::string::npos) << r.solve.message;
}

// A sphere of 4 mm pushed 3 mm into a block of 9 x 5 x 9 nodes: contact rows between the nodes
// come and go from one Newton iteration to the next.
SimulationScene block_under_a_ball() {
    SimulationScene s = coarse_block({9, 5, 9});
    const double radius = 0.004;
    s.obstacles.push_back(SphereObstacle{Vec3(0.0103, 0.01 + radius + 1e-5, 0.0097), radius});
    PrescribedMotion down;
    down.translation = Vec3(0, -0.003 - 1e-5, 0);
    s.obstacle_motion.push_back(down);
    return s;
}

// `fewer` converges in less than `ratio` of the iterations of `more`, to the same equilibrium.
void expect_same_equilibrium_sooner(const SimulationResult& fewer, const SimulationResult& more, double ratio) {
    ASSERT_TRUE(fewer.solve.converged) << fewer.solve.message;
    ASSERT_TRUE(more.solve.converged) << more.solve.message;
    EXPECT_LT(static_cast<double>(fewer.total_iterations), ratio * static_cast<double>(more.total_iterations))
        << fewer.total_iterations << " vs " << more.total_iterations;
    const double largest = more.displacement.rowwise().norm().maxCoeff();
    EXPECT_LT((fewer.solve.positions - more.solve.positions).cwiseAbs().maxCoeff(), kSameStateTol * largest);
}

TEST(LoadPath, HalvingTheStepsThatUndoTheLastOneReachesTheSameEquilibriumSooner) {
    // With the contacts' curvature taken from the last iteration only, plain Newton alternates
    // between two states in several load steps (93 iterations measured, 44 with the halving).
    SimulationScene s = block_under_a_ball();
    s.solver.curvature_passes = 0;
    ASSERT_TRUE(s.solver.halve_reversing_steps);  // the scenes' default
    const SimulationResult halved = run_simulation(s);
    s.solver.halve_reversing_steps = false;
    const SimulationResult plain = run_simulation(s);
    expect_same_equilibrium_sooner(halved, plain, 0.6);
}

TEST(LoadPath, StepsThatMakeOrReleaseContactsTakeTheirOwnCurvatureAndDoNotCycle) {
    // The same path with each step that makes or releases a contact solved again with its own
    // contact forces in the curvature (the default): no cycle to halve, the same equilibrium in
    // fewer iterations than either way above (26 measured, against 44 and 93).
    SimulationScene s = block_under_a_ball();
    s.solver.halve_reversing_steps = false;
    ASSERT_GT(s.solver.curvature_passes, 0);  // the default
    const SimulationResult passes = run_simulation(s);
    s.solver.curvature_passes = 0;
    s.solver.halve_reversing_steps = true;
    const SimulationResult halved = run_simulation(s);
    expect_same_equilibrium_sooner(passes, halved, 0.75);
    // And against plain Newton (neither): the passes, not the halving, do it.
    s.solver.halve_reversing_steps = false;
    const SimulationResult plain = run_simulation(s);
    expect_same_equilibrium_sooner(passes, plain, 0.5);
    // The held face and the ball carry the same force.
    const Vec3 push = passes.obstacle_forces[0];
    const Vec3 held = passes.fixed_force.colwise().sum().transpose();
    EXPECT_LT((held + push).norm(), kBalanceTol * push.norm());
}

TEST(LoadPath, ASphereThatStartsDeepInsideIsLetOut) {
    for (const double overlap : {0.3, 0.4}) {
        SimulationScene s = coarse_block();
        const double radius = 0.004;
        s.obstacles.push_back(SphereObstacle{Vec3(0.01, 0.01 + radius - overlap * 0.01, 0.01), radius});
        const SimulationResult r = run_simulation(s);
        ASSERT_TRUE(r.solve.converged) << overlap << ": " << r.solve.message;
        EXPECT_GT(r.load_steps.size(), 1u);
        EXPECT_LT(r.max_penetration, 0.1 * overlap * 0.01) << overlap;
        const Vec3 held = r.fixed_force.colwise().sum().transpose();
        EXPECT_LT((held + r.obstacle_forces[0]).norm(), kBalanceTol * r.obstacle_forces[0].norm()) << overlap;
        EXPECT_LT(r.obstacle_forces[0].y(), 0.0) << overlap;
    }
}

TEST(LoadPath, AnEndTurnedByAQuarterTurnBendsTheBeamIntoAnArc) {
    // The paper's beam held at z = 0; its z = 0.06 end turned by 90 degrees about y and moved so
    // that the beam's axis becomes a quarter circle of length 0.06 (radius 0.06 / (pi / 2)).
    SimulationScene s;
    s.mesh = mesh::make_beam({4, 4, 16}, Vec3(0.01, 0.01, 0.06));
    s.material = fem::Material{5000.0, 0.45, 1000.0};
    s.gravity = Vec3::Zero();
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, -1), Vec3(1, 1, 0)});
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0.06), Vec3(1, 1, 1)});
    const double R = 0.06 / (std::numbers::pi / 2);
    PrescribedMotion turn;
    turn.axis = Vec3::UnitY();
    turn.angle_deg = 90.0;
    turn.center = Vec3(0.005, 0.005, 0.06);
    turn.translation = Vec3(R, 0, R - 0.06);
    s.fixed_motion = {PrescribedMotion{}, turn};
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    for (Index i = 0; i < s.mesh.num_nodes(); ++i) {
        const Vec3 X = s.mesh.rest_positions.row(i);
        if (X.z() < 0.06 - 1e-12) continue;
        EXPECT_LT((Vec3(r.solve.positions.row(i)) - turn.apply(X, 1.0)).norm(), kPrescribedTol) << "node " << i;
    }
    // The cross-section at z = 0.028 (arc length s) lies near the arc: at theta = s / R,
    // (R (1 - cos theta), R sin theta) from the held end's centre.
    const double arc_length = 0.028, theta = arc_length / R;
    Vec3 middle = Vec3::Zero();
    int count = 0;
    for (Index i = 0; i < s.mesh.num_nodes(); ++i)
        if (std::abs(s.mesh.rest_positions(i, 2) - arc_length) < 1e-9) {
            middle += r.solve.positions.row(i).transpose();
            ++count;
        }
    ASSERT_GT(count, 0);
    middle /= count;
    const Vec3 arc(0.005 + R * (1 - std::cos(theta)), 0.005, R * std::sin(theta));
    EXPECT_LT((middle - arc).norm(), 0.1 * R);
    EXPECT_GT(r.displacement.rowwise().norm().maxCoeff(), 0.5 * R);
}

TEST(LoadPath, GravityInStepsReachesTheSameEquilibrium) {
    SimulationScene one = paper_scenario_one();
    SimulationScene four = paper_scenario_one();
    four.load_steps = 4;
    const SimulationResult a = run_simulation(one), b = run_simulation(four);
    ASSERT_TRUE(a.solve.converged && b.solve.converged);
    EXPECT_EQ(a.load_steps.size(), 1u);
    EXPECT_EQ(b.load_steps.size(), 4u);
    const double scale = a.displacement.cwiseAbs().maxCoeff();
    EXPECT_LT((a.solve.positions - b.solve.positions).cwiseAbs().maxCoeff(), kSameStateTol * scale);
}

}  // namespace
}  // namespace load_path_test
}  // namespace bcid::simulation

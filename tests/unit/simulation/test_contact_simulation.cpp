// Contact scenes: a block resting on a plane, the paper's scenario 2, and the checks on them.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/contact_constraints.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

namespace bcid::simulation {
namespace contact_simulation_test {
namespace {

constexpr double kBalanceTol = 1e-8;
constexpr double kScenarioTol = 1e-6;
constexpr double kPenetrationTol = 1e-6;  // of the body size

// A block 0.02 x 0.01 x 0.02 m (height along y) on the plane y = 0 with frictionless rollers on
// its x = 0 and z = 0 faces (symmetry planes), so that contact alone carries its weight.
SimulationScene block_on_plane(int n, double poisson_ratio) {
    SimulationScene s;
    s.mesh = mesh::make_beam({n, n / 2 + 1, n}, Vec3(0.02, 0.01, 0.02));
    s.material = fem::Material{5000.0, poisson_ratio, 1000.0};
    s.gravity = Vec3(0, -9.81, 0);
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitY()});
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitX()});
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitZ()});
    return s;
}

// Worst relative deviation from rho g h of the contact pressure at the interior base nodes (each
// carries its share dx dz of the base).
double worst_pressure_error(const SimulationScene& s, const SimulationResult& r, int n) {
    const double dx = 0.02 / (n - 1), pressure = s.material.density * 9.81 * 0.01;
    double worst = 0.0;
    for (Index i = 0; i < s.mesh.num_nodes(); ++i) {
        const Vec3 X = s.mesh.rest_positions.row(i);
        if (X.y() > 1e-12 || X.x() < 1e-9 || X.z() < 1e-9 || X.x() > 0.02 - 1e-9 || X.z() > 0.02 - 1e-9) continue;
        worst = std::max(worst, std::abs(r.contact_force(i, 1) / (dx * dx) - pressure) / pressure);
    }
    return worst;
}

TEST(ContactSimulation, BlockOnPlaneCarriesItsWeight) {
    const SimulationScene s = block_on_plane(9, 0.3);
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    const double weight = s.material.density * 0.02 * 0.01 * 0.02 * 9.81;
    EXPECT_NEAR(r.total_weight, weight, 1e-15);
    // Vertical contact force = weight; the side planes carry nothing.
    EXPECT_LT(std::abs(r.contact_force.col(1).sum() - weight) / weight, kBalanceTol);
    EXPECT_LT(r.contact_force.col(0).cwiseAbs().sum(), kBalanceTol * weight);
    // No penetration, no tension, complementarity on every row.
    EXPECT_LT(r.max_penetration, kPenetrationTol * 0.02);
    const auto& set = r.solve.constraints;
    for (Index k = 0; k < set.size(); ++k) {
        if (set.kinds[static_cast<size_t>(k)] != constraints::ConstraintKind::Unilateral) continue;
        EXPECT_GE(r.solve.lambda[k], 0.0) << "row " << k;
        EXPECT_GE(set.violation[k], -kPenetrationTol * 0.02) << "row " << k;
        EXPECT_LE(std::abs(r.solve.lambda[k] * set.violation[k]), 1e-12 * weight * 0.02) << "row " << k;
    }
}

// With nu = 0 the exact state is uniaxial, sigma_yy = -rho g (h - y), so the base pressure is
// rho g h everywhere. (With nu > 0 it is not: the lateral expansion, larger at the bottom,
// would curve the base, which the flat plane prevents, so the pressure peaks mid-base.)
// Linear tets reproduce it to O(h): the error must fall under refinement and end below 1 %.
TEST(ContactSimulation, BlockOnPlanePressureConvergesToRhoGH) {
    double previous = 1.0;
    for (const int n : {5, 9, 17}) {
        const SimulationScene s = block_on_plane(n, 0.0);
        const SimulationResult r = run_simulation(s);
        ASSERT_TRUE(r.solve.converged) << r.solve.message;
        const double error = worst_pressure_error(s, r, n);
        std::cout << "block on plane, " << n << " nodes across: worst pressure error " << error << "\n";
        EXPECT_LT(error, previous);
        previous = error;
    }
    EXPECT_LT(previous, 0.01);
}

SimulationScene scenario_two() { return paper_scenario_two(); }

class ScenarioTwo : public ::testing::Test {
protected:
    static void SetUpTestSuite() { s_result = new SimulationResult(run_simulation(scenario_two())); }
    static void TearDownTestSuite() { delete s_result; }
    static SimulationResult* s_result;
};
SimulationResult* ScenarioTwo::s_result = nullptr;

TEST_F(ScenarioTwo, CubeIsAtRestAndCarriedByTheBeam) {
    const SimulationResult& r = *s_result;
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    ASSERT_EQ(r.bodies.size(), 1u);
    const RigidBodyState& cube = r.bodies[0];
    EXPECT_LT(cube.last_step.norm(), 1e-9);
    EXPECT_EQ(cube.velocity.norm(), 0.0);
    EXPECT_LT(std::abs(cube.contact_force.y() - cube.weight) / cube.weight, kScenarioTol);
    // It came down onto the sagging top face (which starts at y = 0.01).
    EXPECT_LT(cube.center.y(), 0.014);
    EXPECT_GT(cube.center.y(), 0.004);
}

TEST_F(ScenarioTwo, SupportsCarryTheWeightOfBeamAndCube) {
    const SimulationResult& r = *s_result;
    const double beam = r.total_weight, cube = r.total_body_weight;
    // Forces on the mesh from fixed nodes and the plane (upwards), and from the cube (downwards).
    Vec3 supports = r.fixed_force.colwise().sum().transpose();
    Vec3 under_cube = Vec3::Zero();
    for (Index i = 0; i < r.contact_force.rows(); ++i) {
        if (r.contact_force(i, 1) > 0.0) supports += r.contact_force.row(i).transpose();
        else under_cube += r.contact_force.row(i).transpose();
    }
    EXPECT_LT(std::abs(supports.y() - (beam + cube)) / (beam + cube), kScenarioTol);
    EXPECT_LT(std::abs(-under_cube.y() - cube) / cube, kScenarioTol);
    EXPECT_GT(r.contacts, 20);
}

TEST_F(ScenarioTwo, ContactNodesLieOnTheirObstacleWithoutTension) {
    const SimulationResult& r = *s_result;
    const auto& set = r.solve.constraints;
    Index contacts = 0;
    for (Index k = 0; k < set.size(); ++k) {
        if (set.kinds[static_cast<size_t>(k)] != constraints::ConstraintKind::Unilateral) continue;
        EXPECT_GE(r.solve.lambda[k], 0.0);
        if (r.solve.lambda[k] > 0.0) {
            ++contacts;
            EXPECT_LT(std::abs(set.violation[k]), 1e-9) << "contact row " << k << " is not on its obstacle";
        }
    }
    EXPECT_EQ(contacts, r.contacts);
    EXPECT_LT(r.max_penetration, kPenetrationTol * 0.06);
    EXPECT_GE(r.solve.positions.col(1).minCoeff(), -0.001 - 1e-9);  // nothing below the plane
}

// A cantilever whose free end rests on a sphere: with the sphere's curvature in the tangent
// (geometric stiffness of the contacts) Newton ends quadratically; without it, linearly (a
// ratio of about 0.4 per iteration on this case).
TEST(ContactSimulation, ContactOnACurvedObstacleConvergesQuadratically) {
    SimulationScene s;
    s.mesh = mesh::make_paper_beam();
    s.material = fem::Material{1e5, 0.3, 1000.0};  // stiff enough to rest on the ball, not slide off
    s.gravity = Vec3(0, -9.81, 0);
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0), Vec3(1, 1, 0)});
    s.obstacles.push_back(SphereObstacle{Vec3(0.005, -0.0105, 0.05), 0.01});
    s.solver.max_iterations = 100;
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.contacts, 0);
    const auto& h = r.solve.history;
    ASSERT_GE(h.size(), 3u);
    const double last = h[h.size() - 1].residual, before = h[h.size() - 2].residual, earlier = h[h.size() - 3].residual;
    std::cout << "sphere contact: residuals " << earlier << ", " << before << ", " << last << "\n";
    EXPECT_LT(before / earlier, 0.01);
    EXPECT_LT(r.max_penetration, kPenetrationTol * 0.06);
}

TEST(ContactSimulation, BodyThatNeverComesToRestIsReported) {
    SimulationScene s = scenario_two();
    s.rigid_bodies[0].shape.center = Vec3(0.05, 0.015, 0.045);  // beside the beam: falls forever
    s.solver.max_iterations = 8;
    s.max_step_halvings = 0;  // no smaller load helps
    const SimulationResult r = run_simulation(s);
    EXPECT_FALSE(r.solve.converged);
    EXPECT_NE(r.solve.message.find("'cube' does not come to rest"), std::string::npos) << r.solve.message;
}

TEST(ContactSimulation, AnObstacleInsideTheBodyIsNotConverged) {
    // A sphere or a box inside the block, touching none of its surface: no contact row reaches
    // it and the block stays at rest, which is no equilibrium with a rigid solid inside.
    const std::vector<Obstacle> inside{SphereObstacle{Vec3(0.01, 0.005, 0.01), 0.002},
                                       BoxObstacle{Vec3(0.01, 0.005, 0.01), Mat3::Identity(), Vec3(0.002, 0.001, 0.003)}};
    for (const Obstacle& obstacle : inside) {
        SimulationScene s = block_on_plane(5, 0.3);
        s.obstacles.push_back(obstacle);
        const SimulationResult r = run_simulation(s);
        EXPECT_FALSE(r.solve.converged) << obstacle_kind(obstacle);
        const std::string name = "obstacles[3] (" + obstacle_kind(obstacle) + ") is inside";
        EXPECT_NE(r.solve.message.find(name), std::string::npos) << r.solve.message;
        EXPECT_NE(r.solve.message.find("from the start"), std::string::npos) << r.solve.message;
    }
}

// The paper's beam held at z = 0 and sagging under gravity, soft enough that its first Newton step
// is 0.26 m, and an obstacle.
SimulationScene cantilever_over(const Obstacle& obstacle) {
    SimulationScene s;
    s.mesh = mesh::make_paper_beam();
    s.material = fem::Material{5000.0, 0.45, 1000.0};
    s.gravity = Vec3(0, -9.81, 0);
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0), Vec3(1, 1, 0)});
    s.obstacles.push_back(obstacle);
    s.solver.max_iterations = 100;
    return s;
}

TEST(ContactSimulation, ABeamFallingOntoAPlateRestsOnItAndDoesNotPassThrough) {
    // A plate 4 mm thick, 10 mm below the beam under its free end. Newton's first step carried
    // the whole beam past it: no surface point was within the margin of it afterwards, so it had
    // no row, and the beam converged hanging below the plate with no contact.
    const double top = -0.010;
    const BoxObstacle plate{Vec3(0.005, top - 0.002, 0.05), Mat3::Identity(), Vec3(0.02, 0.002, 0.005)};
    SimulationScene free = cantilever_over(plate);
    free.obstacles.clear();
    const SimulationResult hanging = run_simulation(free);
    ASSERT_TRUE(hanging.solve.converged) << hanging.solve.message;
    const Vec3 tip = hanging.solve.positions.colwise().minCoeff();
    ASSERT_LT(tip.y(), top - 0.004 - 0.01);  // the premise: free, it ends well below the plate

    const SimulationScene s = cantilever_over(plate);
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.solve.limited_steps, 0);
    EXPECT_EQ(r.steps_stopped_at_obstacles, r.solve.limited_steps);  // one load step
    const auto stopped = std::count_if(r.solve.history.begin(), r.solve.history.end(),
                                       [](const solver::IterationRecord& h) { return h.step_fraction < 1.0; });
    EXPECT_GE(stopped, r.solve.limited_steps);
    EXPECT_GT(r.contacts, 0);
    // The plate carries part of the weight, and the held end the rest.
    EXPECT_GT(r.obstacle_forces[0].y(), 0.1 * r.total_weight);
    const Vec3 carried = r.total_constraint_force;
    EXPECT_LT((carried - Vec3(0, r.total_weight, 0)).norm(), kBalanceTol * r.total_weight);
    // No surface point over the plate is below its top.
    const auto surface = mesh::extract_boundary(s.mesh.tets, s.mesh.num_nodes()).nodes;
    for (Index k = 0; k < static_cast<Index>(surface.size()); ++k) {
        const Index i = surface[k];
        const Vec3 x = r.solve.positions.row(i);
        if (std::abs(x.x() - 0.005) < 0.02 && std::abs(x.z() - 0.05) < 0.005) {
            EXPECT_GT(x.y(), top - kPenetrationTol * 0.06) << "node " << i;
        }
    }
    EXPECT_LT(r.max_penetration, kPenetrationTol * 0.06);
    // Where gravity ramped in five load steps takes the beam: onto the plate, the same shape.
    SimulationScene ramped = s;
    ramped.load_steps = 5;
    const SimulationResult path = run_simulation(ramped);
    ASSERT_TRUE(path.solve.converged) << path.solve.message;
    EXPECT_LT((path.solve.positions - r.solve.positions).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ContactSimulation, AnObstacleThatJumpsPastTheBodyInOneLoadStepIsRefused) {
    // A plate below the beam moved 15 mm up in one load step: from the rest shape, Newton starts
    // with the plate already above the beam, touching nothing, and the beam stayed at rest. In
    // the plate's frame, the surface points at rest go through it as it moves.
    const BoxObstacle plate{Vec3(0.005, -0.003, 0.05), Mat3::Identity(), Vec3(0.02, 0.002, 0.005)};
    SimulationScene s = cantilever_over(plate);
    s.gravity = Vec3::Zero();
    PrescribedMotion up;
    up.translation = Vec3(0, 0.015, 0);
    s.obstacle_motion = {up};
    s.load_steps = 1;
    s.max_step_halvings = 0;  // so that the refused step is the result
    const SimulationResult r = run_simulation(s);
    EXPECT_FALSE(r.solve.converged);
    EXPECT_NE(r.solve.message.find("obstacles[0] (box) moved past surface node"), std::string::npos)
        << r.solve.message;
    EXPECT_NE(r.solve.message.find("between load factors 0 and 1"), std::string::npos) << r.solve.message;
}

TEST(ContactSimulation, ACubeDroppedFromAboveLandsOnTheBeamInsteadOfFallingThroughIt) {
    // The paper's scenario 2 with its cube 5 cm higher: the cube's first proximal step carried it
    // through the beam, and it fell on with no contact until the solve gave up (the cube 1.4 m
    // down). A Newton step now stops where a surface point would go into the cube's core. (A
    // first version stopped it at the core, 2 mm inside the cube: the beam's points near the
    // cube's edges were then nearer its sides, were pushed out there, and the cube came to rest
    // 1.1 mm lower, between them.)
    const SimulationResult resting = run_simulation(scenario_two());
    ASSERT_TRUE(resting.solve.converged) << resting.solve.message;
    SimulationScene s = scenario_two();
    s.rigid_bodies[0].shape.center.y() += 0.05;
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.steps_stopped_at_obstacles, 0);
    EXPECT_EQ(resting.steps_stopped_at_obstacles, 0);
    ASSERT_EQ(r.bodies.size(), 1U);
    const double weight = r.bodies[0].weight;
    EXPECT_LT(std::abs(r.bodies[0].contact_force.y() - weight), kBalanceTol * weight);
    // The same equilibrium as from the cube's resting start.
    EXPECT_LT((r.bodies[0].center - resting.bodies[0].center).norm(), 1e-9);
    EXPECT_LT((r.solve.positions - resting.solve.positions).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ContactSimulation, InvalidBodyIsAnError) {
    SimulationScene s = scenario_two();
    s.rigid_bodies[0].mass = 0.0;
    EXPECT_THROW(run_simulation(s), Error);
}

}  // namespace
}  // namespace contact_simulation_test
}  // namespace bcid::simulation

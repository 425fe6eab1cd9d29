// Coulomb friction between the mesh and rigid obstacles: a block on a plane under gravity tilted
// by theta sticks when tan(theta) < mu and has no equilibrium when tan(theta) > mu.
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/contact_constraints.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bcid::simulation {
namespace friction_test {
namespace {

constexpr double kTheta = 20.0 * std::numbers::pi / 180.0;  // tan = 0.364
constexpr double kBalanceTol = 1e-8;

// A block 0.02 x 0.01 x 0.02 m resting on the plane y = 0 with friction mu, gravity tilted by
// kTheta towards +x: nothing but the plane holds it.
SimulationScene block_on_incline(double mu) {
    SimulationScene s;
    s.mesh = mesh::make_beam({7, 4, 7}, Vec3(0.02, 0.01, 0.02));
    s.material = fem::Material{5000.0, 0.3, 1000.0};
    s.gravity = 9.81 * Vec3(std::sin(kTheta), -std::cos(kTheta), 0.0);
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitY()});
    s.obstacle_friction = {mu};
    return s;
}

TEST(Friction, BlockOnAnInclineSticksWhenTheSlopeIsBelowTheFrictionAngle) {
    const double mu = 0.5;
    const SimulationScene s = block_on_incline(mu);
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    const double mass = s.material.density * 0.02 * 0.01 * 0.02;
    const Vec3 weight = mass * s.gravity;
    // The plane carries the whole weight, its tangential part by friction alone.
    const Vec3 total = r.contact_force.colwise().sum();
    EXPECT_LT((total + weight).norm(), kBalanceTol * weight.norm());
    const Vec3 friction = r.friction_force.colwise().sum();
    EXPECT_LT(std::abs(friction.x() + weight.x()), kBalanceTol * weight.norm());
    EXPECT_LT(std::abs(friction.y()), kBalanceTol * weight.norm());
    EXPECT_GT(r.sticking_contacts, 0);
    // Every contact force lies in its Coulomb cone, and sticking contacts have not moved.
    for (Index i = 0; i < s.mesh.num_nodes(); ++i) {
        const Vec3 f = r.contact_force.row(i);
        if (f.y() <= 0.0) continue;
        EXPECT_LE(std::hypot(f.x(), f.z()), mu * f.y() * (1.0 + 1e-9)) << "node " << i;
    }
    const auto& set = r.solve.constraints;
    for (Index k = 0; k < set.size(); ++k) {
        if (set.kinds[static_cast<size_t>(k)] != constraints::ConstraintKind::Friction) continue;
        const Index last = set.friction_group_end(k);
        const double bound = mu * r.solve.lambda[set.friction_normal[static_cast<size_t>(k)]];
        const VecX lt = r.solve.lambda.segment(k, last - k + 1);
        if (lt.norm() < bound * (1.0 - 1e-6)) {
            EXPECT_LT(set.violation.segment(k, last - k + 1).cwiseAbs().maxCoeff(), 1e-9 * 0.02) << "row " << k;
        }
        k = last;
    }
    EXPECT_LT(r.max_penetration, 1e-6 * 0.02);
}

TEST(Friction, BlockOnAnInclineSteeperThanTheFrictionAngleFindsNoEquilibrium) {
    SimulationScene s = block_on_incline(0.2);
    s.solver.max_iterations = 8;
    s.max_step_halvings = 0;  // no smaller load helps
    const SimulationResult r = run_simulation(s);
    EXPECT_FALSE(r.solve.converged);
    EXPECT_NE(r.solve.message.find("friction that cannot hold a body leaves no static equilibrium"),
              std::string::npos)
        << r.solve.message;
}

TEST(Friction, WithoutFrictionTheRowsAreThoseOfFrictionlessContact) {
    SimulationScene s = block_on_incline(0.0);
    s.gravity = Vec3(0, -9.81, 0);
    // Frictionless rollers on the x = 0 and z = 0 faces hold the tangential rigid motions.
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitX()});
    s.obstacles.push_back(PlaneObstacle{Vec3::Zero(), Vec3::UnitZ()});
    s.obstacle_friction = {0.0, 0.0, 0.0};
    const SimulationResult with_zero = run_simulation(s);
    s.obstacle_friction.clear();
    const SimulationResult frictionless = run_simulation(s);
    ASSERT_TRUE(with_zero.solve.converged && frictionless.solve.converged);
    EXPECT_EQ(with_zero.solve.constraints.size(), frictionless.solve.constraints.size());
    EXPECT_EQ((with_zero.displacement - frictionless.displacement).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(with_zero.friction_force.cwiseAbs().maxCoeff(), 0.0);
}

// The paper's scenario 2 with friction on the plane (mu 0.5) and under the cube (mu 0.3): Newton
// still converges to 1e-10 of the load, the cube rests, the supports carry beam and cube, and
// every contact force lies in its cone.
TEST(Friction, ScenarioTwoWithFrictionConvergesAndBalances) {
    SimulationScene s = paper_scenario_two();
    s.obstacle_friction = {0.5};
    s.rigid_bodies[0].friction = 0.3;
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.sticking_contacts, 0);
    // The last constraint solve converged, well before the sweep cap (it stagnated at the cap of
    // 10000 while open contacts' rounding-level tangential forces counted as slipping).
    EXPECT_TRUE(r.solve.constraint_report.converged);
    EXPECT_LT(r.solve.constraint_report.iterations, 1000);
    const double total = r.total_weight + r.total_body_weight;
    const Vec3 supports = r.constraint_force.colwise().sum().transpose() + r.bodies[0].contact_force;
    EXPECT_LT(std::abs(supports.y() - total) / total, 1e-6);
    EXPECT_LT(std::abs(r.bodies[0].contact_force.y() - r.bodies[0].weight) / r.bodies[0].weight, 1e-6);
    const auto& set = r.solve.constraints;
    for (Index k = 0; k < set.size(); ++k) {
        if (set.kinds[static_cast<size_t>(k)] != constraints::ConstraintKind::Friction) continue;
        const Index last = set.friction_group_end(k);
        const double bound = set.friction[k] * r.solve.lambda[set.friction_normal[static_cast<size_t>(k)]];
        EXPECT_LE(r.solve.lambda.segment(k, last - k + 1).norm(), bound * (1.0 + 1e-9) + 1e-15) << "row " << k;
        k = last;
    }
}

TEST(Friction, NegativeOrMismatchedCoefficientsAreErrors) {
    SimulationScene s = block_on_incline(-0.1);
    EXPECT_THROW(run_simulation(s), Error);
    s.obstacle_friction = {0.3, 0.3};
    EXPECT_THROW(run_simulation(s), Error);
}

TEST(Friction, TangentBasisIsOrthonormal) {
    for (const Vec3& n : {Vec3(0, 1, 0), Vec3(1, 2, 3).normalized(), Vec3(-1, 0, 0)}) {
        const auto [t1, t2] = tangent_basis(n);
        EXPECT_NEAR(t1.norm(), 1.0, 1e-15);
        EXPECT_NEAR(t2.norm(), 1.0, 1e-15);
        EXPECT_NEAR(t1.dot(n), 0.0, 1e-15);
        EXPECT_NEAR(t2.dot(n), 0.0, 1e-15);
        EXPECT_NEAR(t1.dot(t2), 0.0, 1e-15);
    }
}

}  // namespace
}  // namespace friction_test
}  // namespace bcid::simulation

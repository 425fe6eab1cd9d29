#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace bcid::simulation {
namespace {

SimulationScene scenario_one() {
    SimulationScene s;
    s.mesh = mesh::make_paper_beam();
    s.material = fem::Material{5000.0, 0.45, 1000.0};
    s.gravity = Vec3(0, -9.81, 0);
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0), Vec3(1, 1, 0)});
    s.fixed.push_back(HalfSpaceSelector{Vec3(0, 0, 0.06), Vec3(0, 0, -1)});
    return s;
}

TEST(DirectSimulation, ScenarioOneBalancesAndMarksFixedNodes) {
    const SimulationResult r = run_simulation(scenario_one());
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_EQ(r.fixed_nodes.size(), 72u);
    EXPECT_NEAR(r.total_weight, 1000.0 * 6e-6 * 9.81, 1e-15);
    EXPECT_LT(std::abs(r.total_constraint_force.y() - r.total_weight) / r.total_weight, 1e-8);
    EXPECT_EQ(r.constraint_kind.sum(), 72);
    EXPECT_GT(r.von_mises.nodal.maxCoeff(), 0.0);
    // Symmetry of the clamped-clamped beam: the midspan sags most, by about 7 mm.
    const double sag = -r.displacement.col(1).minCoeff();
    EXPECT_GT(sag, 0.004);
    EXPECT_LT(sag, 0.012);
}

// Clapeyron's theorem in the linear range: at equilibrium under a dead load f the strain energy is
// half the work f . u, so the potential energy is minus the strain energy.
TEST(DirectSimulation, SmallLoadEnergiesObeyClapeyron) {
    SimulationScene s = scenario_one();
    s.gravity *= 1e-4;
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    const double work = r.strain_energy - r.potential_energy;  // f . u
    ASSERT_GT(r.strain_energy, 0.0);
    EXPECT_NEAR(r.strain_energy / (0.5 * work), 1.0, 1e-4);
    EXPECT_NEAR(r.potential_energy / -r.strain_energy, 1.0, 1e-4);
}

// A co-rotational block held on its base and softer than its weight (rho g h = 98 Pa, E = 100
// Pa) finds an equilibrium with elements turned inside out: converged, but the result counts
// them and warns; the paper's beam has none and no warning.
TEST(DirectSimulation, AnEquilibriumWithInvertedElementsIsCountedAndWarned) {
    SimulationScene s;
    s.mesh = mesh::make_beam({4, 4, 3}, Vec3(0.02, 0.02, 0.01));
    s.material = fem::Material{100.0, 0.45, 1000.0};
    s.gravity = Vec3(0, 0, -9.81);
    s.fixed.push_back(HalfSpaceSelector{Vec3(0, 0, 0), Vec3(0, 0, 1)});
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_GT(r.inverted_elements, 0);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find(fmt::format("converged with {} of 108 elements inverted", r.inverted_elements)),
              std::string::npos) << r.warnings[0];
    const SimulationResult beam = run_simulation(scenario_one());
    EXPECT_EQ(beam.inverted_elements, 0);
    EXPECT_TRUE(beam.warnings.empty());
}

TEST(DirectSimulation, SelectorThatSelectsNothingIsAnError) {
    SimulationScene s = scenario_one();
    s.fixed.push_back(BoxSelector{Vec3(5, 5, 5), Vec3(6, 6, 6)});
    try {
        run_simulation(s);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("fixed[2]"), std::string::npos);
    }
}

// Nodal forces are loads like gravity: the fixed nodes carry their sum and the weight.
TEST(DirectSimulation, NodalForcesAreCarriedByTheFixedNodes) {
    SimulationScene s = scenario_one();
    s.nodal_forces = MatX3::Zero(s.mesh.num_nodes(), 3);
    Index mid = 0;  // the node nearest the middle of the top face
    (s.mesh.rest_positions.rowwise() - Vec3(0.005, 0.01, 0.03).transpose()).rowwise().squaredNorm().minCoeff(&mid);
    s.nodal_forces.row(mid) = Vec3(0.01, -0.02, 0.0).transpose();
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    const Vec3 load = Vec3(0.01, -0.02, 0.0) + Vec3(0.0, -r.total_weight, 0.0);
    EXPECT_LT((r.total_constraint_force + load).norm(), 1e-8 * load.norm());
    // The force pulls the node down beyond gravity's sag alone.
    const SimulationResult g = run_simulation(scenario_one());
    EXPECT_LT(r.displacement(mid, 1), g.displacement(mid, 1) - 1e-4);
    s.nodal_forces.resize(3, 3);
    EXPECT_THROW(run_simulation(s), Error);
}

// Fixed nodes given end positions go there: the beam's free end pulled to a point.
TEST(DirectSimulation, FixedNodesGoToTheirGivenPositions) {
    SimulationScene s = scenario_one();
    s.gravity.setZero();
    const std::vector<Index> end = select_nodes(HalfSpaceSelector{Vec3(0, 0, 0.06), Vec3(0, 0, -1)},
                                                s.mesh.rest_positions, 1e-9);
    s.fixed[1] = NodeIdSelector{end};
    MatX3 to(static_cast<Index>(end.size()), 3);
    for (size_t k = 0; k < end.size(); ++k)
        to.row(static_cast<Index>(k)) = s.mesh.rest_positions.row(end[k]) + Vec3(0.0, 0.004 + 1e-4 * static_cast<double>(k % 3), 0.001).transpose();
    s.fixed_positions = {MatX3(0, 3), to};
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    for (size_t k = 0; k < end.size(); ++k)
        EXPECT_LT((r.solve.positions.row(end[k]) - to.row(static_cast<Index>(k))).norm(), 1e-12);
    s.fixed_positions = {MatX3(0, 3), to.topRows(2)};  // not one row per node
    EXPECT_THROW(run_simulation(s), Error);
    s.fixed_positions = {to, MatX3(0, 3)};  // positions on a box selector
    EXPECT_THROW(run_simulation(s), Error);
}

// Started at its equilibrium, a scene converges there at once; started elsewhere, it gets there.
TEST(DirectSimulation, AStartAtTheEquilibriumConvergesAtOnce) {
    const SimulationResult truth = run_simulation(scenario_one());
    ASSERT_TRUE(truth.solve.converged);
    SimulationScene s = scenario_one();
    s.start_positions = truth.solve.positions;
    const SimulationResult r = run_simulation(s);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LE(r.total_iterations, 1);
    EXPECT_LT((r.solve.positions - truth.solve.positions).cwiseAbs().maxCoeff(), 1e-9);
    s.start_positions = s.mesh.rest_positions + 0.3 * truth.displacement;
    const SimulationResult from_near = run_simulation(s);
    ASSERT_TRUE(from_near.solve.converged);
    EXPECT_GT(from_near.total_iterations, 1);
    EXPECT_LT((from_near.solve.positions - truth.solve.positions).cwiseAbs().maxCoeff(), 1e-9);
    s.start_positions.row(3).x() = std::nan("");
    EXPECT_THROW(run_simulation(s), Error);
}

// Newton on the R K R^T tangent converges linearly (33 iterations on scenario 1, a factor of
// about 0.6 each). Held to 20, a scene's solve goes on where the residual falls steadily and
// would meet the tolerance within 20 more; a hard cap, or a tolerance further away, ends it.
TEST(DirectSimulation, ASteadilyConvergingSolveGetsTheIterationsItNeeds) {
    SimulationScene s = scenario_one();
    s.load_steps = 1;
    s.max_step_halvings = 0;
    const SimulationResult exact = run_simulation(s);
    ASSERT_TRUE(exact.solve.converged) << exact.solve.message;
    s.solver.tangent = fem::Tangent::RotatedLinear;
    s.solver.max_iterations = 20;
    ASSERT_TRUE(s.solver.extend_while_converging);  // the scenes' default
    const SimulationResult extended = run_simulation(s);
    ASSERT_TRUE(extended.solve.converged) << extended.solve.message;
    EXPECT_GT(extended.total_iterations, 20);
    EXPECT_LE(extended.total_iterations, 40);
    const double sag = exact.displacement.cwiseAbs().maxCoeff();
    EXPECT_LT((extended.solve.positions - exact.solve.positions).cwiseAbs().maxCoeff(), 1e-8 * sag);
    s.solver.extend_while_converging = false;
    const SimulationResult capped = run_simulation(s);
    EXPECT_FALSE(capped.solve.converged);
    EXPECT_NE(capped.solve.message.find("did not converge in 20 iterations"), std::string::npos) << capped.solve.message;
    // A tolerance that rate would not meet within 20 more iterations (the rounding floor of the
    // residual, 2e-13 N, about 22 away from 1.5e-8 N): the cap holds.
    s.solver.extend_while_converging = true;
    s.solver.relative_tolerance = 1e-22;
    const SimulationResult far = run_simulation(s);
    EXPECT_FALSE(far.solve.converged);
    EXPECT_NE(far.solve.message.find("did not converge in 20 iterations"), std::string::npos) << far.solve.message;
}

}  // namespace
}  // namespace bcid::simulation

#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace bcid::simulation

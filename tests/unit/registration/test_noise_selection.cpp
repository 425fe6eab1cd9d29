// noise_selection: plateau (issue 14's model-error floor). The plateau rule on sweeps made up
// here, and on the case it is for: scenario 1 at E = 20 kPa made by the St. Venant-Kirchhoff
// law and registered with the co-rotational one, whose error the target's own noise estimate
// cannot see.
#include <bcid/registration/registration.hpp>

#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

namespace bcid::registration {
namespace {

std::vector<NoiseSweepPoint> sweep(const std::vector<double>& force_sums) {
    std::vector<NoiseSweepPoint> out;
    double sigma = 1e-6;
    for (const double p : force_sums) {
        out.push_back({sigma, p, sigma, true});
        sigma *= 2.0;
    }
    return out;
}

TEST(NoiseSelection, ThePlateauStartsWhereTheKneesSlopeHasHalved) {
    // A steep fall (a doubling removes half the force), then 5 % per doubling: the level after
    // the knee, the first of the plateau.
    EXPECT_EQ(choose_plateau(sweep({1.0, 0.5, 0.475, 0.45, 0.43})), 1u);
    // The fall rises to its steepest at k = 2 and halves at k = 3.
    EXPECT_EQ(choose_plateau(sweep({1.0, 0.95, 0.8, 0.6, 0.57, 0.55})), 3u);
    // Steeper and steeper (no knee: a clean target, a right model): none.
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.99, 0.97, 0.93, 0.85, 0.7})));
    // A knee too shallow to count (2 % per doubling at most): none.
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.986, 0.98, 0.978, 0.977})));
    // A knee whose slope does not halve within the sweep: none yet.
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.5, 0.3, 0.2})));
    // Too few points, or a force sum that is not finite and positive: none.
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.5})));
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.5, std::nan(""), 0.45})));
    EXPECT_FALSE(choose_plateau(sweep({1.0, 0.5, 0.0, 0.45})));
}

TEST(NoiseSelection, OnlyTheFirstRunOfMetLevelsCountsAndLaterLevelsDoNotChangeTheChoice) {
    std::vector<NoiseSweepPoint> s = sweep({1.0, 0.5, 0.475, 0.45, 0.43});
    s[1].met = false;  // the passes could not meet sigma_1 after sigma_0: what follows says nothing
    EXPECT_FALSE(choose_plateau(s));
    // Leading levels too tight for the passes are skipped: the knee is found after them.
    std::vector<NoiseSweepPoint> tight = sweep({5.0, 1.0, 0.5, 0.475, 0.45});
    tight[0].met = false;
    EXPECT_EQ(choose_plateau(tight), 2u);
    // A choice made stays when the sweep goes on (the CLI stops the sweep there).
    const std::vector<double> p = {1.0, 0.95, 0.8, 0.6, 0.57, 0.55, 0.3, 0.1};
    for (size_t n = 5; n <= p.size(); ++n)
        EXPECT_EQ(choose_plateau(sweep(std::vector<double>(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(n)))), 3u)
            << n;
}

// Share of the identified force magnitude within 2 mm of the true fixed nodes (the end faces
// z = 0 and z = L of the structured beam: a node's nearest fixed node is on its end face).
double near_fixed(const RegistrationResult& r, const MatX3& X) {
    const double length = X.col(2).maxCoeff();
    double total = 0.0, near = 0.0;
    for (Index i = 0; i < X.rows(); ++i) {
        const double f = r.forces.force.row(i).norm();
        total += f;
        if (X(i, 2) <= 0.002 + 1e-12 || X(i, 2) >= length - 0.002 - 1e-12) near += f;
    }
    return near / total;
}

// Scenario 1 at E = 20 kPa under St. Venant-Kirchhoff, as a file holds it, to be registered with
// the co-rotational law.
RegistrationProblem model_error_problem(double& total_weight) {
    simulation::SimulationScene scene = simulation::paper_scenario_one();
    scene.material.young_modulus = 20e3;
    scene.material.law = fem::MaterialLaw::StVenantKirchhoff;
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    EXPECT_TRUE(truth.solve.converged) << truth.solve.message;
    RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth.solve.positions);
    p.target.positions = p.target.positions.cast<float>().cast<double>();  // as surface.stl holds it
    p.target_name = "target";
    p.material = scene.material;
    p.material.law = fem::MaterialLaw::Corotational;
    p.gravity = scene.gravity;
    total_weight = truth.total_weight;
    return p;
}

TEST(NoiseSelection, ThePlateauSeesTheModelsError) {
    double total_weight = 0.0;
    const RegistrationProblem p = model_error_problem(total_weight);
    RegistrationOptions discrepancy;
    discrepancy.identification = Identification::Regularised;
    RegistrationOptions plateau = discrepancy;
    plateau.noise_selection = NoiseSelection::Plateau;
    const RegistrationResult d = register_mesh(p, discrepancy);
    const RegistrationResult q = register_mesh(p, plateau);
    ASSERT_TRUE(d.solve.converged && q.solve.converged) << d.solve.message << " / " << q.solve.message;
    ASSERT_TRUE(d.regularised && q.regularised);
    for (const RegistrationResult* r : {&d, &q})
        EXPECT_LT((r->resultant - Vec3(0, total_weight, 0)).norm(), 1e-2 * total_weight);
    // Measured: the estimate 0.32 um and 85.5 % near the fixed nodes; the plateau at 1.3 um
    // (four times the estimate), 97.6 % (bench/RESULTS.md, model error). Issue 14's floor: 95 %.
    const double d_near = near_fixed(d, p.source.rest_positions), q_near = near_fixed(q, p.source.rest_positions);
    EXPECT_LT(d_near, 0.9);
    EXPECT_GE(q_near, 0.95);
    ASSERT_GE(q.noise_sweep_chosen, 1);
    EXPECT_EQ(q.regularised->noise_level, q.noise_sweep[static_cast<size_t>(q.noise_sweep_chosen)].noise_level);
    EXPECT_GT(q.regularised->noise_level, 2.0 * d.regularised->noise_level);
    EXPECT_TRUE(q.regularised->met);
    std::cout << "near the fixed nodes: discrepancy " << 100 * d_near << " % (sigma " << 1e6 * d.regularised->noise_level
              << " um), plateau " << 100 * q_near << " % (sigma " << 1e6 * q.regularised->noise_level << " um)\n";
}

// With a prior below p = 1 and the holds, the discrepancy loop oscillated at 0.65 um and ended the
// sweep there (87 % near the ends); the sweep takes p = 1 and the level it keeps is solved with
// the p asked for. Measured: 1.3 um, 99.5 %.
TEST(NoiseSelection, BelowPOneTheSweepIsConvexAndTheLevelKeptTakesThePrior) {
    double total_weight = 0.0;
    const RegistrationProblem p = model_error_problem(total_weight);
    RegistrationOptions o;
    o.identification = Identification::Regularised;
    o.noise_selection = NoiseSelection::Plateau;
    o.prior_exponent = 0.5;
    o.hold_unmoved = 1e-6;
    const RegistrationResult r = register_mesh(p, o);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    ASSERT_TRUE(r.regularised);
    EXPECT_LT((r.resultant - Vec3(0, total_weight, 0)).norm(), 1e-2 * total_weight);
    ASSERT_GE(r.noise_sweep_chosen, 1);
    EXPECT_EQ(r.regularised->noise_level, r.noise_sweep[static_cast<size_t>(r.noise_sweep_chosen)].noise_level);
    EXPECT_TRUE(r.regularised->met);
    EXPECT_GE(near_fixed(r, p.source.rest_positions), 0.95);
}

}  // namespace
}  // namespace bcid::registration

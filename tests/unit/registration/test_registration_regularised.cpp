// The regularised identification (issue 14): scenario 1's target with 10 um of Gaussian noise.
// Exact rows fit the noise with spurious forces along the beam; rows matched within the noise
// level (estimated from the target), forces sparse, keep them at the fixed ends.
#include <bcid/registration/registration.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace bcid::registration {
namespace registration_regularised_test {
namespace {

constexpr double kNoise = 1e-5;  // m

struct Outcome {
    RegistrationResult r;
    double far_force = 0.0;  // share of the identified force more than 3 mm from both fixed ends
    double max_von_mises_error = 0.0;
};

const simulation::SimulationResult& truth() {
    static const simulation::SimulationResult t = simulation::run_simulation(simulation::paper_scenario_one());
    return t;
}

Outcome run(const RegistrationOptions& options) {
    const simulation::SimulationScene scene = simulation::paper_scenario_one();
    RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth().solve.positions);
    std::mt19937 rng{0};
    std::normal_distribution<double> noise(0.0, kNoise);
    for (Index i = 0; i < p.target.positions.size(); ++i) p.target.positions.data()[i] += noise(rng);
    p.target_name = "noisy";
    p.material = scene.material;
    p.gravity = scene.gravity;
    Outcome o;
    o.r = register_mesh(p, options);
    EXPECT_TRUE(o.r.solve.converged) << o.r.solve.message;
    EXPECT_LT((o.r.resultant - Vec3(0, truth().total_weight, 0)).norm(), 1e-6 * truth().total_weight);
    const MatX3& X = scene.mesh.rest_positions;
    double total = 0.0, far = 0.0;
    for (Index i = 0; i < X.rows(); ++i) {
        const double f = o.r.forces.force.row(i).norm();
        total += f;
        if (X(i, 2) > 0.003 && X(i, 2) < 0.057) far += f;
    }
    o.far_force = far / total;
    const VecX& st = truth().von_mises.nodal;
    o.max_von_mises_error = ((o.r.von_mises.nodal - st).cwiseAbs().array() / st.array()).maxCoeff();
    return o;
}

TEST(RegistrationRegularised, NoiseDoesNotBecomeForces) {
    const Outcome exact = run({});
    RegistrationOptions options;
    options.identification = Identification::Regularised;  // noise level estimated
    const Outcome regularised = run(options);
    ASSERT_TRUE(regularised.r.regularised);
    const RegularisedReport& report = *regularised.r.regularised;
    // The estimate is within 25 % of the noise put in, and the discrepancy is met.
    EXPECT_NEAR(report.noise_level / kNoise, 1.0, 0.25);
    EXPECT_TRUE(report.met);
    EXPECT_NEAR(report.rms_distance / report.noise_level, 1.0, 0.05);
    // Measured: 31.9 % / 3.5 % of the force away from the ends (exact / regularised).
    EXPECT_GT(exact.far_force, 0.2);
    EXPECT_LT(regularised.far_force, 0.1);
    EXPECT_LT(regularised.max_von_mises_error, 0.25);
    std::cout << "far force: exact " << 100 * exact.far_force << " %, regularised " << 100 * regularised.far_force
              << " %; max von Mises error " << 100 * exact.max_von_mises_error << " % / "
              << 100 * regularised.max_von_mises_error << " %\n";
}

TEST(RegistrationRegularised, BadNoiseLevelIsRefused) {
    RegistrationOptions options;
    options.identification = Identification::Regularised;
    options.noise_level = 1.0;  // m, larger than the 6 cm beam
    EXPECT_THROW(run(options), Error);
}

}  // namespace
}  // namespace registration_regularised_test
}  // namespace bcid::registration

// The law matters: the paper's scenario 1 simulated under a hyperelastic law and registered
// with that law identifies the truth's forces and stresses; with the co-rotational law the same
// shape needs other forces (issue 14).
#include <bcid/registration/registration.hpp>

#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <iostream>

namespace bcid::registration {
namespace registration_laws_test {
namespace {

struct Outcome {
    double von_mises_error = 0.0;  // mean nodal relative error
    double far_force = 0.0;        // share of the identified force magnitude away from the ends
};

Outcome register_under(fem::MaterialLaw truth_law, fem::MaterialLaw model_law) {
    simulation::SimulationScene scene = simulation::paper_scenario_one();
    scene.material.law = truth_law;
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    EXPECT_TRUE(truth.solve.converged) << truth.solve.message;
    RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth.solve.positions);
    // The target as a file holds it (single precision, as surface.stl): on the FE surface itself
    // in double precision every target vertex coincides with an FE node, the approach ends by
    // cycling at a point set by rounding, and under a hyperelastic law the exact rows then end
    // in different equilibria on different BLAS kernels (von Mises error 1.1 % to 3.3 %:
    // bench/RESULTS.md, Determinism across CPUs). Rounded to floats it is 1.3 % on all of them.
    p.target.positions = p.target.positions.cast<float>().cast<double>();
    p.target_name = "target";
    p.material = scene.material;
    p.material.law = model_law;
    p.gravity = scene.gravity;
    const RegistrationResult r = register_mesh(p, {});
    EXPECT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LT((r.resultant - Vec3(0, truth.total_weight, 0)).norm(), 1e-6 * truth.total_weight);
    Outcome o;
    const VecX& st = truth.von_mises.nodal;
    o.von_mises_error = ((r.von_mises.nodal - st).cwiseAbs().array() / st.array()).mean();
    // The beam (6 cm long) is fixed at z = 0 and z = 0.06: force more than 3 mm from both is
    // spurious.
    const MatX3& X = scene.mesh.rest_positions;
    double total = 0.0, far = 0.0;
    for (Index i = 0; i < X.rows(); ++i) {
        const double f = r.forces.force.row(i).norm();
        total += f;
        if (X(i, 2) > 0.003 && X(i, 2) < 0.057) far += f;
    }
    o.far_force = far / total;
    return o;
}

TEST(RegistrationLaws, TheLawThatMadeTheShapeFindsItsForces) {
    for (const fem::MaterialLaw law : {fem::MaterialLaw::StVenantKirchhoff, fem::MaterialLaw::NeoHookean}) {
        const Outcome same = register_under(law, law);
        const Outcome other = register_under(law, fem::MaterialLaw::Corotational);
        // Measured (float target; OpenBLAS kernels Prescott, Haswell, Sandybridge, SkylakeX): 1.29 %
        // / 1.12 % von Mises error with the law, and 2.3 % / 2.1 % of the force away from the ends;
        // 18 % / 2.6 % with the co-rotational law and 45 % / 43 % of the force spread along the beam.
        EXPECT_LT(same.von_mises_error, 0.02) << fem::to_string(law);
        EXPECT_LT(same.far_force, 0.05) << fem::to_string(law);
        EXPECT_GT(other.far_force, 0.2) << fem::to_string(law);
        std::cout << fem::to_string(law) << ": von Mises error " << 100 * same.von_mises_error << " % (co-rotational "
                  << 100 * other.von_mises_error << " %), force away from the ends " << 100 * same.far_force
                  << " % (co-rotational " << 100 * other.far_force << " %)\n";
    }
}

}  // namespace
}  // namespace registration_laws_test
}  // namespace bcid::registration

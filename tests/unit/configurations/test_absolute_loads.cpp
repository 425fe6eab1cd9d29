#include <bcid/configurations/absolute_loads.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <gtest/gtest.h>

namespace bcid::configurations {
namespace {

// One node, outward normal +y; changes[i] = F_i - F_source, the source (configuration 0) first.
MatX3 one_node(const std::vector<Vec3>& forces_per_configuration) {
    std::vector<MatX3> changes;
    for (const Vec3& f : forces_per_configuration) {
        MatX3 c(1, 3);
        c.row(0) = (f - forces_per_configuration.front()).transpose();
        changes.push_back(c);
    }
    MatX3 normals(1, 3);
    normals << 0.0, 1.0, 0.0;
    return smallest_compressive_forces(changes, {0}, normals);
}

TEST(AbsoluteLoads, AContactOfTheSourceConfigurationOnlyIsFound) {
    const Vec3 push(0.0, -0.04, 0.0);  // inward: a contact
    EXPECT_LT((one_node({push, Vec3::Zero(), Vec3::Zero()}).row(0).transpose() - push).norm(), 1e-15);
    // With two configurations the other would pull if the source had none: the contact is the source's.
    EXPECT_LT((one_node({push, Vec3::Zero()}).row(0).transpose() - push).norm(), 1e-15);
    // Noisy releases still leave two configurations without a force.
    const MatX3 f = one_node({push, Vec3(0.002, 0.003, 0.0), Vec3(-0.002, 0.004, 0.001)});
    EXPECT_LT((f.row(0).transpose() - push).norm(), 0.005);
}

TEST(AbsoluteLoads, AContactOfAnotherConfigurationLeavesTheSourceFree) {
    const Vec3 push(0.0, -0.03, 0.0);
    EXPECT_EQ(one_node({Vec3::Zero(), push, Vec3::Zero()}).row(0).norm(), 0.0);
    EXPECT_EQ(one_node({Vec3::Zero(), Vec3::Zero(), push}).row(0).norm(), 0.0);
    // Changes with no pattern (a different force in each) are none of the source's.
    EXPECT_EQ(one_node({Vec3::Zero(), Vec3(0.01, -0.02, 0.0), Vec3(-0.02, -0.01, 0.01)}).row(0).norm(), 0.0);
}

// The balanced sparsest forces carry the weight and its moment exactly; with every
// configuration's change zero off two nodes, the others stay zero.
TEST(AbsoluteLoads, TheSparsestBalancedForcesCarryTheWeight) {
    const mesh::TetMesh beam = mesh::make_paper_beam();
    const MatX3& x = beam.rest_positions;
    const VecX masses = VecX::Constant(x.rows(), 0.006 / static_cast<double>(x.rows()));
    std::vector<Index> nodes;
    for (Index v = 0; v < x.rows(); ++v)
        if (x(v, 2) < 1e-9 || x(v, 2) > 0.06 - 1e-9) nodes.push_back(v);  // both end faces
    std::vector<MatX3> changes(3, MatX3::Zero(x.rows(), 3));
    changes[1].row(nodes[3]) = Vec3(0.01, 0.0, 0.0).transpose();
    changes[2].row(nodes.back()) = Vec3(0.0, -0.02, 0.0).transpose();
    const Vec3 g(0.0, -9.81, 0.0);
    int passes = 0;
    const MatX3 f = sparsest_absolute_forces(changes, nodes, x, masses, g, 60, &passes);
    EXPECT_GT(passes, 0);
    const Vec3 c = x.colwise().mean().transpose();
    Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
    for (Index v = 0; v < x.rows(); ++v) {
        force += f.row(v).transpose() + masses[v] * g;
        moment += (x.row(v).transpose() - c).cross(f.row(v).transpose() + masses[v] * g);
    }
    EXPECT_LT(force.norm(), 1e-12);
    EXPECT_LT(moment.norm(), 1e-14);
    for (Index v = 0; v < x.rows(); ++v) {
        if (x(v, 2) > 1e-9 && x(v, 2) < 0.06 - 1e-9) {
            EXPECT_EQ(f.row(v).norm(), 0.0);
        }
    }
}

// The forward solve from the rest shape under the truth's own loads gives the truth back.
TEST(AbsoluteLoads, TheForwardSolveFromTheTrueRestShapeGivesTheConfiguration) {
    simulation::SimulationScene s;
    s.mesh = mesh::make_paper_beam();
    s.material = fem::Material{200000.0, 0.45, 1000.0};
    s.gravity = Vec3(0.0, -9.81, 0.0);
    s.fixed.push_back(simulation::BoxSelector{Vec3(-1, -1, -1e-9), Vec3(1, 1, 1e-9)});
    const simulation::SimulationResult truth = simulation::run_simulation(s);
    ASSERT_TRUE(truth.solve.converged);
    const MatX3 y = forward_from_rest(s.mesh, s.mesh.rest_positions, s.material, s.gravity,
                                      MatX3::Zero(s.mesh.num_nodes(), 3), truth.solve.positions, truth.fixed_nodes);
    EXPECT_LT((y - truth.solve.positions).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AbsoluteLoads, OneConfigurationIsRefused) {
    registration::RegistrationProblem p;
    p.source = mesh::make_paper_beam();
    try {
        estimate_absolute_loads({p}, 0, {});
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("at least two configurations"), std::string::npos);
    }
}

}  // namespace
}  // namespace bcid::configurations

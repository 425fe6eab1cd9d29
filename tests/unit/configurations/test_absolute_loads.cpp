#include <bcid/configurations/absolute_loads.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

// forward(R) = A R + b row by row with A = diag(0.5, 0.8, 1.2): the fixed point R* solves
// A R* + b = target, which the iteration R <- R + w (target - forward(R)) reaches.
MatX3 affine(const MatX3& r) {
    MatX3 y = r;
    y.col(0) *= 0.5;
    y.col(1) *= 0.8;
    y.col(2) *= 1.2;
    return y.array() + 0.01;
}

TEST(RestShape, TheFixedPointReachesTheShapeThatTheForwardSolveTurnsIntoTheTarget) {
    MatX3 target(3, 3);
    target << 0.0, 0.1, 0.2, 0.3, -0.1, 0.05, 0.2, 0.2, -0.2;
    const RestShapeFixedPoint r = find_rest_shape(target, target, affine, 1e-12, 200);
    ASSERT_TRUE(r.converged) << r.residual;
    EXPECT_TRUE(r.failure.empty());
    EXPECT_LE((affine(r.rest) - target).rowwise().norm().maxCoeff(), 1e-12);
    EXPECT_EQ(r.residual, (affine(r.rest) - target).rowwise().norm().maxCoeff());
}

TEST(RestShape, AFirstForwardSolveThatFailsEndsWithItsMessageAndNoStep) {
    // Reading a failed solve's (empty) positions as a step crashed the liver's two configurations.
    MatX3 target = MatX3::Ones(4, 3);
    int calls = 0;
    const auto failing = [&](const MatX3&) -> MatX3 {
        ++calls;
        fail("Newton diverged at iteration 3");
    };
    const RestShapeFixedPoint r = find_rest_shape(target, target, failing, 1e-9, 60);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.failure.find("Newton diverged at iteration 3"), std::string::npos) << r.failure;
    EXPECT_EQ(r.rest, target);  // the start, untouched
    EXPECT_TRUE(std::isinf(r.residual));
}

TEST(RestShape, ShapesOfAnotherNodeCountAreRefused) {
    MatX3 target = MatX3::Ones(4, 3);
    EXPECT_THROW(find_rest_shape(target, MatX3::Ones(3, 3), affine, 1e-9, 10), Error);
    const auto short_map = [](const MatX3& r) -> MatX3 { return r.topRows(r.rows() - 1); };
    EXPECT_THROW(find_rest_shape(target, target, short_map, 1e-9, 10), Error);
}

TEST(RestShape, ALaterFailureHalvesTheStepFromTheLastGoodShape) {
    MatX3 target(2, 3);
    target << 0.1, 0.2, 0.3, -0.1, 0.0, 0.4;
    int calls = 0;
    const auto sometimes = [&](const MatX3& r) -> MatX3 {
        if (++calls == 2) fail("did not converge");  // the first full step fails
        return affine(r);
    };
    const RestShapeFixedPoint r = find_rest_shape(target, target, sometimes, 1e-12, 200);
    ASSERT_TRUE(r.converged);
    EXPECT_TRUE(r.failure.empty());
    EXPECT_LE((affine(r.rest) - target).rowwise().norm().maxCoeff(), 1e-12);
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

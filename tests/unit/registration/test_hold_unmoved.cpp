// hold_unmoved: FE surface nodes that the target shows where they were at rest are held in all
// three directions. On the paper's scenario 1 the fixed end faces are found exactly, and their
// shear, which sliding rows along face normals cannot carry, comes back face by face.
#include <bcid/registration/registration.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::registration {
namespace hold_unmoved_test {
namespace {

const simulation::SimulationScene& scene() {
    static const simulation::SimulationScene s = simulation::paper_scenario_one();
    return s;
}

const simulation::SimulationResult& truth() {
    static const simulation::SimulationResult t = simulation::run_simulation(scene());
    return t;
}

RegistrationProblem problem() {
    RegistrationProblem p;
    p.source = scene().mesh;
    p.target = mesh::extract_boundary(scene().mesh.tets, scene().mesh.num_nodes()).compact(truth().solve.positions);
    p.target_name = "truth";
    p.material = scene().material;
    p.gravity = scene().gravity;
    return p;
}

struct Scores {
    double mean = 0.0, max = 0.0;        // nodal von Mises relative errors
    double shear_error[2] = {0.0, 0.0};  // |F_y(face) - F_y,true(face)| / |F_y,true(face)|, z = 0 and z = L
};

Scores score(const RegistrationResult& r) {
    const VecX& st = truth().von_mises.nodal;
    const VecX e = (r.von_mises.nodal - st).cwiseAbs().array() / st.array();
    Scores s{e.mean(), e.maxCoeff()};
    const MatX3& X = scene().mesh.rest_positions;
    const double length = X.col(2).maxCoeff();
    for (int k = 0; k < 2; ++k) {
        double identified = 0.0, true_force = 0.0;
        for (Index i = 0; i < X.rows(); ++i)
            if (std::abs(X(i, 2) - k * length) < 1e-9) {
                identified += r.solve.constraint_forces(i, 1);
                true_force += truth().constraint_force(i, 1);
            }
        s.shear_error[k] = std::abs(identified - true_force) / std::abs(true_force);
    }
    return s;
}

std::vector<Index> truth_fixed_nodes() {
    std::vector<Index> fixed;
    for (Index i = 0; i < truth().constraint_kind.size(); ++i)
        if (truth().constraint_kind[i] == static_cast<int>(simulation::NodeConstraintKind::Fixed)) fixed.push_back(i);
    return fixed;
}

TEST(HoldUnmoved, FindsTheFixedFacesAndRecoversTheirShear) {
    RegistrationOptions options;
    options.hold_unmoved = 1e-6;
    const RegistrationResult r = register_mesh(problem(), options);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    std::vector<Index> held = r.held_nodes;
    std::sort(held.begin(), held.end());
    EXPECT_EQ(held, truth_fixed_nodes());
    EXPECT_GT(r.held_dropped_points, 0);
    const Scores s = score(r);
    // The holds are the truth's boundary conditions: the rest of the surface carries nothing.
    EXPECT_LT(s.mean, 1e-4);
    EXPECT_LT(s.max, 1e-3);
    EXPECT_LT(s.shear_error[0], 1e-4);
    EXPECT_LT(s.shear_error[1], 1e-4);
    EXPECT_LT((r.resultant - Vec3(0, truth().total_weight, 0)).norm(), 1e-9 * truth().total_weight);

    // Without it, the sliding rows' limit (15 % max error, the shear carried elsewhere).
    const RegistrationResult plain = register_mesh(problem(), {});
    ASSERT_TRUE(plain.solve.converged);
    EXPECT_TRUE(plain.held_nodes.empty());
    EXPECT_GT(score(plain).max, 0.1);
}

// Issue 14's floor for the regularised mode on clean scenario 1: mean <= 0.5 %, max <= 10 %, each
// fixed face's shear reaction within 10 % of the truth's. The passes hold the held nodes rigidly
// (outside the prior): they stay where they were at rest to rounding, and the figures come to the
// exact holds' (reweighted as points until stop 31, they moved by about the noise level and left
// 0.36 % / 1.9 % mean / max error and 0.5 % off each face's shear).
TEST(HoldUnmoved, RegularisedMeetsTheCleanScenarioFloorWithRigidHolds) {
    RegistrationOptions options;
    options.hold_unmoved = 1e-6;
    options.identification = Identification::Regularised;
    const RegistrationResult r = register_mesh(problem(), options);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    ASSERT_TRUE(r.regularised.has_value());
    ASSERT_GT(r.regularised->passes, 0);
    ASSERT_TRUE(r.regularised->fallback.empty()) << r.regularised->fallback;
    std::vector<Index> held = r.held_nodes;
    std::sort(held.begin(), held.end());
    ASSERT_EQ(held, truth_fixed_nodes());
    EXPECT_FALSE(r.exact_rows_held);  // the sliding exact rows converged: the passes start there
    // The holds explain the target: the fit stays below the noise however loose the rows, and the
    // passes end there instead of raising alpha to their cap.
    EXPECT_TRUE(r.regularised->below_noise);
    EXPECT_FALSE(r.regularised->met);
    EXPECT_LE(r.regularised->passes, 4);
    double moved = 0.0;
    for (const Index v : r.held_nodes) moved = std::max(moved, r.displacement.row(v).norm());
    EXPECT_LT(moved, 1e-3 * r.regularised->noise_level);
    const Scores s = score(r);
    EXPECT_LT(s.mean, 1e-3);  // the floor: 0.5 %
    EXPECT_LT(s.max, 0.01);   // 10 %
    EXPECT_LT(s.shear_error[0], 0.01);  // 10 %
    EXPECT_LT(s.shear_error[1], 0.01);
}

// When the regularised identification's exact rows do not converge without the holds (they slide
// the held nodes), the exact rows run again with the holds from the start and the passes follow.
// Scenario 1 at a tenth of its stiffness (500 Pa, 8 mm of sag on a 6 cm beam): sliding from rest
// the approach does not settle (without the stiffness continuation; with it the exact rows
// diverge after 38 s), held it converges in a second.
TEST(HoldUnmoved, RegularisedExactRowsTakeTheHoldsWhenTheyFailWithout) {
    simulation::SimulationScene soft = scene();
    soft.material.young_modulus = 500.0;
    const simulation::SimulationResult sagged = simulation::run_simulation(soft);
    ASSERT_TRUE(sagged.solve.converged) << sagged.solve.message;
    RegistrationProblem p = problem();
    p.material = soft.material;
    p.target = mesh::extract_boundary(soft.mesh.tets, soft.mesh.num_nodes()).compact(sagged.solve.positions);
    RegistrationOptions options;
    options.hold_unmoved = 1e-6;
    options.stiffness_decades = 0.0;
    options.rigid_start = false;
    options.identification = Identification::Regularised;
    const RegistrationResult r = register_mesh(p, options);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    ASSERT_TRUE(r.regularised.has_value());
    ASSERT_TRUE(r.regularised->fallback.empty()) << r.regularised->fallback;
    EXPECT_TRUE(r.exact_rows_held);  // the sliding exact rows failed first
    std::vector<Index> held = r.held_nodes;
    std::sort(held.begin(), held.end());
    ASSERT_EQ(held, truth_fixed_nodes());
    double moved = 0.0;
    for (const Index v : held) moved = std::max(moved, r.displacement.row(v).norm());
    EXPECT_LT(moved, 1e-3 * r.regularised->noise_level);
    const VecX e = (r.von_mises.nodal - sagged.von_mises.nodal).cwiseAbs().array() / sagged.von_mises.nodal.array();
    EXPECT_LT(e.mean(), 0.05);
}

// Nodes known to be held (RegistrationProblem::held_nodes, as the absolute loads pass their held
// support) are held as the ones hold_unmoved finds: the truth's fixed faces give its figures.
TEST(HoldUnmoved, KnownHeldNodesAreHeldAsTheFoundOnes) {
    RegistrationProblem known = problem();
    known.held_nodes = truth_fixed_nodes();
    const RegistrationResult r = register_mesh(known, {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_EQ(r.held_nodes, truth_fixed_nodes());
    const Scores s = score(r);
    EXPECT_LT(s.max, 1e-3);
    EXPECT_LT(s.shear_error[0], 1e-4);
    EXPECT_LT(s.shear_error[1], 1e-4);
    // A node that is not the source's, or with align: refused.
    RegistrationProblem outside = problem();
    outside.held_nodes = {0, outside.source.num_nodes()};
    EXPECT_THROW(register_mesh(outside, {}), Error);
    RegistrationOptions aligned;
    aligned.align = true;
    EXPECT_THROW(register_mesh(known, aligned), Error);
}

// A registration started where an earlier one ended (RegistrationProblem::start_positions, as
// the absolute loads start each pass where the last ended) ends where it did, in fewer Newton
// iterations; start positions of another node count, or not finite, are refused.
TEST(HoldUnmoved, StartPositionsStartTheRegistrationThere) {
    RegistrationProblem known = problem();
    known.held_nodes = truth_fixed_nodes();
    const RegistrationResult first = register_mesh(known, {});
    ASSERT_TRUE(first.solve.converged) << first.solve.message;
    RegistrationProblem again = known;
    again.start_positions = first.solve.positions;
    const RegistrationResult second = register_mesh(again, {});
    ASSERT_TRUE(second.solve.converged) << second.solve.message;
    EXPECT_FALSE(first.given_start);
    EXPECT_TRUE(second.given_start);  // summary.json's approach.start: "given", not "rest"
    EXPECT_FALSE(second.from_unheld);
    const double size = (known.source.rest_positions.colwise().maxCoeff() -
                         known.source.rest_positions.colwise().minCoeff()).norm();
    EXPECT_LT((second.solve.positions - first.solve.positions).cwiseAbs().maxCoeff(), 1e-9 * size);
    EXPECT_LT(second.approach_iterations + second.solve.iterations, first.approach_iterations + first.solve.iterations)
        << first.approach_iterations << " + " << first.solve.iterations << " vs " << second.approach_iterations << " + "
        << second.solve.iterations;
    RegistrationProblem short_start = known;
    short_start.start_positions = first.solve.positions.topRows(first.solve.positions.rows() - 1);
    EXPECT_THROW(register_mesh(short_start, {}), Error);
    RegistrationProblem nan_start = again;
    nan_start.start_positions(3, 1) = std::nan("");
    EXPECT_THROW(register_mesh(nan_start, {}), Error);
}

TEST(HoldUnmoved, BadUseIsRefused) {
    RegistrationOptions negative;
    negative.hold_unmoved = -1e-6;
    EXPECT_THROW(register_mesh(problem(), negative), Error);
    RegistrationOptions aligned;
    aligned.hold_unmoved = 1e-6;
    aligned.align = true;
    EXPECT_THROW(register_mesh(problem(), aligned), Error);
    RegistrationProblem cloud = problem();
    cloud.target.faces.resize(0, 3);
    RegistrationOptions on_cloud;
    on_cloud.hold_unmoved = 1e-6;
    EXPECT_THROW(register_mesh(cloud, on_cloud), Error);
}

}  // namespace
}  // namespace hold_unmoved_test
}  // namespace bcid::registration

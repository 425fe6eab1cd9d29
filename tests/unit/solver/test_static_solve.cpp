#include <bcid/solver/static_solve.hpp>

#include <bcid/constraints/constraint_solver.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/constraints/fixed_constraints.hpp>

#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <iostream>

#include "support/tiny_meshes.hpp"

namespace bcid::solver {
using constraints::FixedNodes;
using constraints::fixed_node_constraints;

namespace {

constexpr double kPatchTol = 1e-10;
const fem::Material kMaterial{5000.0, 0.45, 1000.0};

FixedNodes fix_where(const MatX3& X, const std::function<bool(const Vec3&)>& pred) {
    FixedNodes f;
    for (Index i = 0; i < X.rows(); ++i)
        if (pred(X.row(i))) f.nodes.push_back(i);
    f.targets.resize(static_cast<Index>(f.nodes.size()), 3);
    for (size_t k = 0; k < f.nodes.size(); ++k) f.targets.row(static_cast<Index>(k)) = X.row(f.nodes[k]);
    return f;
}

TEST(StaticSolve, PatchTestReproducesAnAffineFieldInside) {
    const mesh::TetMesh m = mesh::make_beam({4, 4, 5}, Vec3(0.01, 0.01, 0.015));
    const fem::CorotationalModel model(m, kMaterial);
    Mat3 A;
    A << 1.01, 0.003, -0.002, 0.001, 0.995, 0.004, -0.003, 0.002, 1.02;
    const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const Vec3 b(0.001, -0.002, 0.0005);
    const mesh::BoundarySurface boundary = mesh::extract_boundary(m.tets, m.num_nodes());
    FixedNodes fixed;
    for (Index k = 0; k < boundary.nodes.size(); ++k) fixed.nodes.push_back(boundary.nodes[k]);
    fixed.targets.resize(boundary.nodes.size(), 3);
    for (Index k = 0; k < boundary.nodes.size(); ++k)
        fixed.targets.row(k) = (R * A * m.rest_positions.row(boundary.nodes[k]).transpose() + b).transpose();
    ASSERT_LT(static_cast<Index>(fixed.nodes.size()), m.num_nodes());  // there are interior nodes
    StaticOptions opt;
    const StaticResult r = solve_static(model, VecX::Zero(model.num_dofs()),
                                        [&](const MatX3& x, const VecX&) { return fixed_node_constraints(fixed, x); }, opt);
    ASSERT_TRUE(r.converged) << r.message;
    double worst = 0.0;
    for (Index i = 0; i < m.num_nodes(); ++i) {
        const Vec3 expected = R * A * m.rest_positions.row(i).transpose() + b;
        worst = std::max(worst, (r.positions.row(i).transpose() - expected).norm());
    }
    EXPECT_LT(worst, kPatchTol * 0.01);  // relative to the 1 cm size
}

struct BeamCase {
    mesh::TetMesh mesh;
    FixedNodes fixed;
};

BeamCase clamped_beam(const std::array<int, 3>& nodes, const Vec3& size, bool both_ends) {
    BeamCase c{mesh::make_beam(nodes, size), {}};
    const double L = size.z();
    c.fixed = fix_where(c.mesh.rest_positions, [&](const Vec3& x) {
        return x.z() < 1e-9 * L || (both_ends && x.z() > L * (1 - 1e-9));
    });
    return c;
}

StaticResult solve_beam(const BeamCase& c, const fem::Material& mat, const Vec3& g, fem::Tangent tangent) {
    const fem::CorotationalModel model(c.mesh, mat);
    StaticOptions opt;
    opt.tangent = tangent;
    opt.max_iterations = 100;
    return solve_static(model, model.gravity_forces(g),
                        [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); }, opt);
}

TEST(StaticSolve, ScenarioOneReactionsCarryTheWeight) {
    const BeamCase c = clamped_beam({6, 6, 30}, Vec3(0.01, 0.01, 0.06), true);
    const StaticResult r = solve_beam(c, kMaterial, Vec3(0, -9.81, 0), fem::Tangent::Consistent);
    ASSERT_TRUE(r.converged) << r.message;
    const double weight = kMaterial.density * 6e-6 * 9.81;
    const Vec3 total = r.constraint_forces.colwise().sum();
    EXPECT_LT(std::abs(total.y() - weight) / weight, 1e-8);
    EXPECT_LT(std::abs(total.x()) / weight, 1e-8);
    EXPECT_LT(std::abs(total.z()) / weight, 1e-8);
    EXPECT_LE(r.residual, 1e-10 * r.load);
    // Only fixed nodes carry constraint force.
    for (Index i = 0; i < c.mesh.num_nodes(); ++i) {
        const double z = c.mesh.rest_positions(i, 2);
        if (z > 1e-9 && z < 0.06 - 1e-9) {
            EXPECT_EQ(r.constraint_forces.row(i).norm(), 0.0);
        }
    }
}

// Near convergence the last factorisation preconditions conjugate gradients instead of a new
// one (StaticOptions::reuse_factor_below): the same Newton iterations, the same equilibrium and
// reactions as factorising every step, and it is used for the last steps.
TEST(StaticSolve, ReusedFactorisationKeepsNewtonsIterationsAndItsEquilibrium) {
    const BeamCase c = clamped_beam({6, 6, 30}, Vec3(0.01, 0.01, 0.06), true);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    const auto rows = [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); };
    const VecX g = model.gravity_forces(Vec3(0, -9.81, 0));
    StaticOptions every_step;
    every_step.reuse_factor_below = 0.0;
    const StaticResult fresh = solve_static(model, g, rows, every_step);
    const StaticResult reused = solve_static(model, g, rows, StaticOptions{});
    ASSERT_TRUE(fresh.converged) << fresh.message;
    ASSERT_TRUE(reused.converged) << reused.message;
    EXPECT_EQ(reused.iterations, fresh.iterations);
    Index reuses = 0;
    for (const IterationRecord& h : fresh.history) EXPECT_EQ(h.reused_factor_iterations, 0);
    for (const IterationRecord& h : reused.history) reuses += h.reused_factor_iterations > 0 ? 1 : 0;
    EXPECT_GE(reuses, 2);
    ASSERT_GE(reused.history.size(), 2U);  // the last record is the converged state, without a step
    EXPECT_GT(reused.history[reused.history.size() - 2].reused_factor_iterations, 0);  // the last step
    const double sag = (fresh.positions - c.mesh.rest_positions).cwiseAbs().maxCoeff();
    EXPECT_LT((reused.positions - fresh.positions).cwiseAbs().maxCoeff(), 1e-10 * sag);
    const double weight = kMaterial.density * 6e-6 * 9.81;
    EXPECT_LT((reused.constraint_forces - fresh.constraint_forces).cwiseAbs().maxCoeff(), 1e-9 * weight);
}

// The measure failed solves are compared by: residual over load scale, the residual where there is
// no scale, and infinity for a residual that is not finite (a diverged solve is never the closest).
TEST(StaticSolve, RelativeResidualComparesFailedSolves) {
    StaticResult r;
    r.residual = 2e-3;
    r.load = 4.0;
    EXPECT_DOUBLE_EQ(relative_residual(r), 5e-4);
    r.load = 0.0;
    EXPECT_DOUBLE_EQ(relative_residual(r), 2e-3);
    r.residual = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(relative_residual(r), std::numeric_limits<double>::infinity());
    r.load = 1.0;
    r.residual = std::numeric_limits<double>::infinity();
    EXPECT_EQ(relative_residual(r), std::numeric_limits<double>::infinity());
}

// Damped steps (max_step_fraction): no node moves by more than the cap in one step, the solve
// takes more iterations and ends at the same equilibrium as full steps; with the cap, a step of
// many body sizes is shortened rather than called divergence (the next test's case converges).
TEST(StaticSolve, DampedStepsReachTheSameEquilibrium) {
    const BeamCase c = clamped_beam({4, 4, 16}, Vec3(0.01, 0.01, 0.06), true);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    const auto rows = [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); };
    const VecX g = model.gravity_forces(Vec3(0, -9.81, 0));
    const StaticResult full = solve_static(model, g, rows, StaticOptions{});
    ASSERT_TRUE(full.converged) << full.message;
    StaticOptions damped_options;
    damped_options.max_step_fraction = 0.002;  // 0.12 mm on a diagonal of 6.2 cm
    damped_options.max_iterations = 200;
    const StaticResult damped = solve_static(model, g, rows, damped_options);
    ASSERT_TRUE(damped.converged) << damped.message;
    const double cap = 0.002 * bounding_box_diagonal(c.mesh.rest_positions);
    const double sag = (full.positions - c.mesh.rest_positions).cwiseAbs().maxCoeff();
    ASSERT_GT(sag, 5.0 * cap);  // the cap binds
    EXPECT_GT(damped.iterations, full.iterations);
    // Each step's motion is the cap at most (the history records the full steps before damping).
    Index shortened = 0;
    for (const IterationRecord& h : damped.history) shortened += h.step > cap * (1.0 + 1e-12) ? 1 : 0;
    EXPECT_GE(shortened, 3);
    EXPECT_LT((damped.positions - full.positions).cwiseAbs().maxCoeff(), 1e-9 * sag);

    BeamCase far = clamped_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.06), false);
    far.fixed.targets.col(0).array() += 1.0;  // 16 diagonals away
    const fem::CorotationalModel far_model(far.mesh, kMaterial);
    const auto far_rows = [&](const MatX3& x, const VecX&) { return fixed_node_constraints(far.fixed, x); };
    StaticOptions capped;
    capped.max_step_fraction = 1.0;
    capped.max_iterations = 100;
    const StaticResult moved = solve_static(far_model, far_model.gravity_forces(Vec3(0, -9.81, 0)), far_rows, capped);
    EXPECT_TRUE(moved.converged) << moved.message;
    EXPECT_EQ(solve_static(far_model, far_model.gravity_forces(Vec3(0, -9.81, 0)), far_rows, StaticOptions{})
                  .message.find("Newton diverged"),
              0u);
}

// A Newton step that moves a node by more than ten body diagonals (here asked for by rows that
// put the fixed nodes 100 m away) stops the solve as diverged, naming the step, rather than
// iterating on to overflow.
TEST(StaticSolve, StepOfManyBodySizesIsReportedAsDivergence) {
    BeamCase c = clamped_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.06), false);
    c.fixed.targets.col(0).array() += 100.0;
    const StaticResult r = solve_beam(c, kMaterial, Vec3(0, -9.81, 0), fem::Tangent::Consistent);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.message.find("diverged at iteration 0"), std::string::npos) << r.message;
    EXPECT_EQ(r.iterations, 0);
}

// Initial positions of another node count, or not finite, are refused before any step.
TEST(StaticSolve, InitialPositionsOfAnotherShapeAreRefused) {
    const BeamCase c = clamped_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.06), false);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    const auto rows = [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); };
    const VecX g = model.gravity_forces(Vec3(0, -9.81, 0));
    const MatX3& X = model.rest_positions();
    EXPECT_THROW(solve_static(model, g, rows, {}, {}, MatX3(X.topRows(X.rows() - 1))), Error);
    MatX3 nan = X;
    nan(2, 1) = std::nan("");
    EXPECT_THROW(solve_static(model, g, rows, {}, {}, nan), Error);
    EXPECT_TRUE(solve_static(model, g, rows, {}, {}, X).converged);  // the rest positions given
}

// The result's strain energy is the model's at the displacements it returns, to the bit, whether
// the solve converged or stopped, and so are its element stresses when it converged (a direct
// simulation reports both without evaluating the model again).
TEST(StaticSolve, ResultsEnergyAndStressesAreTheModelsAtItsDisplacements) {
    const BeamCase c = clamped_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.06), false);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    const auto rows = [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); };
    const VecX g = model.gravity_forces(Vec3(0, -9.81, 0));
    StaticOptions stopped;
    Index calls = 0;
    stopped.stop = [&]() { return ++calls == 2; };
    for (const StaticOptions& opt : {StaticOptions{}, stopped}) {
        const StaticResult r = solve_static(model, g, rows, opt);
        const double energy = model.evaluate(r.displacements, fem::Tangent::Consistent, false).strain_energy;
        EXPECT_GT(energy, 0.0);
        EXPECT_EQ(r.strain_energy, energy) << (r.converged ? "converged" : r.message);
        // Converged, the element stresses come from the last forces' pass, unconverged none.
        if (r.converged) EXPECT_TRUE(r.element_von_mises == model.von_mises_stress(r.displacements).element);
        else EXPECT_EQ(r.element_von_mises.size(), 0);
    }
}

// The sum of a matrix's rows is taken in row order, the same double wherever it is stored: a Vec3
// at an 8-byte offset from a 16-byte boundary gets what an aligned one gets.
TEST(SumOfRows, IsTheRowOrderSumWhereverTheResultLies) {
    MatX3 m(1001, 3);
    for (Index i = 0; i < m.rows(); ++i)
        for (int a = 0; a < 3; ++a) m(i, a) = std::sin(1.7 * static_cast<double>(i) + a) * std::pow(10.0, (i % 7) - 3);
    Vec3 expected = Vec3::Zero();
    for (Index i = 0; i < m.rows(); ++i) expected += m.row(i).transpose();
    alignas(16) double storage[7];
    for (const int offset : {0, 1}) {
        Eigen::Map<Vec3> total(storage + offset);
        total = sum_of_rows(m);
        for (int a = 0; a < 3; ++a) EXPECT_EQ(total[a], expected[a]) << "offset " << offset << ", axis " << a;
    }
}

// A caller's stopping rule ends the solve where it says, unconverged, with the message "stopped".
TEST(StaticSolve, StopRuleEndsTheSolveWhereItSays) {
    const BeamCase c = clamped_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.06), false);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    StaticOptions opt;
    Index calls = 0;
    opt.stop = [&]() { return ++calls == 3; };  // asked once per iteration, after its rows
    const StaticResult r = solve_static(model, model.gravity_forces(Vec3(0, -9.81, 0)),
                                        [&](const MatX3& x, const VecX&) { return fixed_node_constraints(c.fixed, x); }, opt);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.message, "stopped");
    EXPECT_EQ(r.iterations, 2);
    EXPECT_EQ(calls, 3);
}

TEST(StaticSolve, ConsistentTangentConvergesQuadraticallyAndRkrOnlyLinearly) {
    // A cantilever whose tip sags by about 7 % of its length: rotations matter.
    const BeamCase c = clamped_beam({4, 4, 16}, Vec3(0.01, 0.01, 0.06), false);
    const Vec3 g(0, -0.25, 0);
    const StaticResult exact = solve_beam(c, kMaterial, g, fem::Tangent::Consistent);
    const StaticResult rkr = solve_beam(c, kMaterial, g, fem::Tangent::RotatedLinear);
    ASSERT_TRUE(exact.converged) << exact.message;
    ASSERT_TRUE(rkr.converged) << rkr.message;
    std::cout << "iterations: consistent " << exact.iterations << ", R K R^T " << rkr.iterations << "\n";
    for (const auto& h : exact.history) std::cout << "  consistent residual/load " << h.residual / exact.load << "\n";
    EXPECT_LT(exact.iterations, rkr.iterations);
    // Quadratic: once in the asymptotic range, each relative residual is at most ~ the square of
    // the previous one (times a constant).
    const auto& hist = exact.history;
    ASSERT_GE(hist.size(), 3u);
    const size_t n = hist.size();
    const double e1 = hist[n - 2].residual / exact.load, e2 = hist[n - 1].residual / exact.load;
    EXPECT_LT(e2, 10.0 * e1 * e1 + 1e-13) << "e1 " << e1 << " e2 " << e2;
    // Linear: R K R^T reduces the residual by a roughly constant factor.
    const auto& hr = rkr.history;
    const double ratio = hr[hr.size() - 2].residual / hr[hr.size() - 3].residual;
    EXPECT_GT(ratio, 1e-3);
    // Both reach the same equilibrium.
    EXPECT_LT((exact.positions - rkr.positions).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_GT(-(exact.positions - c.mesh.rest_positions).col(1).minCoeff(), 0.004);
}

TEST(StaticSolve, SmallLoadsMatchTheLinearSolution) {
    const BeamCase c = clamped_beam({4, 4, 16}, Vec3(0.01, 0.01, 0.06), false);
    const fem::CorotationalModel model(c.mesh, kMaterial);
    const Vec3 g(0, -9.81e-4, 0);  // deflection ~ 1e-4 of the length
    const StaticResult nonlinear = solve_beam(c, kMaterial, g, fem::Tangent::Consistent);
    ASSERT_TRUE(nonlinear.converged);
    linalg::SparseSolver solver;
    SparseMatrix K = model.linear_stiffness();
    const constraints::ConstrainedStep lin = constraints::constrained_step(
        K, model.gravity_forces(g), fixed_node_constraints(c.fixed, c.mesh.rest_positions), solver);
    ASSERT_TRUE(lin.factor.success);
    const VecX du = flat(nonlinear.positions) - flat(c.mesh.rest_positions);
    const double rel = (du - lin.dx).cwiseAbs().maxCoeff() / lin.dx.cwiseAbs().maxCoeff();
    std::cout << "corotational vs linear, relative difference " << rel << "\n";
    EXPECT_LT(rel, 1e-3);
    EXPECT_GT(lin.dx.cwiseAbs().maxCoeff(), 0.0);
}

// Euler-Bernoulli: cantilever tip deflection w L^4 / (8 E I), clamped-clamped midspan w L^4 /
// (384 E I), w = rho g A. At L/h = 10 shear adds (Timoshenko, kappa = 5/6) a fraction
// 2 (1 + nu) / (3 kappa) (h/L)^2 (cantilever) or 8 (1 + nu) / kappa (h/L)^2 (clamped-clamped).
// Linear tets are stiff in bending: the FE deflection rises towards that limit under refinement.
TEST(StaticSolve, BeamsConvergeTowardsEulerBernoulliUnderRefinement) {
    const double h = 0.01, L = 0.1;
    const fem::Material mat{1e6, 0.0, 1000.0};
    const double g = 9.81e-2;
    const double w = mat.density * g * h * h;
    const double EI = mat.young_modulus * h * h * h * h / 12.0;
    const double kappa = 5.0 / 6.0, nu = mat.poisson_ratio, slender = (h / L) * (h / L);
    for (const bool both : {false, true}) {
        const double euler_bernoulli = both ? w * std::pow(L, 4) / (384 * EI) : w * std::pow(L, 4) / (8 * EI);
        const double shear = both ? 8 * (1 + nu) / kappa * slender : 2 * (1 + nu) / (3 * kappa) * slender;
        const double timoshenko = euler_bernoulli * (1 + shear);
        double previous_error = 1.0;
        for (const int n : {2, 3, 5, 7}) {
            const BeamCase c = clamped_beam({n, n, 10 * (n - 1) + 1}, Vec3(h, h, L), both);
            const StaticResult r = solve_beam(c, mat, Vec3(0, -g, 0), fem::Tangent::Consistent);
            ASSERT_TRUE(r.converged) << r.message;
            // Mean deflection of the cross-section at the tip (cantilever) or midspan.
            const double z_probe = both ? L / 2 : L;
            double sum = 0.0;
            int count = 0;
            for (Index i = 0; i < c.mesh.num_nodes(); ++i)
                if (std::abs(c.mesh.rest_positions(i, 2) - z_probe) < 1e-9) {
                    sum += r.positions(i, 1) - c.mesh.rest_positions(i, 1);
                    ++count;
                }
            const double deflection = -sum / count;
            std::cout << (both ? "clamped-clamped" : "cantilever") << ", " << n
                      << " nodes across: FE / Euler-Bernoulli = " << deflection / euler_bernoulli
                      << ", FE / Timoshenko = " << deflection / timoshenko << "\n";
            const double error = std::abs(1.0 - deflection / timoshenko);
            EXPECT_LT(error, previous_error);
            previous_error = error;
        }
        EXPECT_LT(previous_error, 0.1);
    }
}

}  // namespace
}  // namespace bcid::solver

namespace bcid::solver {
namespace {

// A 2 x 2 x 1 cm block held on its base, far softer than its weight (rho g h = 98 Pa against
// E = 35 Pa). Its first Newton step (the linear solution, the same for every law at rest) takes
// elements through zero volume, where the neo-Hookean energy is infinite: the step is halved
// until none inverts, and the solve converges without a load ramp, with no element inverted.
// (With full steps the second iteration's forces are not finite and the solve fails.)
struct SoftBlock {
    mesh::TetMesh mesh = mesh::make_beam({4, 4, 3}, Vec3(0.02, 0.02, 0.01));
    FixedNodes base = fix_where(mesh.rest_positions, [](const Vec3& x) { return x.z() < 1e-12; });
    fem::Material material{35.0, 0.45, 1000.0};
    [[nodiscard]] ConstraintFunction rows() const {
        return [this](const MatX3& x, const VecX&) { return fixed_node_constraints(base, x); };
    }
    /// One Newton iteration from rest under gravity (the linear step, for any law).
    [[nodiscard]] StaticResult first_step(const fem::CorotationalModel& model, bool keep_from_inverting) const {
        StaticOptions one;
        one.max_iterations = 1;
        one.keep_from_inverting = keep_from_inverting;
        return solve_static(model, model.gravity_forces(Vec3(0, 0, -9.81)), rows(), one);
    }
};

TEST(StaticSolve, NeoHookeanStepsThatWouldInvertAnElementAreHalved) {
    const SoftBlock block;
    const fem::CorotationalModel corotational(block.mesh, block.material);
    fem::Material nh = block.material;
    nh.law = fem::MaterialLaw::NeoHookean;
    const fem::CorotationalModel neo_hookean(block.mesh, nh);
    const VecX g = corotational.gravity_forces(Vec3(0, 0, -9.81));
    const StaticResult linear = block.first_step(corotational, false);
    ASSERT_EQ(linear.iterations, 1);
    EXPECT_GT(neo_hookean.count_inverted_elements(linear.displacements), 0);
    StaticOptions opt;
    opt.max_iterations = 100;
    const StaticResult r = solve_static(neo_hookean, g, block.rows(), opt);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(neo_hookean.count_inverted_elements(r.displacements), 0);
    EXPECT_GT((r.positions - block.mesh.rest_positions).cwiseAbs().maxCoeff(), 0.005);  // half its height
}

// A neo-Hookean solve started from a state with an element inverted has no forces there: the
// message says where the non-finite step came from and counts the inverted elements.
TEST(StaticSolve, ANonFiniteStepSaysWhereItCameFrom) {
    SoftBlock block;
    block.material.law = fem::MaterialLaw::NeoHookean;
    const fem::CorotationalModel model(block.mesh, block.material);
    MatX3 start = block.mesh.rest_positions;
    const Index top = block.mesh.tets(0, 3);  // a node of the first tet, moved through the others
    start.row(top) = (start.row(block.mesh.tets(0, 0)) + start.row(block.mesh.tets(0, 1)) +
                      start.row(block.mesh.tets(0, 2))) / 3.0 -
                     0.5 * (start.row(top) - start.row(block.mesh.tets(0, 0)));
    const Index inverted = model.count_inverted_elements(start - block.mesh.rest_positions);
    ASSERT_GT(inverted, 0);
    const StaticResult r = solve_static(model, model.gravity_forces(Vec3(0, 0, -9.81)), block.rows(), {}, {}, start);
    ASSERT_FALSE(r.converged);
    EXPECT_NE(r.message.find("Newton iteration 0: the step is not finite (from the forces)"), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find(fmt::format("{} of 108 elements are inverted", inverted)), std::string::npos) << r.message;
}

// Nor may a neo-Hookean step shrink an element below a tenth of its volume at once (its energy
// and stiffness blow up as det F -> 0, and the next step is not finite): the first step of the
// block at 20 Pa, whose length without this rule would leave an element at 8 % of its volume
// (measured), leaves each at a tenth of its rest volume or more.
TEST(StaticSolve, NeoHookeanStepsKeepATenthOfEachElementsVolume) {
    SoftBlock block;
    block.material.young_modulus = 20.0;
    block.material.law = fem::MaterialLaw::NeoHookean;
    const fem::CorotationalModel model(block.mesh, block.material);
    const StaticResult first = block.first_step(model, false);
    ASSERT_EQ(first.iterations, 1);
    EXPECT_GE(model.volume_ratios(first.displacements).minCoeff(), 0.1);
}

// The co-rotational law has no such barrier: the same block does not converge, and the message
// counts the inverted elements and names the law that resists inversion.
TEST(StaticSolve, AFailedCorotationalSolveNamesItsInvertedElements) {
    const SoftBlock block;
    const fem::CorotationalModel model(block.mesh, block.material);
    StaticOptions opt;
    opt.max_iterations = 100;
    const StaticResult r = solve_static(model, model.gravity_forces(Vec3(0, 0, -9.81)), block.rows(), opt);
    ASSERT_FALSE(r.converged);
    const Index inverted = model.count_inverted_elements(r.displacements);
    ASSERT_GT(inverted, 0);
    EXPECT_NE(r.message.find(fmt::format("; {} of {} elements are inverted", inverted, block.mesh.tets.rows())),
              std::string::npos) << r.message;
    EXPECT_NE(r.message.find("neo_hookean"), std::string::npos) << r.message;
    EXPECT_EQ(model.count_inverted_elements(MatX3::Zero(block.mesh.num_nodes(), 3)), 0);
}

// Kept from inverting (StaticOptions::keep_from_inverting, the registration's last attempts), a
// co-rotational step is halved like a neo-Hookean one: the block's first step, which inverts
// elements at full length, leaves none inverted, and moves the block less far.
TEST(StaticSolve, KeptFromInvertingACorotationalStepIsHalvedToo) {
    const SoftBlock block;
    const fem::CorotationalModel model(block.mesh, block.material);
    const StaticResult full = block.first_step(model, false);
    ASSERT_EQ(full.iterations, 1);
    ASSERT_GT(model.count_inverted_elements(full.displacements), 0);
    const StaticResult kept = block.first_step(model, true);
    ASSERT_EQ(kept.iterations, 1);
    EXPECT_EQ(model.count_inverted_elements(kept.displacements), 0);
    const double full_motion = full.displacements.cwiseAbs().maxCoeff();
    const double kept_motion = kept.displacements.cwiseAbs().maxCoeff();
    EXPECT_GT(kept_motion, 0.0);
    EXPECT_LE(kept_motion, 0.5 * full_motion * (1.0 + 1e-12));  // halved once at least, along the same step
    EXPECT_LT((kept.displacements - (kept_motion / full_motion) * full.displacements).cwiseAbs().maxCoeff(),
              1e-9 * full_motion);
}

}  // namespace
}  // namespace bcid::solver

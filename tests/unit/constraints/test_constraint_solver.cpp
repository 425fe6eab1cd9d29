#include <bcid/constraints/constraint_solver.hpp>

#include <bcid/constraints/delassus.hpp>
#include <bcid/constraints/gauss_seidel.hpp>
#include <bcid/core/error.hpp>
#include <bcid/linalg/inverse_block.hpp>

#include <random>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

namespace bcid::constraints {
namespace {

// A small beam, its linear stiffness and fixed rows at the z = 0 end.
struct Problem {
    mesh::TetMesh mesh = mesh::make_beam({3, 3, 5}, Vec3(0.01, 0.01, 0.04));
    fem::CorotationalModel model{mesh, fem::Material{5000.0, 0.45, 1000.0}};
    SparseMatrix K = model.linear_stiffness();
    VecX f = model.gravity_forces(Vec3(0, -9.81, 0));
    ConstraintSet fixed() const {
        ConstraintSetBuilder b(model.num_dofs());
        for (Index i = 0; i < model.num_nodes(); ++i)
            if (mesh.rest_positions(i, 2) < 1e-12)
                for (int a = 0; a < 3; ++a) b.add_node_row(i, Vec3::Unit(a), 0.0, ConstraintKind::Bilateral);
        return b.build();
    }
};

// Reference: the saddle-point system [K J^T; J 0] solved densely.
VecX kkt_solution(const SparseMatrix& K, const VecX& r, const ConstraintSet& c) {
    const Index n = K.rows(), m = c.size();
    MatX A = MatX::Zero(n + m, n + m);
    A.topLeftCorner(n, n) = MatX(K);
    A.topRightCorner(n, m) = -MatX(c.jacobian.transpose());
    A.bottomLeftCorner(m, n) = MatX(c.jacobian);
    VecX rhs(n + m);
    rhs << r, -c.violation;
    return A.fullPivLu().solve(rhs);
}

// Options of a step solved to rounding by the given strategy.
ConstraintSolverOptions exact_options(ConstraintStrategy strategy) {
    ConstraintSolverOptions opt;
    opt.strategy = strategy;
    opt.gauss_seidel.violation_tolerance = 1e-15;
    opt.gauss_seidel.relative_tolerance = 0.0;
    return opt;
}

TEST(ConstraintSolver, BothStrategiesMatchTheSaddlePointSolution) {
    const Problem p;
    const ConstraintSet c = p.fixed();
    const VecX ref = kkt_solution(p.K, p.f, c);
    for (const auto strategy : {ConstraintStrategy::MatrixFree, ConstraintStrategy::Assembled}) {
        linalg::SparseSolver solver;
        SparseMatrix K = p.K;
        const ConstrainedStep s = constrained_step(K, p.f, c, solver, exact_options(strategy));
        ASSERT_TRUE(s.factor.success);
        EXPECT_TRUE(s.report.converged);
        const double scale = ref.head(p.K.rows()).cwiseAbs().maxCoeff();
        EXPECT_LT((s.dx - ref.head(p.K.rows())).cwiseAbs().maxCoeff(), 1e-8 * scale);
        EXPECT_LT((s.lambda - ref.tail(c.size())).cwiseAbs().maxCoeff(), 1e-8 * ref.tail(c.size()).cwiseAbs().maxCoeff());
        // The reactions carry the weight.
        EXPECT_NEAR((c.jacobian.transpose() * s.lambda + p.f).sum(), 0.0, 1e-12);
    }
}

// Compliant rows (g + J dx + c lambda = 0) with compliances over four orders of magnitude and
// non-zero violations: the folded step (rows in the stiffness) against the saddle-point system
// [K -J^T; J C] solved densely, and against the assembled W.
TEST(ConstraintSolver, FoldedCompliantRowsMatchTheSaddlePointSolution) {
    const Problem p;
    ConstraintSetBuilder b(p.model.num_dofs());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Index row = 0;
    for (Index i = 0; i < p.model.num_nodes(); ++i) {
        if (p.mesh.rest_positions(i, 2) > 1e-12 && p.mesh.rest_positions(i, 2) < 0.039) continue;
        const Vec3 d = Vec3(unit(rng), unit(rng), unit(rng)).normalized();
        const double c = 1e-6 * std::pow(10.0, static_cast<double>(row++ % 5));  // 1e-6 .. 1e-2 m/N
        b.add_node_row(i, d, 1e-4 * unit(rng), ConstraintKind::Bilateral, c);
    }
    const ConstraintSet c = b.build();
    const Index n = p.K.rows(), m = c.size();
    MatX A = MatX::Zero(n + m, n + m);
    A.topLeftCorner(n, n) = MatX(p.K);
    A.topRightCorner(n, m) = -MatX(c.jacobian.transpose());
    A.bottomLeftCorner(m, n) = MatX(c.jacobian);
    A.bottomRightCorner(m, m) = MatX(c.compliance.asDiagonal());
    VecX rhs(n + m);
    rhs << p.f, -c.violation;
    const VecX ref = A.fullPivLu().solve(rhs);
    for (const auto strategy : {ConstraintStrategy::Folded, ConstraintStrategy::Assembled}) {
        linalg::SparseSolver solver;
        SparseMatrix K = p.K;
        const ConstrainedStep s = constrained_step(K, p.f, c, solver, exact_options(strategy));
        ASSERT_TRUE(s.factor.success);
        EXPECT_TRUE(s.report.converged);
        EXPECT_LT((s.dx - ref.head(n)).cwiseAbs().maxCoeff(), 1e-9 * ref.head(n).cwiseAbs().maxCoeff());
        EXPECT_LT((s.lambda - ref.tail(m)).cwiseAbs().maxCoeff(), 1e-9 * ref.tail(m).cwiseAbs().maxCoeff());
        // Each row's equation holds: g + J dx + c lambda = 0.
        const VecX w = c.violation + c.jacobian * s.dx + c.compliance.cwiseProduct(s.lambda);
        EXPECT_LT(w.cwiseAbs().maxCoeff(), 1e-12 * c.violation.cwiseAbs().maxCoeff());
    }
}

// Fixed rows of other entries than 1 and with violations (a node moved to its target), oblique
// rows at the other end, and a one-entry row on a dof that an oblique row shares (so it cannot
// be eliminated): the step with the fixed rows eliminated, and without, against the
// saddle-point system, for both strategies.
ConstraintSet mixed_rows(const Problem& p) {
    ConstraintSetBuilder b(p.model.num_dofs());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Index shared_node = -1;
    for (Index i = 0; i < p.model.num_nodes(); ++i) {
        const double z = p.mesh.rest_positions(i, 2);
        if (z < 1e-12) {
            for (int a = 0; a < 3; ++a) {
                std::vector<std::pair<Index, double>> entry{{3 * i + a, a == 1 ? -2.0 : 0.5}};
                b.add_row(entry, 1e-4 * unit(rng), ConstraintKind::Bilateral);
            }
        } else if (z > 0.039) {
            const Vec3 d = Vec3(unit(rng), unit(rng), unit(rng)).normalized();
            b.add_node_row(i, d, 1e-4 * unit(rng), ConstraintKind::Bilateral);
            shared_node = i;
        }
    }
    b.add_node_row(shared_node, Vec3::UnitX(), 2e-5, ConstraintKind::Bilateral);
    return b.build();
}

TEST(ConstraintSolver, EliminatedFixedRowsMatchTheSaddlePointSolution) {
    const Problem p;
    const ConstraintSet c = mixed_rows(p);
    const Index n = p.K.rows(), m = c.size();
    const VecX ref = kkt_solution(p.K, p.f, c);
    for (const auto strategy : {ConstraintStrategy::MatrixFree, ConstraintStrategy::Assembled})
        for (const bool eliminate : {true, false}) {
            SCOPED_TRACE(::testing::Message() << (strategy == ConstraintStrategy::MatrixFree ? "matrix-free" : "assembled")
                                              << (eliminate ? ", eliminated" : ", solved for"));
            linalg::SparseSolver solver;
            SparseMatrix K = p.K;
            ConstraintSolverOptions opt = exact_options(strategy);
            opt.eliminate_fixed_dofs = eliminate;
            const ConstrainedStep s = constrained_step(K, p.f, c, solver, opt);
            ASSERT_TRUE(s.factor.success);
            EXPECT_TRUE(s.report.converged);
            EXPECT_LT((s.dx - ref.head(n)).cwiseAbs().maxCoeff(), 1e-9 * ref.head(n).cwiseAbs().maxCoeff());
            EXPECT_LT((s.lambda - ref.tail(m)).cwiseAbs().maxCoeff(), 1e-9 * ref.tail(m).cwiseAbs().maxCoeff());
            const VecX w = c.violation + c.jacobian * s.dx;
            EXPECT_LT(w.cwiseAbs().maxCoeff(), 1e-12 * c.violation.cwiseAbs().maxCoeff());
        }
}

// Three contact rows on one node whose augmented Gauss-Seidel does not converge (K positive
// definite, eigenvalues 0.17 to 90; found by a search over random problems): a released row's
// update lambda = rho w couples the rows through I - rho W. The step is then solved without
// the augmentation, and it meets the contact conditions of the physical multipliers.
TEST(ConstraintSolver, ContactsThatAugmentedGaussSeidelCannotSolveAreSolvedWithoutTheAugmentation) {
    Eigen::Matrix3d K3;
    K3 << 20.4, -31.7, -14.6, -31.7, 56.3, 29.3, -14.6, 29.3, 17.1;
    const Vec3 gap(1.2, -0.6, 0.6);
    const double rho = 17.2;
    ConstraintSetBuilder b(3);
    for (int a = 0; a < 3; ++a) b.add_node_row(0, Vec3::Unit(a), gap[a], ConstraintKind::Unilateral);
    const ConstraintSet c = b.build();
    // The premise: Gauss-Seidel on the augmented rows alone does not converge. With r = rho g,
    // the free motion is zero and the rows' free violation is the gap.
    const MatX W_augmented = MatX(K3 + rho * Eigen::Matrix3d::Identity()).inverse();
    const GaussSeidelResult augmented = projected_gauss_seidel(
        W_augmented, gap, c.kinds, VecX(), GaussSeidelOptions{}, VecX(), VecX::Constant(3, rho), {}, VecX());
    ASSERT_FALSE(augmented.report.converged);
    SparseMatrix K = MatX(K3).sparseView();
    const SparseMatrix K_orig = K;
    const VecX r = rho * gap;
    ConstraintSolverOptions opt = exact_options(ConstraintStrategy::Assembled);
    opt.unilateral_augmentation = rho / K.diagonal().mean();
    linalg::SparseSolver solver;
    const ConstrainedStep s = constrained_step(K, r, c, solver, opt);
    ASSERT_TRUE(s.factor.success);
    EXPECT_TRUE(s.report.converged);
    ASSERT_TRUE(s.dx.allFinite() && s.lambda.allFinite());
    // Equilibrium K dx = r + J^T lambda, and per row lambda >= 0, w >= 0, lambda w = 0.
    EXPECT_LT((K_orig * s.dx - r - c.jacobian.transpose() * s.lambda).cwiseAbs().maxCoeff(), 1e-9 * r.norm());
    const VecX w = c.violation + c.jacobian * s.dx;
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(s.lambda[a], -1e-12) << a;
        EXPECT_GE(w[a], -1e-12) << a;
        EXPECT_LT(std::abs(s.lambda[a] * w[a]), 1e-12) << a;
    }
    EXPECT_GT(s.lambda.maxCoeff(), 0.0);  // some row holds: the problem is not trivial
}

TEST(ConstraintSolver, FixedRowsAloneNeedNoConstraintSolve) {
    const Problem p;
    const ConstraintSet c = p.fixed();
    for (const bool eliminate : {true, false}) {
        linalg::SparseSolver solver;
        SparseMatrix K = p.K;
        ConstraintSolverOptions opt = exact_options(ConstraintStrategy::MatrixFree);
        opt.eliminate_fixed_dofs = eliminate;
        const ConstrainedStep s = constrained_step(K, p.f, c, solver, opt);
        ASSERT_TRUE(s.factor.success);
        // Eliminated, the fixed rows leave nothing for conjugate gradients on W.
        if (eliminate) EXPECT_EQ(s.report.iterations, 0);
        else EXPECT_GT(s.report.iterations, 0);
        EXPECT_NEAR((c.jacobian.transpose() * s.lambda + p.f).sum(), 0.0, 1e-12);
        // Eliminated, each fixed dof moves by -g / a exactly.
        if (eliminate) EXPECT_EQ((c.jacobian * s.dx).cwiseAbs().maxCoeff(), 0.0);
        else EXPECT_LT((c.jacobian * s.dx).cwiseAbs().maxCoeff(), 1e-15);
    }
}

// Contacts with friction beside fixed rows (projected Gauss-Seidel on the rest): the same step
// with the fixed rows eliminated as solved for.
TEST(ConstraintSolver, EliminatedFixedRowsBesideContactsWithFriction) {
    const Problem p;
    ConstraintSetBuilder b(p.model.num_dofs());
    for (Index i = 0; i < p.model.num_nodes(); ++i) {
        const Vec3 x = p.mesh.rest_positions.row(i);
        if (x.z() < 1e-12) {
            for (int a = 0; a < 3; ++a) b.add_node_row(i, Vec3::Unit(a), a == 2 ? 1e-4 : 0.0, ConstraintKind::Bilateral);
        } else if (x.y() < 1e-12 && x.z() > 0.02) {
            // A floor 1 mm below the lower face's far half, with friction.
            const Index normal = b.add_node_row(i, Vec3::UnitY(), 1e-3 * (x.z() - 0.03), ConstraintKind::Unilateral);
            b.add_friction_row({{3 * i + 0, 1.0}}, 0.0, normal, 0.3);
            b.add_friction_row({{3 * i + 2, 1.0}}, 0.0, normal, 0.3);
        }
    }
    const ConstraintSet c = b.build();
    ASSERT_TRUE(c.has_friction());
    const VecX load = 50.0 * p.f;
    ConstrainedStep steps[2];
    for (int e = 0; e < 2; ++e) {
        linalg::SparseSolver solver;
        SparseMatrix K = p.K;
        ConstraintSolverOptions opt;
        opt.strategy = ConstraintStrategy::Assembled;
        opt.gauss_seidel.violation_tolerance = 1e-13;
        opt.gauss_seidel.max_iterations = 20000;
        opt.eliminate_fixed_dofs = e == 0;
        steps[e] = constrained_step(K, load, c, solver, opt);
        ASSERT_TRUE(steps[e].factor.success);
        EXPECT_TRUE(steps[e].report.converged);
    }
    double friction_force = 0.0;
    for (Index i = 0; i < c.size(); ++i)
        if (c.kinds[static_cast<size_t>(i)] == ConstraintKind::Friction) friction_force += std::abs(steps[1].lambda[i]);
    EXPECT_GT(friction_force, 0.0);  // the contacts press and hold
    EXPECT_LT((steps[0].dx - steps[1].dx).cwiseAbs().maxCoeff(), 1e-9 * steps[1].dx.cwiseAbs().maxCoeff());
    EXPECT_LT((steps[0].lambda - steps[1].lambda).cwiseAbs().maxCoeff(), 1e-9 * steps[1].lambda.cwiseAbs().maxCoeff());
}

TEST(ConstraintSolver, FoldedRefusesRowsWithoutCompliance) {
    const Problem p;
    ConstraintSetBuilder rigid(p.model.num_dofs());
    rigid.add_node_row(0, Vec3::UnitX(), 0.0, ConstraintKind::Bilateral);
    ConstraintSetBuilder contact(p.model.num_dofs());
    contact.add_node_row(0, Vec3::UnitX(), 0.0, ConstraintKind::Unilateral, 1e-3);
    for (const ConstraintSet& c : {rigid.build(), contact.build()}) {
        ConstraintSolverOptions opt;
        opt.strategy = ConstraintStrategy::Folded;
        linalg::SparseSolver solver;
        SparseMatrix K = p.K;
        EXPECT_THROW(constrained_step(K, p.f, c, solver, opt), Error);
    }
}

TEST(ConstraintSolver, DelassusOperatorIsSymmetricPositiveDefinite) {
    const Problem p;
    ConstraintSetBuilder b(p.model.num_dofs());
    for (Index i = 0; i < p.model.num_nodes(); ++i)
        if (p.mesh.rest_positions(i, 2) < 1e-12) b.add_node_row(i, Vec3(0.6, 0.8, 0.0), 0.0, ConstraintKind::Bilateral);
    const ConstraintSet c = concatenate(p.fixed(), b.build());
    SparseMatrix K = p.K + SparseMatrix(c.jacobian.transpose()) * c.jacobian * 1.0;  // SPD
    K.makeCompressed();
    linalg::SparseSolver solver;
    ASSERT_TRUE(solver.factorize(K).success);
    const MatX W = delassus_operator(solver, c.jacobian, 5);  // small blocks: several passes
    const MatX Kd = MatX(K);
    const MatX ref = MatX(c.jacobian) * Kd.ldlt().solve(MatX(c.jacobian.transpose()));
    EXPECT_LT((W - ref).cwiseAbs().maxCoeff(), 1e-10 * ref.cwiseAbs().maxCoeff());
    EXPECT_LT((W - W.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<MatX> eig(W);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * eig.eigenvalues().maxCoeff());
}

}  // namespace
}  // namespace bcid::constraints

namespace bcid::constraints {
namespace {

// A plate of 45 x 45 nodes resting on y = 0: 2025 unilateral contact rows, nothing else holds it
// vertically (rho J^T J of the augmented contact rows keeps K definite). Pure projected
// Gauss-Seidel (no active-set polish) must converge and meet complementarity.
TEST(ConstraintSolver, GaussSeidelConvergesWithTwoThousandContacts) {
    const mesh::TetMesh m = mesh::make_beam({45, 2, 45}, Vec3(0.1, 0.004, 0.1));
    const fem::CorotationalModel model(m, fem::Material{5000.0, 0.3, 1000.0});
    SparseMatrix K = model.linear_stiffness();
    const VecX f = model.gravity_forces(Vec3(0, -9.81, 0));
    ConstraintSetBuilder b(model.num_dofs());
    for (Index i = 0; i < m.num_nodes(); ++i) {
        if (m.rest_positions(i, 1) > 1e-12) continue;
        b.add_node_row(i, Vec3::UnitY(), 0.0, ConstraintKind::Unilateral);
        // Rollers in x and z at one corner and along one edge remove the sliding modes.
        if (i == 0) b.add_node_row(i, Vec3::UnitX(), 0.0, ConstraintKind::Bilateral);
        if (m.rest_positions(i, 0) < 1e-12) b.add_node_row(i, Vec3::UnitZ(), 0.0, ConstraintKind::Bilateral);
    }
    const ConstraintSet c = b.build();
    Index unilateral = 0;
    for (const auto k : c.kinds) unilateral += k == ConstraintKind::Unilateral;
    ASSERT_EQ(unilateral, 2025);
    ConstraintSolverOptions opt;
    opt.strategy = ConstraintStrategy::Assembled;
    opt.gauss_seidel.polish_after = 0;
    opt.gauss_seidel.violation_tolerance = 1e-12;
    opt.gauss_seidel.relative_tolerance = 1e-10;
    linalg::SparseSolver solver;
    const ConstrainedStep s = constrained_step(K, f, c, solver, opt);
    ASSERT_TRUE(s.factor.success);
    EXPECT_TRUE(s.report.converged) << s.report.iterations << " sweeps, violation " << s.report.violation;
    const VecX w = c.violation + c.jacobian * s.dx;
    const double weight = -f.sum();
    double total = 0.0;
    for (Index k = 0; k < c.size(); ++k) {
        if (c.kinds[static_cast<size_t>(k)] != ConstraintKind::Unilateral) continue;
        EXPECT_GE(s.lambda[k], 0.0);
        EXPECT_GE(w[k], -1e-11);
        EXPECT_LE(std::abs(s.lambda[k] * w[k]), 1e-12 * weight);
        total += s.lambda[k];
    }
    EXPECT_LT(std::abs(total - weight) / weight, 1e-8);
}

}  // namespace
}  // namespace bcid::constraints

namespace bcid::constraints {
namespace {

// The trailing-block Delassus operator equals the one from solves, rows of one, two and three
// directions per node included.
TEST(ConstraintSolver, NodeRowDelassusMatchesTheSolvedOne) {
    if (!linalg::inverse_block_available()) GTEST_SKIP() << "needs CHOLMOD";
    const Problem p;
    std::mt19937 rng{4};
    std::normal_distribution<double> n(0.0, 1.0);
    ConstraintSetBuilder b(p.model.num_dofs());
    for (Index i = 0; i < p.model.num_nodes(); i += 2) {
        const int rows = 1 + static_cast<int>(i % 3);
        for (int k = 0; k < rows; ++k)
            b.add_node_row(i, Vec3(n(rng), n(rng), n(rng)).normalized(), 0.0, ConstraintKind::Unilateral);
    }
    const ConstraintSet c = concatenate(p.fixed(), b.build());
    SparseMatrix K = p.K + SparseMatrix(p.fixed().jacobian.transpose()) * p.fixed().jacobian * 100.0;
    K.makeCompressed();
    linalg::SparseSolver solver;
    ASSERT_TRUE(solver.factorize(K).success);
    const MatX reference = delassus_operator(solver, c.jacobian);
    const MatX W = delassus_operator_node_rows(K, c.jacobian);
    EXPECT_LT((W - reference).cwiseAbs().maxCoeff(), 1e-9 * reference.cwiseAbs().maxCoeff());
    SparseRowMatrix two_nodes(1, p.model.num_dofs());
    two_nodes.insert(0, 0) = 1.0;
    two_nodes.insert(0, 5) = 1.0;
    EXPECT_THROW(delassus_operator_node_rows(K, two_nodes), Error);
}

}  // namespace
}  // namespace bcid::constraints

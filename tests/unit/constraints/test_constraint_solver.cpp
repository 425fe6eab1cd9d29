#include <bcid/constraints/constraint_solver.hpp>

#include <bcid/constraints/delassus.hpp>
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

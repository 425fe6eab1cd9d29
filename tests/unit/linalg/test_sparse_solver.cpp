#include <bcid/linalg/sparse_solver.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace bcid::linalg {
namespace sparse_solver_test {
namespace {

constexpr double kTol = 1e-12;

// 1D Laplacian plus identity: SPD, tridiagonal.
SparseMatrix laplacian(Index n, double shift) {
    std::vector<Triplet> t;
    for (Index i = 0; i < n; ++i) {
        t.emplace_back(static_cast<int>(i), static_cast<int>(i), 2.0 + shift);
        if (i + 1 < n) {
            t.emplace_back(static_cast<int>(i), static_cast<int>(i + 1), -1.0);
            t.emplace_back(static_cast<int>(i + 1), static_cast<int>(i), -1.0);
        }
    }
    SparseMatrix A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

class SparseSolverBackends : public ::testing::TestWithParam<SparseBackend> {};

TEST_P(SparseSolverBackends, SolvesOneAndManyRightHandSides) {
    const SparseMatrix A = laplacian(50, 0.1);
    SparseSolver solver(GetParam());
    ASSERT_TRUE(solver.factorize(A).success);
    const VecX b = VecX::LinSpaced(50, -1.0, 2.0);
    EXPECT_LT((A * solver.solve(b) - b).norm(), kTol);
    MatX B = MatX::Random(50, 7);
    EXPECT_LT((A * solver.solve(B) - B).norm(), kTol * 10);
}

TEST_P(SparseSolverBackends, ReportsIndefiniteMatrix) {
    SparseSolver solver(GetParam());
    const FactorReport r = solver.factorize(laplacian(20, -3.0));
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.message.empty());
}

TEST_P(SparseSolverBackends, RefactorisesWithAChangedPattern) {
    SparseSolver solver(GetParam());
    ASSERT_TRUE(solver.factorize(laplacian(10, 0.5)).success);
    SparseMatrix A = laplacian(10, 0.5);
    A.coeffRef(0, 9) = 0.1;
    A.coeffRef(9, 0) = 0.1;
    A.makeCompressed();
    ASSERT_TRUE(solver.factorize(A).success);
    const VecX b = VecX::Ones(10);
    EXPECT_LT((A * solver.solve(b) - b).norm(), kTol);
}

std::vector<SparseBackend> backends() {
    std::vector<SparseBackend> v{SparseBackend::EigenLdlt};
    if (default_sparse_backend() == SparseBackend::Cholmod) v.push_back(SparseBackend::Cholmod);
    return v;
}
INSTANTIATE_TEST_SUITE_P(All, SparseSolverBackends, ::testing::ValuesIn(backends()));

TEST(SparseSolver, SolveSpdThrowsOnIndefinite) {
    EXPECT_THROW(solve_spd(laplacian(5, -3.0), VecX::Ones(5)), Error);
}

TEST(SparseSolver, ParsesBackendNames) {
    EXPECT_EQ(parse_sparse_backend("eigen"), SparseBackend::EigenLdlt);
    EXPECT_THROW(parse_sparse_backend("mumps"), Error);
}

}  // namespace
}  // namespace sparse_solver_test
}  // namespace bcid::linalg

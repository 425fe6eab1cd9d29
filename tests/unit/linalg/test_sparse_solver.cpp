#include <bcid/linalg/sparse_solver.hpp>

#include <bcid/linalg/serial_openmp.hpp>

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#include <gtest/gtest.h>
#if BCID_WITH_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <cstdlib>
#include <random>
#include <string>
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

#if BCID_WITH_CHOLMOD
// A 7-point 3D Laplacian on an n^3 grid with random positive weights, plus a shift: SPD, with
// the fill of a mesh. Its upper triangle holds other values, which neither solver may read.
SparseMatrix grid_matrix(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> weight(0.5, 2.0);
    const auto id = [n](int i, int j, int k) { return (k * n + j) * n + i; };
    std::vector<Triplet> t;
    std::vector<double> diagonal(static_cast<size_t>(n * n * n), 1e-3);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto [di, dj, dk] : {std::array{1, 0, 0}, std::array{0, 1, 0}, std::array{0, 0, 1}}) {
                    if (i + di >= n || j + dj >= n || k + dk >= n) continue;
                    const int a = id(i, j, k), b = id(i + di, j + dj, k + dk);
                    const double w = weight(rng);
                    t.emplace_back(std::max(a, b), std::min(a, b), -w);
                    t.emplace_back(std::min(a, b), std::max(a, b), -w * 1.5);  // never read
                    diagonal[static_cast<size_t>(a)] += w;
                    diagonal[static_cast<size_t>(b)] += w;
                }
    for (size_t i = 0; i < diagonal.size(); ++i) t.emplace_back(static_cast<int>(i), static_cast<int>(i), diagonal[i]);
    SparseMatrix A(n * n * n, n * n * n);
    A.setFromTriplets(t.begin(), t.end());
    A.makeCompressed();
    return A;
}

// bcid permutes the matrix once and lets CHOLMOD factorise it in its natural order (no
// transposes per factorisation); the solutions are those of CHOLMOD permuting the matrix itself
// with the same amalgamation, bit for bit. Reference: Eigen's CHOLMOD wrapper on A's lower
// triangle, with the ordering and the amalgamation bcid picks for each size (simplicial LL^T
// below 1e6 flops, relaxed supernodes up to 1e9).
TEST(SparseSolver, CholmodOnThePermutedMatrixGivesCholmodsOwnSolutionsBitForBit) {
    for (const int n : {4, 9, 16}) {
        const SparseMatrix A = grid_matrix(n, 11u + static_cast<unsigned>(n));
        Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> reference;
        cholmod_common& c = reference.cholmod();
        c.print = 0;
        reference.setMode(Eigen::CholmodSupernodalLLt);
        reference.analyzePattern(A);
        const double flops = c.fl;
        c.nmethods = 1;
        c.method[0].ordering = c.method[c.selected].ordering;
        if (flops < 1e6) {
            reference.setMode(Eigen::CholmodSimplicialLLt);
        } else {
            c.nrelax[0] = 8; c.nrelax[1] = 32; c.nrelax[2] = 128;
            c.zrelax[0] = 0.95; c.zrelax[1] = 0.5; c.zrelax[2] = 0.2;
        }
        reference.analyzePattern(A);
        reference.factorize(A);
        ASSERT_EQ(reference.info(), Eigen::Success);

        SparseSolver solver(SparseBackend::Cholmod);
        ASSERT_TRUE(solver.factorize(A).success);
        std::mt19937 rng(3);
        std::normal_distribution<double> normal;
        MatX B(A.rows(), 3);
        for (Index i = 0; i < B.size(); ++i) B.data()[i] = normal(rng);
        const MatX expected = reference.solve(B);
        const MatX x = solver.solve(B);
        EXPECT_EQ(x, expected) << n << "^3 grid, " << flops << " flops";
        const VecX b0 = B.col(0);  // one right-hand side (CHOLMOD solves one and many differently)
        EXPECT_EQ(solver.solve(b0), VecX(reference.solve(b0))) << n << "^3 grid";
        // And it solves A, read from its lower triangle.
        const SparseMatrix lower = A.triangularView<Eigen::Lower>();
        const SparseMatrix full = SparseMatrix(lower.selfadjointView<Eigen::Lower>());
        EXPECT_LT((full * x - B).norm(), 1e-10 * B.norm()) << n << "^3 grid";
    }
}
#endif

#if BCID_WITH_CHOLMOD
// The tests run with OMP_THREAD_LIMIT=1 (tests/CMakeLists.txt) and link bcid::serial_openmp:
// CHOLMOD's supernodal factorisation opens its parallel regions, and every one runs inline,
// none through libgomp's team set-up.
TEST(SparseSolver, OneThreadOpenmpRegionsOfTheFactorisationRunInline) {
    const char* limit = std::getenv("OMP_THREAD_LIMIT");
    if (!limit || std::string(limit) != "1") GTEST_SKIP() << "run with OMP_THREAD_LIMIT=1 (ctest sets it)";
    const SparseMatrix A = grid_matrix(16, 5u);
    const SerialOpenmpCounts before = serial_openmp_counts();
    SparseSolver solver(SparseBackend::Cholmod);
    ASSERT_TRUE(solver.factorize(A).success);
    const SerialOpenmpCounts after = serial_openmp_counts();
    EXPECT_GT(after.inline_regions, before.inline_regions);
    EXPECT_EQ(after.forwarded_regions, before.forwarded_regions);
    const VecX b = VecX::Ones(A.rows());
    const SparseMatrix lower = A.triangularView<Eigen::Lower>();
    EXPECT_LT((SparseMatrix(lower.selfadjointView<Eigen::Lower>()) * solver.solve(b) - b).norm(), 1e-10 * b.norm());
}
#endif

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

// The factorisation's BLAS-3 calls split into a fixed partition (linalg/parallel_blas.hpp): every
// shape and variant of dgemm_, dsyrk_ and dtrsm_ the partition cuts is correct against a direct
// sum, the same to the bit on one and on two threads, and (on the OpenBLAS kernels measured) the
// whole call's bit for bit; and a CHOLMOD factorisation that goes through it gives the same solution on any thread
// count.
#include <bcid/linalg/blas_threads.hpp>
#include <bcid/linalg/parallel_blas.hpp>
#include <bcid/linalg/sparse_solver.hpp>

#include <bcid/config.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>
#include <cstring>
#include <random>
#include <vector>

#include <dlfcn.h>

#if BCID_WITH_CHOLMOD
extern "C" {
void dgemm_(const char*, const char*, const int*, const int*, const int*, const double*, const double*, const int*,
            const double*, const int*, const double*, double*, const int*);
void dsyrk_(const char*, const char*, const int*, const int*, const double*, const double*, const int*, const double*,
            double*, const int*);
void dtrsm_(const char*, const char*, const char*, const char*, const int*, const int*, const double*, const double*,
            const int*, double*, const int*);
}

namespace bcid::linalg {
namespace parallel_blas_test {
namespace {

using Gemm = decltype(&dgemm_);
using Syrk = decltype(&dsyrk_);
using Trsm = decltype(&dtrsm_);

// The BLAS library's own functions (the next definitions after this executable's).
template <typename F>
F library(const char* name) {
    return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

std::vector<double> random_values(size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> v(n);
    for (double& x : v) x = u(rng);
    return v;
}

// On these OpenBLAS kernels a part was measured to be the whole call's block bit for bit (3000
// random shapes each); the AVX-512 kernels (SkylakeX, Cooperlake) round a block of rows or
// columns of dgemm differently from the whole call in a third of the shapes, so there the parts
// are only the same on any thread count (bench/RESULTS.md, Performance).
bool parts_are_the_whole_calls() {
    const std::string& core = blas_info_with_one_blas_thread().core;
    return parallel_blas_splits() && (core == "Haswell" || core == "Zen" || core == "Sandybridge" ||
                                      core == "Nehalem" || core == "Core2" || core == "Prescott");
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <typename Call>
std::vector<double> on_threads(int threads, std::vector<double> out, const Call& call) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    call(out.data());
    return out;
}

struct GemmCase {
    const char* ta;
    const char* tb;
    int m, n, k;
};

// op(X)(i, j) of a column-major X with leading dimension ld.
double op(const std::vector<double>& x, int ld, bool transposed, int i, int j) {
    return transposed ? x[static_cast<size_t>(j) + static_cast<size_t>(i) * ld] : x[static_cast<size_t>(i) + static_cast<size_t>(j) * ld];
}

TEST(ParallelBlas, GemmPartsAreRightAndTheSameOnAnyThreadCount) {
    const double alpha = -1.0, beta = 0.5;
    // Rows split (m >= n) and columns split (n > m), every transposition, sizes off the alignment.
    for (const GemmCase c : {GemmCase{"N", "C", 611, 203, 97}, GemmCase{"N", "T", 250, 700, 120},
                             GemmCase{"T", "N", 530, 181, 260}, GemmCase{"T", "T", 97, 420, 300},
                             GemmCase{"N", "N", 333, 333, 64}, GemmCase{"N", "N", 160, 900, 100},
                             GemmCase{"T", "N", 150, 640, 150}}) {
        const bool ta = *c.ta != 'N', tb = *c.tb != 'N';
        const int lda = (ta ? c.k : c.m) + 3, ldb = (tb ? c.n : c.k) + 2, ldc = c.m + 1;
        const std::vector<double> a = random_values(static_cast<size_t>(lda) * (ta ? c.m : c.k), 1);
        const std::vector<double> b = random_values(static_cast<size_t>(ldb) * (tb ? c.k : c.n), 2);
        const std::vector<double> c0 = random_values(static_cast<size_t>(ldc) * c.n, 3);
        const auto call = [&](Gemm f) {
            return [&, f](double* out) { f(c.ta, c.tb, &c.m, &c.n, &c.k, &alpha, a.data(), &lda, b.data(), &ldb, &beta, out, &ldc); };
        };
        const ParallelBlasCounts before = parallel_blas_counts();
        const std::vector<double> one = on_threads(1, c0, call(&dgemm_));
        const std::vector<double> two = on_threads(2, c0, call(&dgemm_));
        EXPECT_TRUE(same_bits(one, two)) << c.ta << c.tb << " " << c.m << "x" << c.n << "x" << c.k;
        if (parallel_blas_splits()) {
            if (2.0 * c.m * c.n * c.k >= 2.0 * kBlasPartFlops) {
                EXPECT_GE(parallel_blas_counts().split_calls, before.split_calls + 2) << "a call this large is split";
            }
            if (parts_are_the_whole_calls()) {
                EXPECT_TRUE(same_bits(one, on_threads(1, c0, call(library<Gemm>("dgemm_"))))) << "the whole call's bits";
            }
        }
        double worst = 0.0;
        for (int j = 0; j < c.n; ++j)
            for (int i = 0; i < c.m; ++i) {
                double s = 0.0;
                for (int l = 0; l < c.k; ++l) s += op(a, lda, ta, i, l) * op(b, ldb, tb, l, j);
                const size_t at = static_cast<size_t>(i) + static_cast<size_t>(j) * ldc;
                worst = std::max(worst, std::abs(one[at] - (alpha * s + beta * c0[at])));
            }
        EXPECT_LT(worst, 1e-12 * c.k) << c.ta << c.tb;
        // Padding rows of C are not written.
        for (int j = 0; j < c.n; ++j) EXPECT_EQ(one[static_cast<size_t>(c.m) + static_cast<size_t>(j) * ldc], c0[static_cast<size_t>(c.m) + static_cast<size_t>(j) * ldc]);
    }
}

TEST(ParallelBlas, SyrkPartsAreRightAndTheSameOnAnyThreadCount) {
    const double alpha = 1.0, beta = 0.0;
    // k up to 256 is split, above it the call goes whole; both must be right.
    for (const auto& shape : {std::pair{700, 200}, std::pair{517, 256}, std::pair{400, 300}}) {
        const int n = shape.first, k = shape.second;  // not bindings: clang 14 cannot capture those
        const int lda = n + 5, ldc = n + 2;
        const std::vector<double> a = random_values(static_cast<size_t>(lda) * k, 4);
        const std::vector<double> c0 = random_values(static_cast<size_t>(ldc) * n, 5);
        const auto call = [&](Syrk f) {
            return [&, f](double* out) { f("L", "N", &n, &k, &alpha, a.data(), &lda, &beta, out, &ldc); };
        };
        const std::vector<double> one = on_threads(1, c0, call(&dsyrk_));
        EXPECT_TRUE(same_bits(one, on_threads(2, c0, call(&dsyrk_)))) << n << "x" << k;
        if (parts_are_the_whole_calls()) {
            EXPECT_TRUE(same_bits(one, on_threads(1, c0, call(library<Syrk>("dsyrk_"))))) << "the whole call's bits";
        }
        double worst = 0.0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const size_t at = static_cast<size_t>(i) + static_cast<size_t>(j) * ldc;
                if (i < j) {
                    EXPECT_EQ(one[at], c0[at]) << "the upper triangle is not written";
                    continue;
                }
                double s = 0.0;
                for (int l = 0; l < k; ++l) s += a[static_cast<size_t>(i) + static_cast<size_t>(l) * lda] * a[static_cast<size_t>(j) + static_cast<size_t>(l) * lda];
                worst = std::max(worst, std::abs(one[at] - s));
            }
        EXPECT_LT(worst, 1e-12 * k) << n << "x" << k;
    }
}

TEST(ParallelBlas, TrsmPartsAreRightAndTheSameOnAnyThreadCount) {
    const double alpha = 2.0;
    struct TrsmCase {
        const char *side, *uplo, *trans;
        int m, n;
    };
    // The factorisation's X L^T = B (right, lower, transposed), and the left-hand variants.
    for (const TrsmCase c : {TrsmCase{"R", "L", "C", 900, 150}, TrsmCase{"L", "L", "N", 220, 900},
                             TrsmCase{"L", "U", "T", 200, 700}, TrsmCase{"R", "U", "N", 900, 200}}) {
        const bool left = *c.side == 'L', lower = *c.uplo == 'L', trans = *c.trans != 'N';
        const int order = left ? c.m : c.n, lda = order + 1, ldb = c.m + 3;
        std::vector<double> a = random_values(static_cast<size_t>(lda) * order, 6);
        for (int i = 0; i < order; ++i) a[static_cast<size_t>(i) * (lda + 1)] = order;  // well conditioned
        const std::vector<double> b0 = random_values(static_cast<size_t>(ldb) * c.n, 7);
        const auto call = [&](Trsm f) {
            return [&, f](double* out) { f(c.side, c.uplo, c.trans, "N", &c.m, &c.n, &alpha, a.data(), &lda, out, &ldb); };
        };
        const std::vector<double> one = on_threads(1, b0, call(&dtrsm_));
        EXPECT_TRUE(same_bits(one, on_threads(2, b0, call(&dtrsm_)))) << c.side << c.uplo << c.trans;
        if (parts_are_the_whole_calls()) {
            EXPECT_TRUE(same_bits(one, on_threads(1, b0, call(library<Trsm>("dtrsm_"))))) << "the whole call's bits";
        }
        // op(A) X = alpha B or X op(A) = alpha B, with op(A) the triangle (transposed).
        const auto t = [&](int i, int j) {
            const int r = trans ? j : i, s = trans ? i : j;
            return (lower ? r >= s : r <= s) ? a[static_cast<size_t>(r) + static_cast<size_t>(s) * lda] : 0.0;
        };
        double worst = 0.0;
        for (int i = 0; i < c.m; ++i)
            for (int j = 0; j < c.n; ++j) {
                double s = 0.0;
                if (left)
                    for (int l = 0; l < c.m; ++l) s += t(i, l) * one[static_cast<size_t>(l) + static_cast<size_t>(j) * ldb];
                else
                    for (int l = 0; l < c.n; ++l) s += one[static_cast<size_t>(i) + static_cast<size_t>(l) * ldb] * t(l, j);
                worst = std::max(worst, std::abs(s - alpha * b0[static_cast<size_t>(i) + static_cast<size_t>(j) * ldb]));
            }
        EXPECT_LT(worst, 1e-11) << c.side << c.uplo << c.trans;
    }
}

// A 3D grid Laplacian plus identity, large enough for supernodes whose updates are split.
SparseMatrix grid(int n) {
    std::vector<Triplet> t;
    const auto id = [n](int i, int j, int k) { return (i * n + j) * n + k; };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                t.emplace_back(id(i, j, k), id(i, j, k), 7.0);
                if (i + 1 < n) t.emplace_back(id(i + 1, j, k), id(i, j, k), -1.0);
                if (j + 1 < n) t.emplace_back(id(i, j + 1, k), id(i, j, k), -1.0);
                if (k + 1 < n) t.emplace_back(id(i, j, k + 1), id(i, j, k), -1.0);
            }
    SparseMatrix A(n * n * n, n * n * n);
    A.setFromTriplets(t.begin(), t.end());
    return SparseMatrix(A.selfadjointView<Eigen::Lower>());
}

TEST(ParallelBlas, FactorisationIsTheSameOnAnyThreadCount) {
    const SparseMatrix A = grid(26);
    const VecX b = VecX::LinSpaced(A.rows(), -1.0, 2.0);
    const auto solve = [&](int threads) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
        SparseSolver solver(SparseBackend::Cholmod);
        EXPECT_TRUE(solver.factorize(A).success);
        return VecX(solver.solve(b));
    };
    const ParallelBlasCounts before = parallel_blas_counts();
    const VecX one = solve(1);
    const ParallelBlasCounts between = parallel_blas_counts();
    const VecX two = solve(2);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), sizeof(double) * static_cast<size_t>(one.size())), 0);
    EXPECT_LT((A * one - b).norm(), 1e-10 * b.norm());
    if (parallel_blas_splits()) {
        EXPECT_GT(between.split_calls, before.split_calls) << "the supernodal updates of a 26^3 grid are split";
    } else {
        EXPECT_EQ(between.split_calls, before.split_calls);
    }
}

TEST(ParallelBlas, OpenblasKeepsOneThreadOfItsOwn) {
    const BlasInfo& info = blas_info_with_one_blas_thread();
    if (info.threading == BlasThreading::NotOpenblas) GTEST_SKIP() << "the BLAS is not OpenBLAS";
    using GetThreads = int (*)();
    const auto threads = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    ASSERT_NE(threads, nullptr);
    EXPECT_EQ(threads(), 1);
    EXPECT_NE(info.config.find("OpenBLAS"), std::string::npos) << info.config;
    EXPECT_EQ(parallel_blas_splits(), info.threading == BlasThreading::Pthreads);
}

}  // namespace
}  // namespace parallel_blas_test
}  // namespace bcid::linalg
#endif

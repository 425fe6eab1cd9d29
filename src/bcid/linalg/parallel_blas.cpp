// BLAS-3 calls of the sparse factorisation split into parts of a fixed partition, run on the
// parallel loops' threads (target bcid::parallel_blas, linked into the bcid tool, the tests and
// the benchmarks; opt-in for other programs, see parallel_blas.hpp).
//
// CHOLMOD's supernodal factorisation spends most of its time in dgemm, dsyrk and dtrsm calls on
// dense blocks (the 100k-tetrahedron beam's registration: 38 of its 70 s), which the BLAS runs
// on one thread: OpenBLAS's own threads are kept at one (blas_threads.hpp), since its partition
// follows its thread count and so would the rounding. Here each large call is cut into parts
// whose boundaries depend on the call's sizes only, never on the number of threads, and each
// part is one call of the same BLAS on a block of the output. The parts are independent
// (disjoint outputs, shared inputs), so whichever thread computes a part, and in whatever order,
// the output is the same to the bit for any thread count; with one thread the parts run one
// after another.
//
// A part computes each of its output elements with the same operands, the same inner dimension
// and the same blocking of it as the whole call: OpenBLAS's AVX2 and older kernels (Haswell, Zen,
// Sandybridge, Nehalem, Core2, Prescott, measured) sum over the inner dimension in the same
// blocks whatever the outer sizes, so there a part is the corresponding block of the whole call,
// bit for bit (tests/unit/linalg/test_parallel_blas.cpp); its AVX-512 kernels (SkylakeX,
// Cooperlake) round a part differently in a third of random shapes, so there the results differ
// from the serial build's in their last digits (and are still the same for any thread count).
// dsyrk's parts are a dsyrk of a diagonal block and a dgemm below it; OpenBLAS's dsyrk blocks its
// inner dimension as its dgemm does up to k = 256 only, so dsyrk is split up to there.
//
// Only a BLAS that can be called from several threads at once is split: OpenBLAS's pthreads
// build. Its serial build (Debian's libopenblas0-serial, 0.3.21) cannot: two threads calling its
// dgemm or dsyrk at once got wrong entries (off by up to 39 in entries of order 1) in 7 of 18
// runs, so with it, or with any other BLAS, every call goes through whole.
//
// These definitions take precedence over the BLAS library's for the executable's shared
// libraries (as serial_openmp.cpp's does for libgomp); the library's own functions are found
// with dlsym(RTLD_NEXT).
#include <bcid/linalg/parallel_blas.hpp>

#include <bcid/linalg/blas_threads.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <vector>

#include <dlfcn.h>

namespace {

using Gemm = void (*)(const char*, const char*, const int*, const int*, const int*, const double*, const double*,
                      const int*, const double*, const int*, const double*, double*, const int*);
using Syrk = void (*)(const char*, const char*, const int*, const int*, const double*, const double*, const int*,
                      const double*, double*, const int*);
using Trsm = void (*)(const char*, const char*, const char*, const char*, const int*, const int*, const double*,
                      const double*, const int*, double*, const int*);

std::atomic<long> g_split_calls{0};
std::atomic<long> g_whole_calls{0};

template <typename F>
F next_definition(const char* name) {
    void* f = dlsym(RTLD_NEXT, name);
    if (f == nullptr) {
        std::fprintf(stderr, "bcid: error: %s not found in the BLAS library after bcid's parallel_blas\n", name);
        std::abort();
    }
    return reinterpret_cast<F>(f);
}

const Gemm& blas_gemm() {
    static const Gemm f = next_definition<Gemm>("dgemm_");
    return f;
}
const Syrk& blas_syrk() {
    static const Syrk f = next_definition<Syrk>("dsyrk_");
    return f;
}
const Trsm& blas_trsm() {
    static const Trsm f = next_definition<Trsm>("dtrsm_");
    return f;
}

bool is(const char* c, char upper) { return *c == upper || *c == upper - 'A' + 'a'; }

// Block boundaries: `parts` pieces of `extent`, each a multiple of kAlign but the last, with
// `weight(j)` (the work of the first j indices) split evenly.
template <typename Weight>
std::vector<int> boundaries(int extent, int parts, Weight weight) {
    std::vector<int> b{0};
    const double total = weight(extent);
    for (int p = 1; p < parts; ++p) {
        int lo = b.back(), hi = extent;
        const double goal = total * p / parts;
        while (hi - lo > 1) {
            const int mid = lo + (hi - lo) / 2;
            (weight(mid) < goal ? lo : hi) = mid;
        }
        int cut = (hi + bcid::linalg::kBlasPartAlign / 2) / bcid::linalg::kBlasPartAlign * bcid::linalg::kBlasPartAlign;
        if (cut > b.back() && cut < extent) b.push_back(cut);
    }
    b.push_back(extent);
    return b;
}

int part_count(double flops, int extent) {
    const double by_work = flops / bcid::linalg::kBlasPartFlops;
    const int by_extent = extent / bcid::linalg::kBlasPartAlign;
    return static_cast<int>(std::clamp<double>(std::min<double>(by_work, by_extent), 1.0, bcid::linalg::kBlasMaxParts));
}

// Calls are split only where the BLAS can be called from several threads at once.
bool splitting() {
    static const bool on =
        bcid::linalg::blas_info_with_one_blas_thread().threading == bcid::linalg::BlasThreading::Pthreads;
    return on;
}

// `part(lo, hi)` over [0, extent) in `parts` pieces balanced by `weight`, or whole. Most calls
// (most of a factorisation's, all of a small one's) are whole, and go to the BLAS at once.
template <typename Weight, typename Part>
void run_parts(int extent, int parts, const Weight& weight, const Part& part) {
    if (parts <= 1 || !splitting()) {
        g_whole_calls.fetch_add(1, std::memory_order_relaxed);
        part(0, extent);
        return;
    }
    const std::vector<int> b = boundaries(extent, parts, weight);
    const int n = static_cast<int>(b.size()) - 1;
    g_split_calls.fetch_add(n > 1 ? 1 : 0, std::memory_order_relaxed);
    g_whole_calls.fetch_add(n > 1 ? 0 : 1, std::memory_order_relaxed);
    tbb::parallel_for(0, n, [&](int i) { part(b[static_cast<size_t>(i)], b[static_cast<size_t>(i) + 1]); });
}

double linear(int j) { return static_cast<double>(j); }

}  // namespace

extern "C" {

void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc) {
    const double flops = 2.0 * *m * static_cast<double>(*n) * *k;
    const bool rows = *m >= *n;  // split the longer side of C
    const int extent = rows ? *m : *n;
    const bool a_n = is(transa, 'N'), b_n = is(transb, 'N');
    run_parts(extent, part_count(flops, extent), linear, [&](int lo, int hi) {
        const int len = hi - lo;
        if (rows)
            blas_gemm()(transa, transb, &len, n, k, alpha, a_n ? a + lo : a + static_cast<long>(lo) * *lda, lda, b, ldb,
                        beta, c + lo, ldc);
        else
            blas_gemm()(transa, transb, m, &len, k, alpha, a, lda, b_n ? b + static_cast<long>(lo) * *ldb : b + lo, ldb,
                        beta, c + static_cast<long>(lo) * *ldc, ldc);
    });
}

void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc) {
    if (!is(uplo, 'L') || !is(trans, 'N') || *k > bcid::linalg::kBlasSyrkMaxInner) {
        g_whole_calls.fetch_add(1, std::memory_order_relaxed);
        blas_syrk()(uplo, trans, n, k, alpha, a, lda, beta, c, ldc);
        return;
    }
    const double nn = *n;
    const double flops = nn * nn * *k;
    // Columns [0, j) of the lower triangle hold j n - j^2 / 2 entries.
    const auto columns = [nn](int j) { return j * nn - 0.5 * j * static_cast<double>(j); };
    run_parts(*n, part_count(flops, *n), columns, [&](int lo, int hi) {
        const int width = hi - lo, below = *n - hi;
        blas_syrk()(uplo, trans, &width, k, alpha, a + lo, lda, beta, c + lo + static_cast<long>(lo) * *ldc, ldc);
        if (below > 0)
            blas_gemm()("N", "T", &below, &width, k, alpha, a + hi, lda, a + lo, lda, beta,
                        c + hi + static_cast<long>(lo) * *ldc, ldc);
    });
}

void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb) {
    // op(A) X = alpha B (side L): the columns of B are independent; X op(A) = alpha B (side R): its rows.
    const bool left = is(side, 'L');
    const int order = left ? *m : *n, extent = left ? *n : *m;
    const double flops = static_cast<double>(order) * order * extent;
    run_parts(extent, part_count(flops, extent), linear, [&](int lo, int hi) {
        const int len = hi - lo;
        if (left)
            blas_trsm()(side, uplo, transa, diag, m, &len, alpha, a, lda, b + static_cast<long>(lo) * *ldb, ldb);
        else
            blas_trsm()(side, uplo, transa, diag, &len, n, alpha, a, lda, b + lo, ldb);
    });
}

}  // extern "C"

namespace bcid::linalg {

bool parallel_blas_splits() { return splitting(); }

ParallelBlasCounts parallel_blas_counts() {
    return {g_split_calls.load(std::memory_order_relaxed), g_whole_calls.load(std::memory_order_relaxed)};
}

}  // namespace bcid::linalg

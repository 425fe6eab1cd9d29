// Sparse SPD solver facade; the back-ends stay behind the private implementation.
#include <bcid/linalg/sparse_solver.hpp>

#include <bcid/linalg/blas_threads.hpp>

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#include <Eigen/SparseCholesky>
#if BCID_WITH_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <algorithm>
#include <atomic>
#include <optional>
#include <vector>

namespace bcid::linalg {

SparseBackend default_sparse_backend() {
    return BCID_WITH_CHOLMOD ? SparseBackend::Cholmod : SparseBackend::EigenLdlt;
}

SparseBackend parse_sparse_backend(const std::string& text) {
    if (text == "eigen") return SparseBackend::EigenLdlt;
    if (text == "cholmod") {
        if (!BCID_WITH_CHOLMOD) fail("linear solver 'cholmod' requested, but bcid was built "
                                     "with BCID_WITH_CHOLMOD=OFF (use 'eigen')");
        return SparseBackend::Cholmod;
    }
    fail("unknown linear solver '{}' (expected cholmod or eigen)", text);
}

std::string to_string(SparseBackend backend) {
    return backend == SparseBackend::Cholmod ? "cholmod" : "eigen";
}

#if BCID_WITH_CHOLMOD
namespace {

// CHOLMOD on a matrix permuted once by its fill-reducing ordering. cholmod_factorize permutes
// its input every time (two transposes of A(p,p) for a lower triangle, 5 % of a direct
// solve's time on the paper beam); here the ordering is found once, the permuted triangle's
// pattern built with a map from A's values, and CHOLMOD factorises that triangle in its natural
// order, which it reads as it is. The factor and the arithmetic are the ones CHOLMOD's own
// permutation gives (the same entries in the same order), so the results are too.
class PermutedCholmod {
public:
    PermutedCholmod() {
        blas_info_with_one_blas_thread();  // OpenBLAS's own threads would change the rounding
        cholmod_start(&m_common);
        m_common.print = 0;  // the library never prints
    }
    ~PermutedCholmod() {
        if (m_factor) cholmod_free_factor(&m_factor, &m_common);
        cholmod_finish(&m_common);
    }
    PermutedCholmod(const PermutedCholmod&) = delete;
    PermutedCholmod& operator=(const PermutedCholmod&) = delete;

    // Factorisation strategy by the flop count of the analysis (measured on beams, see
    // bench/RESULTS.md): below kSimplicialFlops the simplicial LL^T has the least overhead; up to
    // kRelaxedFlops a supernodal LL^T with relaxed amalgamation (bigger supernodes, more BLAS-3)
    // is fastest; above it CHOLMOD's default supernodal amalgamation, as relaxing adds fill.
    static constexpr double kSimplicialFlops = 1e6;
    static constexpr double kRelaxedFlops = 1e9;

    void analyze(const SparseMatrix& A) {
        // The ordering: CHOLMOD's default search (AMD, and METIS too when AMD's fill is large),
        // with its postordering, on A's lower triangle.
        cholmod_common& c = m_common;
        c.nrelax[0] = 4; c.nrelax[1] = 16; c.nrelax[2] = 48;  // CHOLMOD's defaults
        c.zrelax[0] = 0.8; c.zrelax[1] = 0.1; c.zrelax[2] = 0.05;
        c.nmethods = 0;
        c.postorder = 1;
        // This pass wants the ordering, its postorder and the flop count, which CHOLMOD finds
        // from the column counts before any supernodal analysis: a simplicial pass gives the same
        // three without the supernodal symbolic factorisation that the second pass makes anyway.
        c.supernodal = CHOLMOD_SIMPLICIAL;
        c.final_asis = 1;
        if (m_factor) cholmod_free_factor(&m_factor, &c);
        cholmod_sparse view = Eigen::viewAsCholmod(A.selfadjointView<Eigen::Lower>());
        cholmod_factor* ordering = cholmod_analyze(&view, &c);
        if (!ordering) fail("CHOLMOD's analysis failed (status {})", c.status);
        const double flops = c.fl;
        const int* perm = static_cast<const int*>(ordering->Perm);
        m_perm.assign(perm, perm + A.rows());
        cholmod_free_factor(&ordering, &c);
        const int first = c.method[0].ordering;
        const int selected = c.method[c.selected].ordering;
        c.nmethods = 1;
        if (flops < kSimplicialFlops) {
            // A simplicial LL^T transposes its input once either way: A as it is, with the
            // ordering the search picked.
            m_perm.clear();
            c.method[0].ordering = selected;
            c.supernodal = CHOLMOD_SIMPLICIAL;
            c.final_asis = 0;
            c.final_ll = 1;
            m_factor = cholmod_analyze(&view, &c);
        } else {
            // The permuted lower triangle in its natural order, with the amalgamation for its
            // flop count.
            build_permuted(A);
            c.method[0].ordering = CHOLMOD_NATURAL;
            c.postorder = 0;  // the ordering above is postordered already
            c.supernodal = CHOLMOD_SUPERNODAL;
            if (flops < kRelaxedFlops) {
                c.nrelax[0] = 8; c.nrelax[1] = 32; c.nrelax[2] = 128;
                c.zrelax[0] = 0.95; c.zrelax[1] = 0.5; c.zrelax[2] = 0.2;
            }
            cholmod_sparse permuted = permuted_view();
            m_factor = cholmod_analyze(&permuted, &c);
        }
        c.nmethods = 0;
        c.method[0].ordering = first;  // CHOLMOD's default list again for the next search
        c.postorder = 1;
        if (!m_factor) fail("CHOLMOD's analysis failed (status {})", c.status);
    }

    // False when A is not positive definite.
    bool factorize(const SparseMatrix& A) {
        if (m_perm.empty()) {
            cholmod_sparse view = Eigen::viewAsCholmod(A.selfadjointView<Eigen::Lower>());
            cholmod_factorize(&view, m_factor, &m_common);
        } else {
            const double* a = A.valuePtr();
            for (size_t k = 0; k < m_from.size(); ++k) m_values[k] = a[m_from[k]];
            cholmod_sparse permuted = permuted_view();
            cholmod_factorize(&permuted, m_factor, &m_common);
        }
        return m_common.status >= CHOLMOD_OK && m_factor->minor == m_factor->n;
    }

    // X = A^-1 B, column by column of B through one call.
    MatX solve(const MatX& B) const {
        if (m_perm.empty()) {
            MatX b = B;
            cholmod_dense view = Eigen::viewAsCholmod(b);
            cholmod_dense* x = cholmod_solve(CHOLMOD_A, m_factor, &view, &m_common);
            if (!x) fail("CHOLMOD's solve failed (status {})", m_common.status);
            MatX out = Eigen::Map<const MatX>(static_cast<const double*>(x->x), B.rows(), B.cols());
            cholmod_free_dense(&x, &m_common);
            return out;
        }
        const Index n = B.rows();
        MatX y(n, B.cols());
        for (Index j = 0; j < B.cols(); ++j)
            for (Index i = 0; i < n; ++i) y(i, j) = B(m_perm[static_cast<size_t>(i)], j);
        cholmod_dense view = Eigen::viewAsCholmod(y);
        cholmod_dense* x = cholmod_solve(CHOLMOD_A, m_factor, &view, &m_common);
        if (!x) fail("CHOLMOD's solve failed (status {})", m_common.status);
        const double* xv = static_cast<const double*>(x->x);
        MatX out(n, B.cols());
        for (Index j = 0; j < B.cols(); ++j)
            for (Index i = 0; i < n; ++i) out(m_perm[static_cast<size_t>(i)], j) = xv[j * static_cast<Index>(x->d) + i];
        cholmod_free_dense(&x, &m_common);
        return out;
    }

private:
    // The lower triangle of P A P^T (B(i, j) = A(perm[i], perm[j])) from A's lower triangle, the
    // one CHOLMOD reads of a symmetric matrix, rows sorted within each column.
    void build_permuted(const SparseMatrix& A) {
        const Index n = A.rows();
        std::vector<int> inverse(static_cast<size_t>(n));
        for (Index i = 0; i < n; ++i) inverse[static_cast<size_t>(m_perm[static_cast<size_t>(i)])] = static_cast<int>(i);
        // Two counting sorts, by row and then stably by column (a transpose's cost, no
        // comparison sort): the entries in column order, rows sorted within each column.
        const int* outer = A.outerIndexPtr();
        const int* inner = A.innerIndexPtr();
        std::vector<int> col, row, from;
        col.reserve(static_cast<size_t>(A.nonZeros() / 2 + n));
        row.reserve(col.capacity());
        from.reserve(col.capacity());
        for (Index j = 0; j < n; ++j)
            for (int k = outer[j]; k < outer[j + 1]; ++k) {
                if (inner[k] < j) continue;  // A's upper triangle: CHOLMOD never reads it
                const int pi = inverse[static_cast<size_t>(inner[k])], pj = inverse[static_cast<size_t>(j)];
                const int lo = std::min(pi, pj), hi = std::max(pi, pj);
                col.push_back(lo);
                row.push_back(hi);
                from.push_back(k);
            }
        const size_t m = col.size();
        const auto counting_sort = [n, m](const std::vector<int>& key, std::vector<size_t>& order,
                                          const std::vector<size_t>& in) {
            std::vector<size_t> start(static_cast<size_t>(n + 1), 0);
            for (size_t k = 0; k < m; ++k) ++start[static_cast<size_t>(key[in[k]] + 1)];
            for (Index i = 0; i < n; ++i) start[static_cast<size_t>(i + 1)] += start[static_cast<size_t>(i)];
            order.resize(m);
            for (size_t k = 0; k < m; ++k) order[start[static_cast<size_t>(key[in[k]])]++] = in[k];
        };
        std::vector<size_t> identity(m), by_row, by_col;
        for (size_t k = 0; k < m; ++k) identity[k] = k;
        counting_sort(row, by_row, identity);
        counting_sort(col, by_col, by_row);
        m_outer.assign(static_cast<size_t>(n + 1), 0);
        m_inner.resize(m);
        m_from.resize(m);
        for (size_t k = 0; k < m; ++k) {
            const size_t e = by_col[k];
            ++m_outer[static_cast<size_t>(col[e] + 1)];
            m_inner[k] = row[e];
            m_from[k] = from[e];
        }
        for (Index j = 0; j < n; ++j) m_outer[static_cast<size_t>(j + 1)] += m_outer[static_cast<size_t>(j)];
        m_values.assign(m, 0.0);
    }

    cholmod_sparse permuted_view() {
        cholmod_sparse s{};
        s.nrow = s.ncol = m_outer.size() - 1;
        s.nzmax = m_inner.size();
        s.p = m_outer.data();
        s.i = m_inner.data();
        s.x = m_values.data();
        s.stype = -1;
        s.itype = CHOLMOD_INT;
        s.xtype = CHOLMOD_REAL;
        s.dtype = CHOLMOD_DOUBLE;
        s.sorted = 1;
        s.packed = 1;
        return s;
    }

    mutable cholmod_common m_common{};
    cholmod_factor* m_factor = nullptr;
    std::vector<int> m_perm;  // CHOLMOD's ordering of A: B = A(perm, perm); empty: A as it is
    std::vector<int> m_outer, m_inner, m_from;  // B's triangle; m_from: its entries' index in A
    std::vector<double> m_values;
};

}  // namespace
#endif

struct SparseSolver::Impl {
    using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
    std::optional<Ldlt> ldlt;
#if BCID_WITH_CHOLMOD
    std::optional<PermutedCholmod> cholmod;
#endif
    bool analyzed = false;
    bool factorized = false;
    std::uint64_t analysis_id = 0;
    Index rows = 0;
    std::vector<int> outer;  // analysed pattern, compared before each factorisation
    std::vector<int> inner;

    [[nodiscard]] bool same_pattern(const SparseMatrix& A) const {
        return A.rows() == rows && static_cast<size_t>(A.nonZeros()) == inner.size() &&
               std::equal(outer.begin(), outer.end(), A.outerIndexPtr()) &&
               std::equal(inner.begin(), inner.end(), A.innerIndexPtr());
    }
};

SparseSolver::SparseSolver(SparseBackend backend)
    : m_backend(backend), m_impl(std::make_unique<Impl>()) {
    if (backend == SparseBackend::Cholmod) {
#if BCID_WITH_CHOLMOD
        m_impl->cholmod.emplace();
#else
        fail("CHOLMOD back-end requested, but bcid was built with BCID_WITH_CHOLMOD=OFF");
#endif
    } else {
        m_impl->ldlt.emplace();
    }
}

SparseSolver::~SparseSolver() = default;
SparseSolver::SparseSolver(SparseSolver&&) noexcept = default;
SparseSolver& SparseSolver::operator=(SparseSolver&&) noexcept = default;

void SparseSolver::analyze(const SparseMatrix& A) {
    BCID_ASSERT(A.rows() == A.cols(), "matrix must be square");
#if BCID_WITH_CHOLMOD
    if (m_impl->cholmod) m_impl->cholmod->analyze(A);  // LL^T modes report non-positive-definite input
#endif
    if (m_impl->ldlt) m_impl->ldlt->analyzePattern(A);
    m_impl->analyzed = true;
    m_impl->factorized = false;
    m_impl->rows = A.rows();
    static std::atomic<std::uint64_t> analyses{0};
    m_impl->analysis_id = ++analyses;
    m_impl->outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
    m_impl->inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
}

FactorReport SparseSolver::factorize(const SparseMatrix& A) {
    BCID_ASSERT(A.isCompressed(), "factorize() needs a compressed matrix");
    if (!m_impl->analyzed || !m_impl->same_pattern(A)) analyze(A);
    m_impl->factorized = false;
    FactorReport report;
#if BCID_WITH_CHOLMOD
    if (m_impl->cholmod) {
        if (!m_impl->cholmod->factorize(A)) {
            report.message = "CHOLMOD: matrix is not positive definite";
            return report;
        }
    }
#endif
    if (m_impl->ldlt) {
        m_impl->ldlt->factorize(A);
        if (m_impl->ldlt->info() != Eigen::Success) {
            report.message = "LDL^T factorisation failed (numerical issue)";
            return report;
        }
        const VecX d = m_impl->ldlt->vectorD();
        if (!(d.minCoeff() > 0.0)) {
            report.message = "matrix is not positive definite (LDL^T pivot <= 0)";
            return report;
        }
    }
    m_impl->factorized = true;
    report.success = true;
    return report;
}

VecX SparseSolver::solve(const VecX& b) const {
    BCID_ASSERT(m_impl->factorized, "solve() before a successful factorize()");
    BCID_ASSERT(b.size() == m_impl->rows, "right-hand side size mismatch");
#if BCID_WITH_CHOLMOD
    if (m_impl->cholmod) return m_impl->cholmod->solve(MatX(b)).col(0);
#endif
    return m_impl->ldlt->solve(b);
}

MatX SparseSolver::solve(const MatX& B) const {
    BCID_ASSERT(m_impl->factorized, "solve() before a successful factorize()");
    BCID_ASSERT(B.rows() == m_impl->rows, "right-hand side size mismatch");
#if BCID_WITH_CHOLMOD
    if (m_impl->cholmod) return m_impl->cholmod->solve(B);
#endif
    return m_impl->ldlt->solve(B);
}

bool SparseSolver::factorized_with_pattern_of(const SparseMatrix& A) const {
    return m_impl->factorized && m_impl->same_pattern(A);
}

bool SparseSolver::analysed_pattern_of(const SparseMatrix& A) const {
    return m_impl->analyzed && m_impl->same_pattern(A);
}

std::uint64_t SparseSolver::analysis_id() const { return m_impl->analyzed ? m_impl->analysis_id : 0; }

Index SparseSolver::rows() const { return m_impl->rows; }

VecX solve_spd(const SparseMatrix& A, const VecX& b, SparseBackend backend) {
    SparseSolver solver(backend);
    const FactorReport r = solver.factorize(A);
    if (!r.success) fail("solve_spd: {}", r.message);
    return solver.solve(b);
}

}  // namespace bcid::linalg

// Sparse SPD solver facade; the back-ends stay behind the private implementation.
#include <bcid/linalg/sparse_solver.hpp>

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#include <Eigen/SparseCholesky>
#if BCID_WITH_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <algorithm>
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

struct SparseSolver::Impl {
    using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
    std::optional<Ldlt> ldlt;
#if BCID_WITH_CHOLMOD
    using Llt = Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower>;
    std::optional<Llt> cholmod;
    // Factorisation strategy by the flop count of the analysis (measured on beams, see
    // bench/RESULTS.md): below kSimplicialFlops the simplicial LL^T has the least overhead; up to
    // kRelaxedFlops a supernodal LL^T with relaxed amalgamation (bigger supernodes, more BLAS-3)
    // is fastest; above it CHOLMOD's default supernodal amalgamation, as relaxing adds fill.
    static constexpr double kSimplicialFlops = 1e6;
    static constexpr double kRelaxedFlops = 1e9;
    void analyze(const SparseMatrix& A) {
        cholmod_common& c = cholmod->cholmod();
        c.nrelax[0] = 4; c.nrelax[1] = 16; c.nrelax[2] = 48;  // CHOLMOD's defaults
        c.zrelax[0] = 0.8; c.zrelax[1] = 0.1; c.zrelax[2] = 0.05;
        c.nmethods = 0;  // CHOLMOD's default search: AMD, and METIS too when AMD's fill is large
        cholmod->setMode(Eigen::CholmodSupernodalLLt);
        cholmod->analyzePattern(A);
        const double flops = c.fl;
        if (flops >= kRelaxedFlops) return;
        // Analysed again for the strategy chosen: with the ordering the search picked only (the
        // search costs half of an analysis, and it would pick the same ordering again).
        const int ordering = c.method[c.selected].ordering;
        const int first = c.method[0].ordering;
        c.nmethods = 1;
        c.method[0].ordering = ordering;
        if (flops < kSimplicialFlops) {
            cholmod->setMode(Eigen::CholmodSimplicialLLt);
        } else {
            c.nrelax[0] = 8; c.nrelax[1] = 32; c.nrelax[2] = 128;
            c.zrelax[0] = 0.95; c.zrelax[1] = 0.5; c.zrelax[2] = 0.2;
        }
        cholmod->analyzePattern(A);
        c.method[0].ordering = first;
    }
#endif
    bool analyzed = false;
    bool factorized = false;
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
        m_impl->cholmod->cholmod().print = 0;  // the library never prints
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
    if (m_impl->cholmod) m_impl->analyze(A);  // LL^T modes report non-positive-definite input
#endif
    if (m_impl->ldlt) m_impl->ldlt->analyzePattern(A);
    m_impl->analyzed = true;
    m_impl->factorized = false;
    m_impl->rows = A.rows();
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
        m_impl->cholmod->factorize(A);
        if (m_impl->cholmod->info() != Eigen::Success) {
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
    if (m_impl->cholmod) return m_impl->cholmod->solve(b);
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

Index SparseSolver::rows() const { return m_impl->rows; }

VecX solve_spd(const SparseMatrix& A, const VecX& b, SparseBackend backend) {
    SparseSolver solver(backend);
    const FactorReport r = solver.factorize(A);
    if (!r.success) fail("solve_spd: {}", r.message);
    return solver.solve(b);
}

}  // namespace bcid::linalg

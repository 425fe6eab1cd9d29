// Sparse symmetric positive definite solver facade: CHOLMOD supernodal LL^T or Eigen's LDL^T.
#pragma once

#include <bcid/core/types.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace bcid::linalg {

/// Factorisation back-end. Cholmod needs the build option BCID_WITH_CHOLMOD (GPL module);
/// EigenLdlt is Eigen's simplicial LDL^T (MPL2), the permissive fallback.
enum class SparseBackend { Cholmod, EigenLdlt };

/// The back-end used when none is asked for: Cholmod when built in, else EigenLdlt.
SparseBackend default_sparse_backend();
/// Parses "cholmod" or "eigen"; throws bcid::Error otherwise or if Cholmod is not built in.
SparseBackend parse_sparse_backend(const std::string& text);
/// "cholmod" or "eigen".
std::string to_string(SparseBackend backend);

/// Outcome of a factorisation.
struct FactorReport {
    bool success = false;
    std::string message;  ///< why it failed (not positive definite, ...)
};

/// Factorises a symmetric positive definite matrix once (its lower triangle is read), then
/// solves many right-hand sides. Not copyable, movable.
class SparseSolver {
public:
    explicit SparseSolver(SparseBackend backend = default_sparse_backend());
    ~SparseSolver();
    SparseSolver(SparseSolver&&) noexcept;
    SparseSolver& operator=(SparseSolver&&) noexcept;
    SparseSolver(const SparseSolver&) = delete;
    SparseSolver& operator=(const SparseSolver&) = delete;

    /// Symbolic analysis (fill-reducing ordering) of A's pattern; done again only when asked.
    void analyze(const SparseMatrix& A);
    /// Numeric factorisation of A; analyses A's pattern first when it differs from the analysed
    /// one (compared exactly). Fails, without throwing, when A is not positive definite.
    FactorReport factorize(const SparseMatrix& A);
    /// x = A^-1 b for the last successful factorisation.
    [[nodiscard]] VecX solve(const VecX& b) const;
    /// X = A^-1 B for many right-hand sides at once (one call into the back-end).
    [[nodiscard]] MatX solve(const MatX& B) const;
    /// True when a factorisation succeeded last, of a matrix with A's pattern (so that it can
    /// precondition a solve with A, as a factorisation of a nearby matrix).
    [[nodiscard]] bool factorized_with_pattern_of(const SparseMatrix& A) const;
    /// True when A's pattern is the analysed one (compared exactly).
    [[nodiscard]] bool analysed_pattern_of(const SparseMatrix& A) const;
    /// An id of the current analysis, unique in the process (0 before the first): data a caller
    /// derives from the analysed pattern stays valid while the id and the pattern are the same.
    [[nodiscard]] std::uint64_t analysis_id() const;
    /// Rows of the factorised matrix.
    [[nodiscard]] Index rows() const;
    /// The back-end in use.
    [[nodiscard]] SparseBackend backend() const { return m_backend; }

private:
    struct Impl;
    SparseBackend m_backend;
    std::unique_ptr<Impl> m_impl;
};

/// One-shot x = A^-1 b for symmetric positive definite A; throws bcid::Error if A is not SPD.
VecX solve_spd(const SparseMatrix& A, const VecX& b,
               SparseBackend backend = default_sparse_backend());

}  // namespace bcid::linalg

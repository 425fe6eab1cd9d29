// Trailing-block inverse through CHOLMOD's constrained ordering and supernodal factor.
#include <bcid/linalg/inverse_block.hpp>

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#if BCID_WITH_CHOLMOD
#include <Eigen/CholmodSupport>

// LAPACK's inverse from a Cholesky factor (the optimised LAPACK CHOLMOD's BLAS comes with).
extern "C" void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
#endif

namespace bcid::linalg {

bool inverse_block_available() { return BCID_WITH_CHOLMOD != 0; }

MatX inverse_block(const SparseMatrix& A, const std::vector<Index>& dofs) {
#if !BCID_WITH_CHOLMOD
    (void)A;
    (void)dofs;
    fail("inverse_block needs CHOLMOD (bcid was built with BCID_WITH_CHOLMOD=OFF)");
#else
    const Index n = A.rows();
    const Index m = static_cast<Index>(dofs.size());
    BCID_ASSERT(A.cols() == n && A.isCompressed(), "square compressed matrix");
    if (m == 0) return MatX(0, 0);
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0;
    struct Finish {
        cholmod_common* c;
        cholmod_factor* L = nullptr;
        ~Finish() {
            if (L) cholmod_free_factor(&L, c);
            cholmod_finish(c);
        }
    } finish{&c};
    cholmod_sparse view = Eigen::viewAsCholmod(A.selfadjointView<Eigen::Lower>());
    // The requested dofs in constraint set 1, ordered after everything else (set 0).
    std::vector<int> member(static_cast<size_t>(n), 0);
    for (const Index d : dofs) member[static_cast<size_t>(d)] = 1;
    std::vector<int> perm(static_cast<size_t>(n));
    if (!cholmod_camd(&view, nullptr, 0, member.data(), perm.data(), &c))
        fail("inverse_block: CAMD ordering failed (CHOLMOD status {})", c.status);
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_GIVEN;
    c.postorder = 0;  // keep S last
    c.supernodal = CHOLMOD_SUPERNODAL;
    finish.L = cholmod_analyze_p(&view, perm.data(), nullptr, 0, &c);
    if (!finish.L || !cholmod_factorize(&view, finish.L, &c) || c.status == CHOLMOD_NOT_POSDEF)
        fail("inverse_block: the matrix is not positive definite");
    const cholmod_factor* L = finish.L;
    const int* Lperm = static_cast<const int*>(L->Perm);
    // Where each requested dof sits among the last m positions.
    std::vector<Index> slot(static_cast<size_t>(n), -1);
    for (Index k = n - m; k < n; ++k) slot[static_cast<size_t>(Lperm[k])] = k - (n - m);
    for (const Index d : dofs)
        if (slot[static_cast<size_t>(d)] < 0) fail("inverse_block: the ordering did not put the dofs last");
    // L22 from the supernodes: column-major blocks of nsrow rows per supernode.
    MatX L22 = MatX::Zero(m, m);
    const int* super = static_cast<const int*>(L->super);
    const int* pi = static_cast<const int*>(L->pi);
    const int* px = static_cast<const int*>(L->px);
    const int* Ls = static_cast<const int*>(L->s);
    const double* Lx = static_cast<const double*>(L->x);
    for (size_t s = 0; s < L->nsuper; ++s) {
        const int k1 = super[s], k2 = super[s + 1];
        if (k2 <= n - m) continue;
        const int nsrow = pi[s + 1] - pi[s];
        for (int j = k1; j < k2; ++j) {
            if (j < n - m) continue;
            for (int r = 0; r < nsrow; ++r) {
                const int i = Ls[pi[s] + r];
                if (i >= n - m && i >= j)
                    L22(i - (n - m), j - (n - m)) = Lx[px[s] + (j - k1) * nsrow + r];
            }
        }
    }
    // (L22 L22^T)^-1 by LAPACK's dpotri on the factor (lower triangle), then symmetrised.
    MatX& inv_slots = L22;
    const int size = static_cast<int>(m);
    int info = 0;
    dpotri_("L", &size, inv_slots.data(), &size, &info);
    if (info != 0) fail("inverse_block: LAPACK dpotri failed (info {})", info);
    inv_slots.triangularView<Eigen::StrictlyUpper>() = inv_slots.transpose();
    MatX out(m, m);
    for (Index a = 0; a < m; ++a)
        for (Index b = 0; b < m; ++b)
            out(a, b) = inv_slots(slot[static_cast<size_t>(dofs[static_cast<size_t>(a)])],
                                  slot[static_cast<size_t>(dofs[static_cast<size_t>(b)])]);
    return out;
#endif
}

}  // namespace bcid::linalg

// Internal to bcid's kernels (included by .cpp files, not installed): AVX helpers for code that
// computes four elements side by side, one per lane, and must give the one-element Eigen code's
// doubles bit for bit. GCC's and clang's vector arithmetic on __m256d is one IEEE operation per
// lane, and the AVX target has no FMA, so a product and a sum stay two roundings as in the
// scalar build. Each helper follows Eigen's order for its fixed size, found by comparing
// candidate orders with Eigen's results on random matrices (a wrong order differs on 20-90 % of
// them); the kernels' tests hold them to it (`PolarDecomposition.BatchGivesThe...`,
// `ElementStiffness.FourLanesGiveThe...`).
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define BCID_AVX_LANES 1

namespace bcid::linalg::avx {

using Lanes = __m256d;

/// True where the CPU runs AVX (checked once).
inline bool cpu_has_avx() {
    static const bool avx = __builtin_cpu_supports("avx");
    return avx;
}

/// |M|^2 over its nine entries in Eigen's order for a 3x3 (its stored entries q0..q8, column
/// major, by packets of two): ((q0 + q2) + (q4 + q6)) + ((q1 + q3) + (q5 + q7)), then + q8.
__attribute__((target("avx"))) inline Lanes squared_norm(const Lanes (&M)[3][3]) {
    Lanes q[9];
    for (int e = 0; e < 9; ++e) q[e] = M[e % 3][e / 3] * M[e % 3][e / 3];
    return (((q[0] + q[2]) + (q[4] + q[6])) + ((q[1] + q[3]) + (q[5] + q[7]))) + q[8];
}

/// A^-1 as Eigen's 3x3 inverse computes it: cofactors cof(i, j) = A(i1, j1) A(i2, j2) -
/// A(i1, j2) A(i2, j1) (i1 = i + 1, i2 = i + 2 mod 3), det = (c00 a00 + c10 a10) + c20 a20,
/// inv(i, j) = cof(j, i) (1 / det).
__attribute__((target("avx"))) inline void inverse(const Lanes (&A)[3][3], Lanes (&inv)[3][3]) {
    Lanes cof[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            cof[i][j] = A[i1][j1] * A[i2][j2] - A[i1][j2] * A[i2][j1];
        }
    const Lanes invdet = _mm256_set1_pd(1.0) / ((cof[0][0] * A[0][0] + cof[1][0] * A[1][0]) + cof[2][0] * A[2][0]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) inv[i][j] = cof[j][i] * invdet;
}

}  // namespace bcid::linalg::avx
#endif

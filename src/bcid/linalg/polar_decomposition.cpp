// Polar decomposition by SVD and the derivative of its rotation (e.g. Twigg and Kacic-Alesic,
// "Point cloud glue", 2010; McAdams et al., "Efficient elasticity for character skinning", 2011).
#include <bcid/linalg/polar_decomposition.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cstdint>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define BCID_POLAR_AVX 1
#endif

namespace bcid::linalg {

PolarDecomposition polar_decomposition(const Mat3& F) {
    if (!F.allFinite()) {
        // Eigen's SVD of a matrix with a NaN or an infinity returns whatever its unfinished sweeps
        // left, finite numbers among them (a rotation of zeros and a strain of -I were seen), which
        // would hide the non-finite input from the forces: NaN throughout instead.
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return {Mat3::Constant(nan), Mat3::Constant(nan), Mat3::Constant(nan)};
    }
    const Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 U = svd.matrixU();
    Mat3 V = svd.matrixV();
    Vec3 s = svd.singularValues();
    // Make U and V proper rotations; the sign moves onto the smallest singular value.
    if (U.determinant() < 0.0) {
        U.col(2) *= -1.0;
        s[2] *= -1.0;
    }
    if (V.determinant() < 0.0) {
        V.col(2) *= -1.0;
        s[2] *= -1.0;
    }
    PolarDecomposition p;
    p.rotation = U * V.transpose();
    p.stretch = V * s.asDiagonal() * V.transpose();
    p.strain = p.stretch - Mat3::Identity();
    return p;
}

namespace {

// R = I + Y from the converged iterate Y of F = I + H.
PolarDecomposition polar_from_iterate(const Mat3& H, const Mat3& Y) {
    const Mat3 I = Mat3::Identity();
    PolarDecomposition p;
    p.rotation = I + Y;
    // S - I = sym(R^T F) - I = sym(Y + H + Y^T H), all small terms.
    const Mat3 E = Y + H + Y.transpose() * H;
    p.strain = 0.5 * (E + E.transpose());
    p.stretch = I + p.strain;
    return p;
}

}  // namespace

PolarDecomposition polar_decomposition_near_identity(const Mat3& H) {
    const Mat3 I = Mat3::Identity();
    if (!((I + H).determinant() > 0.0)) return polar_decomposition(I + H);
    // X_k = I + Y_k; X_k+1 = (X_k + X_k^-T) / 2  <=>  Y_k+1 = (Y_k - X_k^-T Y_k^T) / 2.
    Mat3 Y = H;
    bool converged = false;
    for (int k = 0; k < 40 && !converged; ++k) {
        const Mat3 next = 0.5 * (Y - (I + Y).inverse().transpose() * Y.transpose());
        const double change = (next - Y).norm();
        Y = next;
        converged = change <= 1e-15 * Y.norm() || change == 0.0;
    }
    if (!converged) return polar_decomposition(I + H);
    return polar_from_iterate(H, Y);
}

#if BCID_POLAR_AVX
namespace {

// Four gradients' Higham iterations side by side, one per lane of an AVX register: each lane
// does the scalar iteration's arithmetic (polar_decomposition_near_identity) in its order, so
// that every lane's doubles are the scalar function's, bit for bit. AVX without FMA: a product
// and a sum stay two roundings, as in the scalar build. The order of each sum is Eigen's for
// these fixed sizes: a determinant (c0 a0 + c1 a1) + c2 a2, a 3x3 product's entry
// x0 + (x1 + x2), a squared norm over the nine stored entries
// ((q0 + q2) + (q4 + q6)) + ((q1 + q3) + (q5 + q7)) + q8 (test `PolarDecomposition.*Batch*`).
__attribute__((target("avx"))) inline __m256d squared_norm(const __m256d (&q)[9]) {
    const __m256d a = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(q[0], q[0]), _mm256_mul_pd(q[2], q[2])),
                                    _mm256_add_pd(_mm256_mul_pd(q[4], q[4]), _mm256_mul_pd(q[6], q[6])));
    const __m256d b = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(q[1], q[1]), _mm256_mul_pd(q[3], q[3])),
                                    _mm256_add_pd(_mm256_mul_pd(q[5], q[5]), _mm256_mul_pd(q[7], q[7])));
    return _mm256_add_pd(_mm256_add_pd(a, b), _mm256_mul_pd(q[8], q[8]));
}

// Converged lanes' iterates in Y (column-major, lane l = gradient l); returns the lanes that
// converged within the scalar function's 40 iterations (bit l).
__attribute__((target("avx"))) unsigned iterate_four(const Mat3* const (&H)[4], unsigned lanes, Mat3 (&Y_out)[4]) {
    alignas(32) double in[9][4];
    for (int l = 0; l < 4; ++l)
        for (int e = 0; e < 9; ++e) in[e][l] = (lanes >> l) & 1u ? H[l]->data()[e] : 0.0;
    __m256d Y[9];
    for (int e = 0; e < 9; ++e) Y[e] = _mm256_load_pd(in[e]);
    const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd(), half = _mm256_set1_pd(0.5);
    const __m256d tolerance = _mm256_set1_pd(1e-15);
    const auto at = [](int i, int j) { return i + 3 * j; };
    __m256d active = _mm256_castsi256_pd(_mm256_set_epi64x(-static_cast<std::int64_t>((lanes >> 3) & 1u),
                                                           -static_cast<std::int64_t>((lanes >> 2) & 1u),
                                                           -static_cast<std::int64_t>((lanes >> 1) & 1u),
                                                           -static_cast<std::int64_t>(lanes & 1u)));
    unsigned converged = 0;
    for (int k = 0; k < 40 && _mm256_movemask_pd(active) != 0; ++k) {
        __m256d A[9];
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) A[at(i, j)] = _mm256_add_pd(i == j ? one : zero, Y[at(i, j)]);
        // cof(i, j) = A(i1, j1) A(i2, j2) - A(i1, j2) A(i2, j1), i1 = i + 1, i2 = i + 2 (mod 3).
        __m256d cof[9];
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
                cof[at(i, j)] = _mm256_sub_pd(_mm256_mul_pd(A[at(i1, j1)], A[at(i2, j2)]),
                                              _mm256_mul_pd(A[at(i1, j2)], A[at(i2, j1)]));
            }
        const __m256d det = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(cof[at(0, 0)], A[at(0, 0)]), _mm256_mul_pd(cof[at(1, 0)], A[at(1, 0)])),
            _mm256_mul_pd(cof[at(2, 0)], A[at(2, 0)]));
        const __m256d invdet = _mm256_div_pd(one, det);
        __m256d inv[9];  // inv(i, j) = cof(j, i) / det
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) inv[at(i, j)] = _mm256_mul_pd(cof[at(j, i)], invdet);
        // next = (Y - inv^T Y^T) / 2; (inv^T Y^T)(i, j) = sum_k inv(k, i) Y(j, k).
        __m256d next[9], diff[9];
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const __m256d x0 = _mm256_mul_pd(inv[at(0, i)], Y[at(j, 0)]);
                const __m256d x1 = _mm256_mul_pd(inv[at(1, i)], Y[at(j, 1)]);
                const __m256d x2 = _mm256_mul_pd(inv[at(2, i)], Y[at(j, 2)]);
                const __m256d m = _mm256_add_pd(x0, _mm256_add_pd(x1, x2));
                next[at(i, j)] = _mm256_mul_pd(half, _mm256_sub_pd(Y[at(i, j)], m));
            }
        for (int e = 0; e < 9; ++e) diff[e] = _mm256_sub_pd(next[e], Y[e]);
        const __m256d change = _mm256_sqrt_pd(squared_norm(diff));
        const __m256d size = _mm256_sqrt_pd(squared_norm(next));
        for (int e = 0; e < 9; ++e) Y[e] = _mm256_blendv_pd(Y[e], next[e], active);
        const __m256d done = _mm256_or_pd(_mm256_cmp_pd(change, _mm256_mul_pd(tolerance, size), _CMP_LE_OQ),
                                          _mm256_cmp_pd(change, zero, _CMP_EQ_OQ));
        converged |= static_cast<unsigned>(_mm256_movemask_pd(_mm256_and_pd(active, done)));
        active = _mm256_andnot_pd(done, active);
    }
    alignas(32) double out[9][4];
    for (int e = 0; e < 9; ++e) _mm256_store_pd(out[e], Y[e]);
    for (int l = 0; l < 4; ++l)
        for (int e = 0; e < 9; ++e) Y_out[l].data()[e] = out[e][l];
    return converged;
}

bool has_avx() {
    static const bool avx = __builtin_cpu_supports("avx");
    return avx;
}

}  // namespace
#endif

void polar_decompositions_near_identity(const Mat3* H, PolarDecomposition* out, Index count) {
    Index first = 0;
#if BCID_POLAR_AVX
    if (has_avx()) {
        const Mat3 I = Mat3::Identity();
        for (; first + 4 <= count; first += 4) {
            const Mat3* const group[4] = {H + first, H + first + 1, H + first + 2, H + first + 3};
            // The scalar function's first test, lane by lane: det F <= 0 (or NaN) goes to the SVD.
            unsigned lanes = 0;
            for (unsigned l = 0; l < 4; ++l)
                if ((I + *group[l]).determinant() > 0.0) lanes |= 1u << l;
            Mat3 Y[4];
            const unsigned converged = lanes != 0 ? iterate_four(group, lanes, Y) : 0u;
            for (unsigned l = 0; l < 4; ++l)
                out[first + l] = (converged >> l) & 1u ? polar_from_iterate(*group[l], Y[l])
                                                       : polar_decomposition(I + *group[l]);
        }
    }
#endif
    for (Index i = first; i < count; ++i) out[i] = polar_decomposition_near_identity(H[i]);
}

Vec3 axial(const Mat3& M) {
    return 0.5 * Vec3(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Mat3 cross_matrix(const Vec3& w) {
    Mat3 m;
    m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
    return m;
}

Mat3 polar_rotation_derivative(const PolarDecomposition& polar, const Mat3& dF) {
    // From dF = dR S + R dS with R^T dR = [w]x skew and dS symmetric:
    // R^T dF - dF^T R = [w]x S + S [w]x = [(tr(S) I - S) w]x.
    const Mat3& S = polar.stretch;
    const Mat3 A = polar.rotation.transpose() * dF;
    const Mat3 G = S.trace() * Mat3::Identity() - S;
    const Vec3 w = G.inverse() * (2.0 * axial(A));
    return polar.rotation * cross_matrix(w);
}

}  // namespace bcid::linalg

// Polar decomposition by SVD and the derivative of its rotation (e.g. Twigg and Kacic-Alesic,
// "Point cloud glue", 2010; McAdams et al., "Efficient elasticity for character skinning", 2011).
#include <bcid/linalg/polar_decomposition.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cstdint>
#include <limits>

#include <bcid/linalg/avx_lanes.inl>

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

#if BCID_AVX_LANES
namespace {

using avx::Lanes;

// Four gradients' Higham iterations side by side, one per lane (avx_lanes.inl): each lane does
// polar_decomposition_near_identity's arithmetic in its order, bit for bit. The product
// inv^T Y^T of transposed operands sums x0 + (x1 + x2) in every entry.
// Converged lanes' iterates in Y_out; returns the lanes (bit l) that converged within the scalar
// function's 40 iterations.
__attribute__((target("avx"))) unsigned iterate_four(const Mat3* const (&H)[4], unsigned lanes, Mat3 (&Y_out)[4]) {
    const auto lane_of = [&](int l, int i, int j) { return (lanes >> l) & 1u ? (*H[l])(i, j) : 0.0; };
    Lanes Y[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            Y[i][j] = _mm256_setr_pd(lane_of(0, i, j), lane_of(1, i, j), lane_of(2, i, j), lane_of(3, i, j));
    const Lanes one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd(), half = _mm256_set1_pd(0.5);
    const Lanes tolerance = _mm256_set1_pd(1e-15);
    Lanes active = _mm256_castsi256_pd(_mm256_set_epi64x(-static_cast<std::int64_t>((lanes >> 3) & 1u),
                                                         -static_cast<std::int64_t>((lanes >> 2) & 1u),
                                                         -static_cast<std::int64_t>((lanes >> 1) & 1u),
                                                         -static_cast<std::int64_t>(lanes & 1u)));
    unsigned converged = 0;
    for (int k = 0; k < 40 && _mm256_movemask_pd(active) != 0; ++k) {
        // next = (Y - (I + Y)^-T Y^T) / 2; ((I + Y)^-T Y^T)(i, j) = sum_k inv(k, i) Y(j, k).
        Lanes A[3][3], inv[3][3], next[3][3], diff[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) A[i][j] = (i == j ? one : zero) + Y[i][j];
        avx::inverse(A, inv);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                const Lanes m = inv[0][i] * Y[j][0] + (inv[1][i] * Y[j][1] + inv[2][i] * Y[j][2]);
                next[i][j] = half * (Y[i][j] - m);
                diff[i][j] = next[i][j] - Y[i][j];
            }
        const Lanes change = _mm256_sqrt_pd(avx::squared_norm(diff));
        const Lanes size = _mm256_sqrt_pd(avx::squared_norm(next));
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) Y[i][j] = _mm256_blendv_pd(Y[i][j], next[i][j], active);
        const Lanes done = _mm256_or_pd(_mm256_cmp_pd(change, tolerance * size, _CMP_LE_OQ),
                                        _mm256_cmp_pd(change, zero, _CMP_EQ_OQ));
        converged |= static_cast<unsigned>(_mm256_movemask_pd(_mm256_and_pd(active, done)));
        active = _mm256_andnot_pd(done, active);
    }
    alignas(32) double out[3][3][4];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) _mm256_store_pd(out[i][j], Y[i][j]);
    for (int l = 0; l < 4; ++l)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) Y_out[l](i, j) = out[i][j][l];
    return converged;
}

}  // namespace
#endif

void polar_decompositions_near_identity(const Mat3* H, PolarDecomposition* out, Index count) {
    Index first = 0;
#if BCID_AVX_LANES
    if (avx::cpu_has_avx()) {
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

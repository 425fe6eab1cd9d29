// Element force and stiffness of the constant-strain tet from the material kernel.
#include <bcid/fem/element_stiffness.hpp>

#include <cmath>
#include <optional>

#include <bcid/linalg/avx_lanes.inl>

namespace bcid::fem {

Vec12 element_force(const TetShape& shape, const Mat3& first_piola) {
    Vec12 f;
    for (int a = 0; a < 4; ++a)
        f.segment<3>(3 * a) = -shape.rest_volume * (first_piola * shape.grad.row(a).transpose());
    return f;
}

Mat12 element_stiffness(const TetShape& shape, const Mat9& dP_dF) {
    // K_e = V G^T H G with G(i + 3j, 3a + i) = grad_a,j, using G's sparsity: first
    // HG_b = sum_l grad_b,l H(:, 3l..3l+2) (9 x 3 per node b), then
    // K_e(3a.., :) = V sum_j grad_a,j HG(3j..3j+2, :).
    Eigen::Matrix<double, 9, 12> HG;
    for (int b = 0; b < 4; ++b)
        HG.middleCols<3>(3 * b) = shape.grad(b, 0) * dP_dF.middleCols<3>(0) +
                                  shape.grad(b, 1) * dP_dF.middleCols<3>(3) +
                                  shape.grad(b, 2) * dP_dF.middleCols<3>(6);
    Mat12 K;
    const double V = shape.rest_volume;
    for (int a = 0; a < 4; ++a)
        K.middleRows<3>(3 * a) = V * (shape.grad(a, 0) * HG.middleRows<3>(0) +
                                      shape.grad(a, 1) * HG.middleRows<3>(3) +
                                      shape.grad(a, 2) * HG.middleRows<3>(6));
    return K;
}

Mat12 corotated_element_stiffness(const TetShape& shape, const CorotatedStress& s, const Lame& lame,
                                  Tangent tangent, bool* fell_back) {
    if (tangent == Tangent::Projected) return element_stiffness(shape, corotated_tangent(s, lame, tangent, fell_back));
    return corotated_element_stiffness(shape, CorotatedState{s.polar.rotation, s.strain}, lame, tangent, fell_back);
}

Mat12 corotated_element_stiffness(const TetShape& shape, const CorotatedState& kept, const Lame& lame,
                                  Tangent tangent, bool* fell_back) {
    if (tangent == Tangent::Projected)
        return element_stiffness(shape, corotated_tangent(corotated_stress_from_state(kept, lame), lame, tangent, fell_back));
    // dP = R [2 mu A + lambda tr(A) I + Omega (sigma - 2 mu S)] with A = R^T dF, Omega = [w]x,
    // w = G^-1 2 axial(A), and sigma - 2 mu S = (lambda tr(S - I) - 2 mu) I = c I.
    const Mat3& R = kept.rotation;
    Mat3 G_inv = 0.5 * Mat3::Identity();
    double c = -2.0 * lame.mu;
    if (tangent == Tangent::Consistent) {
        if (const std::optional<Mat3> inverse = rotation_variation_inverse_of_strain(kept.strain)) {
            G_inv = *inverse;
            c = lame.lambda * kept.strain.trace() - 2.0 * lame.mu;
        } else if (fell_back) {
            *fell_back = true;
        }
    }
    const double V = shape.rest_volume;
    const Mat3 N = -c * V * (R * G_inv * R.transpose());
    Eigen::Matrix<double, 3, 4> h;
    for (int a = 0; a < 4; ++a) h.col(a) = R * shape.grad.row(a).transpose();
    // N [h_b]x for each b, then [h_a]x N [h_b]x for a <= b, with the cross matrices' zeros left
    // out: each entry of those products has two non-zero terms, which give the same sum in any
    // order, so the entries are those of the full 3x3 products, bit for bit.
    Mat3 NX[4];
    for (int b = 0; b < 4; ++b) {
        const double x = h(0, b), y = h(1, b), z = h(2, b);
        for (int i = 0; i < 3; ++i) {
            NX[b](i, 0) = N(i, 1) * z - N(i, 2) * y;
            NX[b](i, 1) = N(i, 2) * x - N(i, 0) * z;
            NX[b](i, 2) = N(i, 0) * y - N(i, 1) * x;
        }
    }
    Mat12 K;
    const double two_mu_V = 2.0 * lame.mu * V, lambda_V = lame.lambda * V;
    for (int a = 0; a < 4; ++a) {
        const double x = h(0, a), y = h(1, a), z = h(2, a);
        const double lx = lambda_V * x, ly = lambda_V * y, lz = lambda_V * z;
        for (int b = a; b < 4; ++b) {
            const Mat3& M = NX[b];
            Mat3 block;
            for (int j = 0; j < 3; ++j) {
                const double hb = h(j, b);
                block(0, j) = (y * M(2, j) - z * M(1, j)) + lx * hb;
                block(1, j) = (z * M(0, j) - x * M(2, j)) + ly * hb;
                block(2, j) = (x * M(1, j) - y * M(0, j)) + lz * hb;
            }
            block.diagonal().array() += two_mu_V * h.col(a).dot(h.col(b));
            K.block<3, 3>(3 * a, 3 * b) = block;
            if (b != a) K.block<3, 3>(3 * b, 3 * a) = block.transpose();
        }
    }
    return K;
}

#if BCID_AVX_LANES
namespace {

using linalg::avx::Lanes;

// A 3x3 product's entries in Eigen's order for these fixed sizes (a column-major left side is
// read by packets of two rows): rows 0 and 1 (x0 + x1) + x2, row 2 x0 + (x1 + x2). Found by
// comparing candidate orders with Eigen's results on random matrices; the test
// `ElementStiffness.FourLanesGiveTheFunctionsDoublesBitForBit` holds the kernel to them.
__attribute__((target("avx"))) inline Lanes product_entry(int i, Lanes x0, Lanes x1, Lanes x2) {
    return i < 2 ? (x0 + x1) + x2 : x0 + (x1 + x2);
}

__attribute__((target("avx"))) void stiffness_four(const TetShape* const (&shapes)[4],
                                                   const CorotatedState* const (&kept)[4],
                                                   const Mat3 (&G_inv)[4], const double (&scale)[4],
                                                   const double (&two_mu_V)[4], const double (&lambda_V)[4],
                                                   StiffnessLanes& out) {
    Lanes R[3][3], G[3][3], grad[4][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[i][j] = _mm256_setr_pd(kept[0]->rotation(i, j), kept[1]->rotation(i, j), kept[2]->rotation(i, j),
                                     kept[3]->rotation(i, j));
            G[i][j] = _mm256_setr_pd(G_inv[0](i, j), G_inv[1](i, j), G_inv[2](i, j), G_inv[3](i, j));
        }
    for (int a = 0; a < 4; ++a)
        for (int j = 0; j < 3; ++j)
            grad[a][j] = _mm256_setr_pd(shapes[0]->grad(a, j), shapes[1]->grad(a, j), shapes[2]->grad(a, j),
                                        shapes[3]->grad(a, j));
    const Lanes s = _mm256_loadu_pd(scale);
    const Lanes tmv = _mm256_loadu_pd(two_mu_V);
    const Lanes lv = _mm256_loadu_pd(lambda_V);
    // N = s (R G^-1 R^T), s = -c V, which Eigen evaluates as ((s R) G^-1) R^T (it moves a
    // scalar factor of a product onto the product's left side).
    Lanes sR[3][3], T[3][3], N[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) sR[i][j] = s * R[i][j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) T[i][j] = product_entry(i, sR[i][0] * G[0][j], sR[i][1] * G[1][j], sR[i][2] * G[2][j]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) N[i][j] = product_entry(i, T[i][0] * R[j][0], T[i][1] * R[j][1], T[i][2] * R[j][2]);
    // h_a = R grad_a.
    Lanes h[3][4];
    for (int a = 0; a < 4; ++a)
        for (int i = 0; i < 3; ++i) h[i][a] = product_entry(i, R[i][0] * grad[a][0], R[i][1] * grad[a][1], R[i][2] * grad[a][2]);
    Lanes NX[4][3][3];
    for (int b = 0; b < 4; ++b) {
        const Lanes x = h[0][b], y = h[1][b], z = h[2][b];
        for (int i = 0; i < 3; ++i) {
            NX[b][i][0] = N[i][1] * z - N[i][2] * y;
            NX[b][i][1] = N[i][2] * x - N[i][0] * z;
            NX[b][i][2] = N[i][0] * y - N[i][1] * x;
        }
    }
    for (int a = 0; a < 4; ++a) {
        const Lanes x = h[0][a], y = h[1][a], z = h[2][a];
        const Lanes lx = lv * x, ly = lv * y, lz = lv * z;
        for (int b = a; b < 4; ++b) {
            const Lanes(&M)[3][3] = NX[b];
            Lanes block[3][3];
            for (int j = 0; j < 3; ++j) {
                const Lanes hb = h[j][b];
                block[0][j] = (y * M[2][j] - z * M[1][j]) + lx * hb;
                block[1][j] = (z * M[0][j] - x * M[2][j]) + ly * hb;
                block[2][j] = (x * M[1][j] - y * M[0][j]) + lz * hb;
            }
            // h_a . h_b in Eigen's order for a 3-vector's dot product: (y0 + y1) + y2.
            const Lanes d = tmv * ((h[0][a] * h[0][b] + h[1][a] * h[1][b]) + h[2][a] * h[2][b]);
            for (int i = 0; i < 3; ++i) block[i][i] = block[i][i] + d;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    _mm256_store_pd(out.entry[3 * a + i + 12 * (3 * b + j)], block[i][j]);
                    if (b != a) _mm256_store_pd(out.entry[3 * b + j + 12 * (3 * a + i)], block[i][j]);
                }
        }
    }
}

// Eigen's term g0a (g1b g2c - g1c g2b) of a 3x3 determinant.
__attribute__((target("avx"))) inline Lanes determinant_term(const Lanes (&G)[3][3], int a, int b, int c) {
    return G[0][a] * (G[1][b] * G[2][c] - G[1][c] * G[2][b]);
}

// rotation_variation_inverse_of_strain of four elements: G^-1 in G_inv[l] where lane l's G passes
// the function's test (bit l of the result), in Eigen's orders: tr(S) = s00 + (s11 + s22), the
// determinant (h012 - h102) + h201 with h_abc = g0a (g1b g2c - g1c g2b), the norm and the
// inverse of avx_lanes.inl.
__attribute__((target("avx"))) unsigned rotation_variation_inverse_four(const CorotatedState* const (&kept)[4],
                                                                        Mat3 (&G_inv)[4]) {
    const Lanes one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    Lanes S[3][3], G[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            S[i][j] = _mm256_setr_pd(kept[0]->strain(i, j), kept[1]->strain(i, j), kept[2]->strain(i, j),
                                     kept[3]->strain(i, j)) +
                      (i == j ? one : zero);
    const Lanes trace = S[0][0] + (S[1][1] + S[2][2]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) G[i][j] = trace * (i == j ? one : zero) - S[i][j];
    const Lanes det = (determinant_term(G, 0, 1, 2) - determinant_term(G, 1, 0, 2)) + determinant_term(G, 2, 0, 1);
    const Lanes scale = _mm256_sqrt_pd(linalg::avx::squared_norm(G)) / _mm256_set1_pd(std::sqrt(3.0));
    const Lanes threshold = ((_mm256_set1_pd(1e-9) * scale) * scale) * scale;
    const Lanes magnitude = _mm256_andnot_pd(_mm256_set1_pd(-0.0), det);
    const unsigned invertible = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(magnitude, threshold, _CMP_GT_OQ)));
    Lanes inv[3][3];
    linalg::avx::inverse(G, inv);
    alignas(32) double out[3][3][4];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) _mm256_store_pd(out[i][j], inv[i][j]);
    for (int l = 0; l < 4; ++l)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) G_inv[l](i, j) = out[i][j][l];
    return invertible;
}

}  // namespace
#endif

bool corotated_element_stiffness_four(const TetShape* const (&shapes)[4], const CorotatedState* const (&kept)[4],
                                      const Lame& lame, Tangent tangent, StiffnessLanes& out, bool (&fell_back)[4]) {
#if BCID_AVX_LANES
    if (!linalg::avx::cpu_has_avx() || tangent == Tangent::Projected) return false;
    // Per element as corotated_element_stiffness: G^-1 and c, with the same fallback.
    Mat3 G_inv[4];
    const unsigned invertible = tangent == Tangent::Consistent ? rotation_variation_inverse_four(kept, G_inv) : 0u;
    double scale[4], two_mu_V[4], lambda_V[4];
    for (int l = 0; l < 4; ++l) {
        fell_back[l] = false;
        double c = -2.0 * lame.mu;
        if (tangent == Tangent::Consistent && ((invertible >> l) & 1u) != 0) {
            c = lame.lambda * kept[l]->strain.trace() - 2.0 * lame.mu;
        } else {
            G_inv[l] = 0.5 * Mat3::Identity();
            fell_back[l] = tangent == Tangent::Consistent;
        }
        const double V = shapes[l]->rest_volume;
        scale[l] = -c * V;
        two_mu_V[l] = 2.0 * lame.mu * V;
        lambda_V[l] = lame.lambda * V;
    }
    stiffness_four(shapes, kept, G_inv, scale, two_mu_V, lambda_V, out);
    return true;
#else
    (void)shapes, (void)kept, (void)lame, (void)tangent, (void)out, (void)fell_back;
    return false;
#endif
}

Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame) {
    const CorotatedStress rest = corotated_stress(Mat3::Identity(), lame);
    return element_stiffness(shape, corotated_tangent(rest, lame, Tangent::RotatedLinear));
}

}  // namespace bcid::fem

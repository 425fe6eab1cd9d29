// Element force and stiffness of the constant-strain tet from the material kernel.
#include <bcid/fem/element_stiffness.hpp>

#include <optional>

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

Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame) {
    const CorotatedStress rest = corotated_stress(Mat3::Identity(), lame);
    return element_stiffness(shape, corotated_tangent(rest, lame, Tangent::RotatedLinear));
}

}  // namespace bcid::fem

// Element force and stiffness of the constant-strain tet from the material kernel.
#include <bcid/fem/element_stiffness.hpp>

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

Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame) {
    const CorotatedStress rest = corotated_stress(Mat3::Identity(), lame);
    return element_stiffness(shape, corotated_tangent(rest, lame, Tangent::RotatedLinear));
}

}  // namespace bcid::fem

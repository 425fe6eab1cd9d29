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
    const Mat9x12 G = deformation_gradient_map(shape);
    return shape.rest_volume * (G.transpose() * (dP_dF * G));
}

Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame) {
    const CorotatedStress rest = corotated_stress(Mat3::Identity(), lame);
    return element_stiffness(shape, corotated_tangent(rest, lame, Tangent::RotatedLinear));
}

}  // namespace bcid::fem

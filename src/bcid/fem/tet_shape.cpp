// Linear tetrahedron kinematics (constant-strain element).
#include <bcid/fem/tet_shape.hpp>

namespace bcid::fem {

TetShape tet_shape(const Vec3& X0, const Vec3& X1, const Vec3& X2, const Vec3& X3) {
    Mat3 Dm;
    Dm << X1 - X0, X2 - X0, X3 - X0;
    TetShape s;
    s.Dm_inv = Dm.inverse();
    s.rest_volume = Dm.determinant() / 6.0;
    // N_1..N_3 gradients are the rows of Dm^-1; N_0 = 1 - N_1 - N_2 - N_3.
    s.grad.row(1) = s.Dm_inv.row(0);
    s.grad.row(2) = s.Dm_inv.row(1);
    s.grad.row(3) = s.Dm_inv.row(2);
    s.grad.row(0) = -(s.grad.row(1) + s.grad.row(2) + s.grad.row(3));
    return s;
}

Mat3 deformation_gradient(const TetShape& shape, const Vec3& x0, const Vec3& x1, const Vec3& x2,
                          const Vec3& x3) {
    Mat3 Ds;
    Ds << x1 - x0, x2 - x0, x3 - x0;
    return Ds * shape.Dm_inv;
}

Mat9x12 deformation_gradient_map(const TetShape& shape) {
    // F_ij = sum_a x_a,i grad_a,j  ->  d vec(F)_(i + 3 j) / d x_(3 a + i) = grad_a,j.
    Mat9x12 G = Mat9x12::Zero();
    for (int a = 0; a < 4; ++a)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) G(i + 3 * j, 3 * a + i) = shape.grad(a, j);
    return G;
}

}  // namespace bcid::fem

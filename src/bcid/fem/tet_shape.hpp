// Rest-shape quantities of a linear tetrahedron: volume, shape-function gradients, F.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::fem {

/// Rest shape of one linear tet: Dm^-1 and rest volume.
struct TetShape {
    Mat3 Dm_inv;                        ///< inverse of [X1-X0, X2-X0, X3-X0] (1/m)
    double rest_volume = 0.0;           ///< m^3, positive for a valid tet
    Eigen::Matrix<double, 4, 3> grad;   ///< row a: rest gradient of shape function N_a (1/m)
};

/// Rest shape of the tet (X0, X1, X2, X3) (m); the caller guarantees a non-degenerate tet.
TetShape tet_shape(const Vec3& X0, const Vec3& X1, const Vec3& X2, const Vec3& X3);

/// Deformation gradient F = Ds Dm^-1 from current positions (x0..x3, m).
Mat3 deformation_gradient(const TetShape& shape, const Vec3& x0, const Vec3& x1, const Vec3& x2,
                          const Vec3& x3);

/// The 9x12 matrix G with vec(F) = G x_e (vec column-major, x_e = [x0; x1; x2; x3]).
Mat9x12 deformation_gradient_map(const TetShape& shape);

}  // namespace bcid::fem

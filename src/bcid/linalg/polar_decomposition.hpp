// Rotation-variant polar decomposition F = R S of a 3x3 matrix, with R a proper rotation.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::linalg {

/// F = rotation * stretch with det(rotation) = +1 and stretch symmetric (it has a negative
/// eigenvalue when det F < 0).
struct PolarDecomposition {
    Mat3 rotation;
    Mat3 stretch;
    Mat3 strain;  ///< stretch - I, computed without cancellation when F = I + H with H small
};

/// Polar decomposition of F by SVD (F = U diag(s) V^T, signs fixed so that det U = det V = 1,
/// R = U V^T, S = V diag(s) V^T); accurate to rounding for any finite F, including inverted ones.
/// A non-finite F gives NaN throughout.
PolarDecomposition polar_decomposition(const Mat3& F);

/// Polar decomposition of F = I + H from the displacement gradient H. For det F > 0 it runs
/// Higham's Newton iteration X <- (X + X^-T) / 2 on Y = X - I, so that R - I and S - I keep
/// their relative accuracy when H is small (SVD of F would lose the digits of a 1e-8 strain);
/// otherwise, or if the iteration stalls, it is polar_decomposition(I + H).
PolarDecomposition polar_decomposition_near_identity(const Mat3& H);

/// out[i] = polar_decomposition_near_identity(H[i]) for i < count, the same doubles bit for bit;
/// on CPUs with AVX four gradients' iterations run side by side.
void polar_decompositions_near_identity(const Mat3* H, PolarDecomposition* out, Index count);

/// Directional derivative dR of the polar rotation at F = R S along dF (3x3, same frame):
/// dR = R [w]x with (tr(S) I - S) w = axial(R^T dF - dF^T R). Requires tr(S) I - S to be
/// invertible (true whenever the two smallest signed singular values do not sum to zero).
Mat3 polar_rotation_derivative(const PolarDecomposition& polar, const Mat3& dF);

/// Axial vector w of the skew part of M: skew(M) = [w]x, w = 0.5 (M21 - M12, M02 - M20, M10 - M01).
Vec3 axial(const Mat3& M);

/// Cross-product matrix [w]x with [w]x v = w x v.
Mat3 cross_matrix(const Vec3& w);

}  // namespace bcid::linalg

// Polar decomposition by SVD and the derivative of its rotation (e.g. Twigg and Kacic-Alesic,
// "Point cloud glue", 2010; McAdams et al., "Efficient elasticity for character skinning", 2011).
#include <bcid/linalg/polar_decomposition.hpp>

#include <Eigen/SVD>

namespace bcid::linalg {

PolarDecomposition polar_decomposition(const Mat3& F) {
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
    PolarDecomposition p;
    p.rotation = I + Y;
    // S - I = sym(R^T F) - I = sym(Y + H + Y^T H), all small terms.
    const Mat3 E = Y + H + Y.transpose() * H;
    p.strain = 0.5 * (E + E.transpose());
    p.stretch = I + p.strain;
    return p;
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

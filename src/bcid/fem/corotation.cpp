// Co-rotational material kernel. For an isotropic law sigma commutes with S, so P = R sigma is
// the exact gradient of psi(F) = mu |S - I|^2 + lambda/2 tr(S - I)^2 and the force
// -R K_e (R^T x - X) of Mueller and Gross is conservative; its exact tangent adds the dR term.
#include <bcid/fem/corotation.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace bcid::fem {

CorotatedStress corotated_stress(const Mat3& F, const Lame& lame) {
    return corotated_stress_from_gradient(F - Mat3::Identity(), lame);
}

CorotatedStress corotated_stress_from_gradient(const Mat3& H, const Lame& lame) {
    return corotated_stress_from_polar(linalg::polar_decomposition_near_identity(H), lame);
}

CorotatedStress corotated_stress_from_polar(const linalg::PolarDecomposition& polar, const Lame& lame) {
    CorotatedStress s;
    s.polar = polar;
    s.strain = 0.5 * (s.polar.strain + s.polar.strain.transpose());
    const double tr = s.strain.trace();
    s.stress = corotated_stress_of_strain(s.strain, lame);
    s.first_piola = s.polar.rotation * s.stress;
    s.energy_density = lame.mu * s.strain.squaredNorm() + 0.5 * lame.lambda * tr * tr;
    return s;
}

Mat3 corotated_stress_of_strain(const Mat3& strain, const Lame& lame) {
    return 2.0 * lame.mu * strain + lame.lambda * strain.trace() * Mat3::Identity();
}

CorotatedStress corotated_stress_from_state(const CorotatedState& kept, const Lame& lame) {
    CorotatedStress s;
    s.polar.rotation = kept.rotation;
    s.polar.strain = kept.strain;
    s.polar.stretch = Mat3::Identity() + kept.strain;
    s.strain = kept.strain;
    s.stress = corotated_stress_of_strain(kept.strain, lame);
    s.first_piola = kept.rotation * s.stress;
    return s;
}

std::optional<Mat3> rotation_variation_inverse(const CorotatedStress& s) {
    return rotation_variation_inverse_of_strain(s.strain);
}

std::optional<Mat3> rotation_variation_inverse_of_strain(const Mat3& strain) {
    // G's eigenvalues are the sums of pairs of signed singular values of F; it is (nearly)
    // singular only for badly inverted elements.
    const Mat3 S = strain + Mat3::Identity();
    const Mat3 G = S.trace() * Mat3::Identity() - S;
    const double det = G.determinant();
    const double scale = G.norm() / std::sqrt(3.0);
    if (!(std::abs(det) > 1e-9 * scale * scale * scale)) return std::nullopt;
    return G.inverse();
}

Mat9 corotated_tangent(const CorotatedStress& s, const Lame& lame, Tangent tangent,
                       bool* fell_back) {
    const Mat3& R = s.polar.rotation;
    const Mat3 S = s.strain + Mat3::Identity();
    Mat3 G_inv;
    bool use_consistent = tangent != Tangent::RotatedLinear;
    if (use_consistent) {
        if (const std::optional<Mat3> inverse = rotation_variation_inverse(s)) {
            G_inv = *inverse;
        } else {
            use_consistent = false;
            if (fell_back) *fell_back = true;
        }
    }
    Mat9 H;
    for (int l = 0; l < 3; ++l)
        for (int k = 0; k < 3; ++k) {
            // dF = e_k e_l^T  ->  A = R^T dF has column l equal to row k of R.
            Mat3 A = Mat3::Zero();
            A.col(l) = R.row(k).transpose();
            Mat3 dP;
            if (use_consistent) {
                const Vec3 w = G_inv * (2.0 * linalg::axial(A));
                const Mat3 Omega = linalg::cross_matrix(w);
                const Mat3 dS = A - Omega * S;
                const Mat3 dsigma =
                    2.0 * lame.mu * dS + lame.lambda * dS.trace() * Mat3::Identity();
                dP = R * (Omega * s.stress + dsigma);
            } else {
                const Mat3 symA = 0.5 * (A + A.transpose());
                dP = R * (2.0 * lame.mu * symA + lame.lambda * A.trace() * Mat3::Identity());
            }
            H.col(k + 3 * l) = Eigen::Map<const Vec9>(dP.data());
        }
    if (tangent == Tangent::Projected && use_consistent) {
        const Eigen::SelfAdjointEigenSolver<Mat9> eig(0.5 * (H + H.transpose()));
        if (eig.eigenvalues().minCoeff() < 0.0)
            H = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
    }
    return H;
}

double von_mises(const Mat3& stress) {
    const Mat3 dev = stress - stress.trace() / 3.0 * Mat3::Identity();
    return std::sqrt(1.5 * dev.squaredNorm());
}

}  // namespace bcid::fem

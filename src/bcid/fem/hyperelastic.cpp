// St. Venant-Kirchhoff and compressible neo-Hookean stress and tangents.
#include <bcid/fem/hyperelastic.hpp>

#include <bcid/core/error.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

namespace bcid::fem {

namespace {

// The directional derivative dP of P along dF at the state s.
Mat3 stress_derivative(MaterialLaw law, const HyperelasticStress& s, const Lame& lame, const Mat3& dF) {
    const Mat3& F = s.F;
    if (law == MaterialLaw::StVenantKirchhoff) {
        // P = F S, S = lambda tr(E) I + 2 mu E, E = (F^T F - I) / 2.
        const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
        const Mat3 S = lame.lambda * E.trace() * Mat3::Identity() + 2.0 * lame.mu * E;
        const Mat3 dE = 0.5 * (dF.transpose() * F + F.transpose() * dF);
        const Mat3 dS = lame.lambda * dE.trace() * Mat3::Identity() + 2.0 * lame.mu * dE;
        return dF * S + F * dS;
    }
    // P = mu (F - F^-T) + lambda ln J F^-T; d(F^-T) = -F^-T dF^T F^-T, d ln J = tr(F^-1 dF).
    const Mat3 Finv = F.inverse();
    const Mat3 FinvT = Finv.transpose();
    return lame.mu * dF + (lame.mu - lame.lambda * std::log(s.J)) * FinvT * dF.transpose() * FinvT +
           lame.lambda * (Finv * dF).trace() * FinvT;
}

}  // namespace

HyperelasticStress hyperelastic_stress(MaterialLaw law, const Mat3& H, const Lame& lame) {
    BCID_ASSERT(law != MaterialLaw::Corotational, "hyperelastic_stress takes a hyperelastic law");
    HyperelasticStress s;
    s.F = Mat3::Identity() + H;
    s.J = s.F.determinant();
    if (law == MaterialLaw::StVenantKirchhoff) {
        // psi = lambda/2 tr(E)^2 + mu tr(E^2).
        const Mat3 E = 0.5 * (H + H.transpose() + H.transpose() * H);
        const Mat3 S = lame.lambda * E.trace() * Mat3::Identity() + 2.0 * lame.mu * E;
        s.energy_density = 0.5 * lame.lambda * E.trace() * E.trace() + lame.mu * E.squaredNorm();
        s.first_piola = s.F * S;
    } else {
        // psi = mu/2 (tr(F^T F) - 3) - mu ln J + lambda/2 (ln J)^2, with tr(F^T F) - 3 written
        // as 2 tr(H) + |H|^2 for small strains' digits.
        if (!(s.J > 0.0)) {
            s.energy_density = std::numeric_limits<double>::infinity();
            s.first_piola.setConstant(std::numeric_limits<double>::quiet_NaN());
            s.cauchy = s.first_piola;
            return s;
        }
        const double lnJ = std::log(s.J);
        s.energy_density = 0.5 * lame.mu * (2.0 * H.trace() + H.squaredNorm()) - lame.mu * lnJ +
                           0.5 * lame.lambda * lnJ * lnJ;
        const Mat3 FinvT = s.F.inverse().transpose();
        // mu (F - F^-T) = mu (H + I - F^-T), the same digits-keeping form.
        s.first_piola = lame.mu * (H + Mat3::Identity() - FinvT) + lame.lambda * lnJ * FinvT;
    }
    s.cauchy = s.first_piola * s.F.transpose() / s.J;
    return s;
}

Mat9 hyperelastic_tangent(MaterialLaw law, const HyperelasticStress& s, const Lame& lame, Tangent tangent) {
    Mat9 T;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            Mat3 dF = Mat3::Zero();
            dF(i, j) = 1.0;
            const Mat3 dP = stress_derivative(law, s, lame, dF);
            T.col(i + 3 * j) = Eigen::Map<const Vec9>(dP.data());
        }
    if (tangent != Tangent::Consistent) {
        const Eigen::SelfAdjointEigenSolver<Mat9> eig(0.5 * (T + T.transpose()));
        if (eig.eigenvalues().minCoeff() < 0.0)
            T = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
    }
    return T;
}

}  // namespace bcid::fem

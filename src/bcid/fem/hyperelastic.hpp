// Hyperelastic laws at one material point, beside the co-rotational one: St. Venant-Kirchhoff
// and compressible neo-Hookean, with the energies as FEBio defines them (README, "Material
// laws"), their first Piola-Kirchhoff stress and its exact tangent.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/fem/corotation.hpp>
#include <bcid/fem/material.hpp>

namespace bcid::fem {

/// State of one element of a hyperelastic law at deformation gradient F = I + H.
struct HyperelasticStress {
    Mat3 F;                       ///< deformation gradient
    Mat3 first_piola;             ///< P = dpsi/dF (Pa); the element force is -V P grad N_a
    Mat3 cauchy;                  ///< sigma = P F^T / J (Pa)
    double energy_density = 0.0;  ///< psi (J/m^3); +inf for an inverted neo-Hookean element
    double J = 1.0;               ///< det F
};

/// psi, P and sigma of `law` (StVenantKirchhoff or NeoHookean) at F = I + H (H, the
/// displacement gradient, keeps the digits of small strains: E = (H + H^T + H^T H) / 2).
/// A neo-Hookean element with det F <= 0 has psi = +inf and a non-finite P.
HyperelasticStress hyperelastic_stress(MaterialLaw law, const Mat3& H, const Lame& lame);

/// dP/dF (9 x 9, vec column-major: vec(A)[i + 3 j] = A(i, j)) of `law` at the state `s`:
/// exact (Tangent::Consistent) or projected onto the positive semi-definite matrices
/// (Tangent::Projected, and Tangent::RotatedLinear, which has no meaning without a rotation:
/// the fallback of Newton where the exact tangent is indefinite).
Mat9 hyperelastic_tangent(MaterialLaw law, const HyperelasticStress& s, const Lame& lame, Tangent tangent);

}  // namespace bcid::fem

// Co-rotational linear elasticity at one material point: rotation by polar decomposition,
// stress, and its tangent (Mueller and Gross 2004; consistent tangent after McAdams et al. 2011).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/fem/material.hpp>
#include <bcid/linalg/polar_decomposition.hpp>

#include <optional>

namespace bcid::fem {

/// Tangent of the co-rotational force. Consistent: exact derivative, including the variation of
/// the rotation (quadratic Newton convergence). RotatedLinear: the R K R^T approximation of
/// SOFA and Mueller-Gross, which ignores dR (linear convergence only). Projected: the consistent
/// dP/dF with its negative eigenvalues set to zero, so that every element's stiffness is
/// positive semi-definite while keeping the geometric stiffness where it is positive (Teran et
/// al. 2005): the fallback of Newton where the consistent tangent is indefinite.
enum class Tangent { Consistent, RotatedLinear, Projected };

/// State of one element at deformation gradient F.
struct CorotatedStress {
    linalg::PolarDecomposition polar;  ///< F = R S, R by polar decomposition (SVD)
    Mat3 strain;          ///< co-rotational strain S - I = sym(R^T F) - I
    Mat3 stress;          ///< sigma = 2 mu strain + lambda tr(strain) I, rotated frame (Pa)
    Mat3 first_piola;     ///< P = R sigma (Pa); the element force is -V P grad N_a
    double energy_density = 0.0;  ///< psi = mu |S - I|^2 + lambda/2 tr(S - I)^2 (J/m^3)
};

/// The rotated-frame stress sigma = 2 mu e + lambda tr(e) I of the co-rotational strain e.
Mat3 corotated_stress_of_strain(const Mat3& strain, const Lame& lame);

/// What an element's stiffness and stress need of its state: the rotation and the strain.
struct CorotatedState {
    Mat3 rotation;
    Mat3 strain;
};

/// The state `kept` as corotated_stress_from_gradient gave it: rotation, strain, stretch and
/// stress the same doubles (the stress by the same expression), first Piola stress R sigma.
/// Its energy density is left zero.
CorotatedStress corotated_stress_from_state(const CorotatedState& kept, const Lame& lame);

/// Co-rotated strain, stress and energy density at F = I + H, from the displacement gradient H
/// (polar decomposition near the identity, so that small strains keep their digits).
CorotatedStress corotated_stress_from_gradient(const Mat3& H, const Lame& lame);

/// The same from the polar decomposition of F = I + H already made
/// (linalg::polar_decomposition_near_identity(H) or the batch of them): the same doubles.
CorotatedStress corotated_stress_from_polar(const linalg::PolarDecomposition& polar, const Lame& lame);

/// Co-rotated strain, stress and energy density at F (corotated_stress_from_gradient(F - I)).
CorotatedStress corotated_stress(const Mat3& F, const Lame& lame);

/// G^-1 for G = tr(S) I - S at the state `s`, the operator of the rotation's variation in the
/// consistent tangent (R^T dR = [w]x with w = G^-1 2 axial(R^T dF)), or nothing where G is
/// (nearly) singular: an element inverted so that two signed singular values of F cancel.
std::optional<Mat3> rotation_variation_inverse(const CorotatedStress& s);
/// The same from the co-rotational strain S - I alone.
std::optional<Mat3> rotation_variation_inverse_of_strain(const Mat3& strain);

/// Tangent dP/dF (9x9, vec column-major) at the state `s`. For Tangent::Consistent it is the
/// exact Hessian of psi (Projected: its projection onto the positive semi-definite matrices);
/// when tr(S) I - S is (nearly) singular (an element inverted so that two
/// signed singular values cancel) it falls back to RotatedLinear and sets *fell_back.
Mat9 corotated_tangent(const CorotatedStress& s, const Lame& lame, Tangent tangent,
                       bool* fell_back = nullptr);

/// Von Mises equivalent stress (Pa) of a symmetric stress tensor: sqrt(3/2 dev(s):dev(s)).
double von_mises(const Mat3& stress);

}  // namespace bcid::fem

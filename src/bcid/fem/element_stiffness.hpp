// Nodal force (12) and stiffness (12x12) of one co-rotational linear tet.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/fem/corotation.hpp>
#include <bcid/fem/tet_shape.hpp>

namespace bcid::fem {

/// Internal nodal forces (N) of one tet, f_a = -V P grad N_a, stacked [f0; f1; f2; f3].
Vec12 element_force(const TetShape& shape, const Mat3& first_piola);

/// Element stiffness K_e = V G^T (dP/dF) G (N/m), G the 9x12 deformation-gradient map.
Mat12 element_stiffness(const TetShape& shape, const Mat9& dP_dF);

/// The co-rotational element stiffness in closed form (N/m): with h_a = R grad N_a,
/// G = tr(S) I - S and c = lambda tr(S - I) - 2 mu,
///   K_ab = V [2 mu (h_a . h_b) I + lambda h_a h_b^T - c [h_a]x R G^-1 R^T [h_b]x],
/// equal to element_stiffness(shape, corotated_tangent(s, lame, tangent)) for the Consistent and
/// RotatedLinear tangents (for RotatedLinear, G^-1 = I / 2 and c = -2 mu: R K_lin R^T) at about a
/// third of the flops; Projected goes through the 9x9 tangent. Falls back to RotatedLinear, and
/// sets *fell_back, where corotated_tangent does.
Mat12 corotated_element_stiffness(const TetShape& shape, const CorotatedStress& s, const Lame& lame,
                                  Tangent tangent, bool* fell_back = nullptr);

/// The same from the element's kept rotation and strain (CorotatedState) alone, without the
/// stresses that the stiffness does not read (Projected builds them): the same doubles.
Mat12 corotated_element_stiffness(const TetShape& shape, const CorotatedState& kept, const Lame& lame,
                                  Tangent tangent, bool* fell_back = nullptr);

/// Four elements' stiffnesses side by side: entry e (column-major, e = row + 12 col) of element
/// l's matrix in lanes[e][l].
struct StiffnessLanes {
    alignas(32) double entry[144][4];
};

/// corotated_element_stiffness of four elements at once, for the Consistent and RotatedLinear
/// tangents, the same doubles bit for bit (four lanes of AVX registers; each lane does the
/// function's arithmetic in its order). fell_back[l] as the function's. Returns false, and
/// computes nothing, where the CPU has no AVX or the tangent is Projected: use the function.
bool corotated_element_stiffness_four(const TetShape* const (&shapes)[4], const CorotatedState* const (&kept)[4],
                                      const Lame& lame, Tangent tangent, StiffnessLanes& out, bool (&fell_back)[4]);

/// Linear (small-strain) 12x12 stiffness of the rest tet: the tangent at F = I (N/m).
Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame);

}  // namespace bcid::fem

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

/// Linear (small-strain) 12x12 stiffness of the rest tet: the tangent at F = I (N/m).
Mat12 linear_element_stiffness(const TetShape& shape, const Lame& lame);

}  // namespace bcid::fem

// Linear isotropic material: Young's modulus, Poisson ratio, density; Lame parameters.
#pragma once

#include <string>

namespace bcid::fem {

/// Linear isotropic elastic material (SI: Pa, -, kg/m^3).
struct Material {
    double young_modulus = 5000.0;
    double poisson_ratio = 0.45;
    double density = 1000.0;
};

/// Lame parameters (Pa).
struct Lame {
    double lambda;
    double mu;
};

/// lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)).
Lame lame_parameters(const Material& material);

/// Throws bcid::Error, naming `source`, unless E > 0, -1 < nu < 0.5 and density >= 0 (finite).
void check_material(const Material& material, const std::string& source);

}  // namespace bcid::fem

// Linear isotropic material: Young's modulus, Poisson ratio, density; Lame parameters.
#pragma once

#include <string>

namespace bcid::fem {

/// The constitutive law of a material. Corotational: linear elasticity in a frame rotating
/// with each element (the paper's and SOFA's co-rotational FEM). StVenantKirchhoff and
/// NeoHookean (compressible): hyperelastic, energies as FEBio defines them (README).
enum class MaterialLaw { Corotational, StVenantKirchhoff, NeoHookean };

/// Isotropic elastic material (SI: Pa, -, kg/m^3); E and nu give the Lame parameters of every law.
struct Material {
    double young_modulus = 5000.0;
    double poisson_ratio = 0.45;
    double density = 1000.0;
    MaterialLaw law = MaterialLaw::Corotational;
};

/// "corotational", "stvk" (St. Venant-Kirchhoff) or "neo_hookean".
const char* to_string(MaterialLaw law);
/// The law named `name` (to_string's names); throws bcid::Error naming `source` otherwise.
MaterialLaw parse_material_law(const std::string& name, const std::string& source);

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

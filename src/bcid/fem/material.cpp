// Lame parameters of a linear isotropic material and the validity of its constants.
#include <bcid/fem/material.hpp>

#include <bcid/core/error.hpp>

#include <cmath>

namespace bcid::fem {

Lame lame_parameters(const Material& m) {
    const double E = m.young_modulus;
    const double nu = m.poisson_ratio;
    return {E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))};
}

const char* to_string(MaterialLaw law) {
    switch (law) {
        case MaterialLaw::Corotational: return "corotational";
        case MaterialLaw::StVenantKirchhoff: return "stvk";
        case MaterialLaw::NeoHookean: return "neo_hookean";
    }
    return "?";
}

MaterialLaw parse_material_law(const std::string& name, const std::string& source) {
    for (const MaterialLaw law : {MaterialLaw::Corotational, MaterialLaw::StVenantKirchhoff, MaterialLaw::NeoHookean})
        if (name == to_string(law)) return law;
    fail("{}: law must be 'corotational', 'stvk' or 'neo_hookean', got '{}'", source, name);
}

void check_material(const Material& m, const std::string& source) {
    if (!std::isfinite(m.young_modulus) || !(m.young_modulus > 0.0))
        fail("{}: young_modulus must be positive, got {} Pa", source, m.young_modulus);
    if (!std::isfinite(m.poisson_ratio) || !(m.poisson_ratio > -1.0) || !(m.poisson_ratio < 0.5))
        fail("{}: poisson_ratio must lie in (-1, 0.5), got {}", source, m.poisson_ratio);
    if (!std::isfinite(m.density) || m.density < 0.0)
        fail("{}: density must be non-negative, got {} kg/m^3", source, m.density);
}

}  // namespace bcid::fem

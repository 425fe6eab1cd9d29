// Length-unit conversion at the library's edges.
#include <bcid/core/units.hpp>

#include <bcid/core/error.hpp>

namespace bcid {

double metres_per(LengthUnit unit) {
    switch (unit) {
        case LengthUnit::Metre: return 1.0;
        case LengthUnit::Centimetre: return 0.01;
        case LengthUnit::Millimetre: return 0.001;
    }
    return 1.0;
}

LengthUnit parse_length_unit(std::string_view text) {
    if (text == "m") return LengthUnit::Metre;
    if (text == "cm") return LengthUnit::Centimetre;
    if (text == "mm") return LengthUnit::Millimetre;
    fail("unknown length unit '{}' (expected m, cm or mm)", text);
}

std::string to_string(LengthUnit unit) {
    switch (unit) {
        case LengthUnit::Metre: return "m";
        case LengthUnit::Centimetre: return "cm";
        case LengthUnit::Millimetre: return "mm";
    }
    return "m";
}

}  // namespace bcid

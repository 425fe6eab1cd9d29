// Length units accepted at the edges (I/O, CLI); the library itself works in metres.
#pragma once

#include <string>
#include <string_view>

namespace bcid {

enum class LengthUnit { Metre, Centimetre, Millimetre };

/// Metres per one unit (1, 0.01, 0.001).
double metres_per(LengthUnit unit);
/// Parses "m", "cm" or "mm"; throws bcid::Error naming the text otherwise.
LengthUnit parse_length_unit(std::string_view text);
/// Short name of the unit ("m", "cm", "mm").
std::string to_string(LengthUnit unit);

}  // namespace bcid

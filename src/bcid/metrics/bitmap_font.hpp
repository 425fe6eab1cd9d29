// A 5 x 9 pixel bitmap font of printable ASCII for the raster figures (drawn for bcid).
#pragma once

#include <array>
#include <cstdint>

namespace bcid::metrics {

inline constexpr int kGlyphWidth = 5;   ///< pixels
inline constexpr int kGlyphHeight = 9;  ///< pixels: 7 above the baseline, 2 descender rows

/// Rows of the glyph of `c`, top first, bit 4 = leftmost pixel; '?' for a character outside
/// printable ASCII (32..126).
const std::array<std::uint8_t, kGlyphHeight>& glyph(char c);

}  // namespace bcid::metrics

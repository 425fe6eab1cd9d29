// Tests of bitmap_font: every printable character has a glyph of the right width.
#include <bcid/metrics/bitmap_font.hpp>

#include <gtest/gtest.h>

#include <set>

namespace bcid::metrics {
namespace {

TEST(FigureBitmapFont, GlyphsFitTheirCellAndDiffer) {
    std::set<std::array<std::uint8_t, kGlyphHeight>> distinct;
    for (int c = 32; c < 127; ++c) {
        const auto& g = glyph(static_cast<char>(c));
        for (const std::uint8_t row : g) EXPECT_LT(row, 1u << kGlyphWidth) << char(c);
        distinct.insert(g);
        if (c != ' ') {
            bool any = false;
            for (const std::uint8_t row : g) any = any || row != 0;
            EXPECT_TRUE(any) << "glyph '" << char(c) << "' is blank";
        }
    }
    EXPECT_EQ(distinct.size(), 95u);  // no two characters look the same
    EXPECT_EQ(glyph('\n'), glyph('?'));
    EXPECT_EQ(glyph(static_cast<char>(200)), glyph('?'));
}

TEST(FigureBitmapFont, DescendersUseTheBottomRows) {
    for (const char c : std::string("gjpqy")) EXPECT_NE(glyph(c)[7] | glyph(c)[8], 0) << c;
    for (const char c : std::string("ABCamx0189")) EXPECT_EQ(glyph(c)[7] | glyph(c)[8], 0) << c;
}

}  // namespace
}  // namespace bcid::metrics

// A 5x7 bitmap font (printable ASCII 32..126), the classic column-major LCD
// glyph table: 5 bytes per glyph, one per column, bit 0 = top row.
#pragma once

#include <cstdint>

namespace fovea::render {

inline constexpr int kGlyphW = 5, kGlyphH = 7, kGlyphAdvance = 6, kLineAdvance = 9;

// Column bits of `c` (characters outside 32..126 draw as '?').
const uint8_t* glyph_columns(char c);

} // namespace fovea::render

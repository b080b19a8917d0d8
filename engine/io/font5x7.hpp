#pragma once
// A 5x7 pixel font for chart labels: digits, lower-case letters (upper
// case is drawn lower case) and the punctuation numbers and names need.
#include <array>
#include <cstdint>

namespace partix::detail {

/// Rows top to bottom, bit 4 the leftmost column; a blank box for
/// characters the font lacks.
const std::array<std::uint8_t, 7>& glyph(char c);

}  // namespace partix::detail

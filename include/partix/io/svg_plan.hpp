#pragma once
/// \file
/// Building plans from SVG drawings, so that a plan can be drawn in any
/// vector editor (Inkscape, Illustrator, a CAD export). Walls are the
/// straight edges of `line`, `polyline`, `polygon`, `rect` and `path`
/// elements (M, L, H, V, Z and their relative forms; a curve is refused,
/// naming its element); an element whose id or class starts with "exit" is
/// an exit instead (its id names it), one starting with "door" a door
/// (a counted cross-section, named by its id), and one whose id or class starts with
/// "ignore" is skipped (labels, furniture layers). transform attributes
/// (matrix, translate, scale, rotate) on elements and groups are applied.
///
/// Coordinates become metres by `scale` (metres per SVG unit) with the y
/// axis turned up: y_plan = scale (top + height - y_svg) over the viewBox
/// (or the height attribute), so the drawing reads the same way up.
#include <string>

#include "partix/crowd/plan.hpp"

namespace partix {

/// Reads the plan; throws std::runtime_error naming the file and the
/// element (its tag, id and line) for what it cannot read.
Plan load_svg_plan(const std::string& path, double scale);

}  // namespace partix

#pragma once
/// \file
/// Line charts as images (`partix scale`'s scaling.png): panels of series
/// against a shared x axis, with ticks, labels and a legend drawn in a
/// built-in 5x7 pixel font, so the program needs no plotting library.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "partix/io/render.hpp"

namespace partix {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  std::array<std::uint8_t, 3> color{0, 0, 0};
  bool dashed = false;
};

struct ChartPanel {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  double y_min = 0.0;  ///< the y axis starts here; its top is the largest value (or y_max when larger)
  double y_max = 0.0;
  std::vector<double> x_ticks{};  ///< where to tick x (empty: evenly spaced round numbers)
};

/// Panels side by side, width x height pixels in all. Throws
/// std::invalid_argument for a size outside 200..8192 or a series whose x
/// and y differ in length.
Image line_chart(const std::vector<ChartPanel>& panels, int width, int height);

/// The n-th of a fixed set of distinguishable colours.
std::array<std::uint8_t, 3> chart_color(std::size_t n);

}  // namespace partix

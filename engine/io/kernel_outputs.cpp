#include "partix/io/kernel_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "partix/forces/force_kernel.hpp"
#include "partix/io/csv.hpp"
#include "partix/io/render.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

// A perceptual ramp (after matplotlib's "inferno"), 9 stops.
constexpr double kRamp[9][3] = {{0, 0, 4},     {31, 12, 72},   {85, 15, 109},  {136, 34, 106}, {186, 54, 85},
                                {227, 89, 51}, {249, 140, 10}, {249, 201, 50}, {252, 255, 164}};

void colour(double u, std::uint8_t* px) {
  u = std::clamp(u, 0.0, 1.0) * 8.0;
  const int k = std::min(7, static_cast<int>(u));
  const double f = u - k;
  for (int c = 0; c < 3; ++c)
    px[c] = static_cast<std::uint8_t>(std::lround(kRamp[k][c] + f * (kRamp[k + 1][c] - kRamp[k][c])));
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

Image heat_map(const KernelMap& m) {
  Image img;
  const std::size_t longest = std::max<std::size_t>(1, std::max(m.nx, m.ny));
  const int per = std::max(2, std::min(16, static_cast<int>(2048 / longest)));
  img.width = static_cast<int>(m.nx) * per;
  img.height = static_cast<int>(m.ny) * per;
  img.rgb.assign(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3, 0);
  double top = m.scale_max;
  if (!(top > 0.0))
    for (double v : m.values) top = std::max(top, v);
  if (!(top > 0.0)) top = 1.0;
  for (int py = 0; py < img.height; ++py)
    for (int px = 0; px < img.width; ++px) {
      const std::size_t cx = static_cast<std::size_t>(px / per), cy = m.ny - 1 - static_cast<std::size_t>(py / per);
      colour(m.values[cy * m.nx + cx] / top, img.pixel(px, py));
    }
  // Lines sampled at a quarter pixel: walls one pixel wide.
  const double scale = per / m.cell;
  for (const auto& l : m.lines) {
    const double len = std::hypot(l[2] - l[0], l[3] - l[1]) * scale;
    const int steps = std::max(1, static_cast<int>(std::ceil(4.0 * len)));
    for (int k = 0; k <= steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      const double x = (l[0] + f * (l[2] - l[0]) - m.x0) * scale, y = (l[1] + f * (l[3] - l[1]) - m.y0) * scale;
      const int px = static_cast<int>(std::floor(x)), py = img.height - 1 - static_cast<int>(std::floor(y));
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      std::uint8_t* p = img.pixel(px, py);
      p[0] = p[1] = p[2] = 200;
    }
  }
  return img;
}

std::vector<std::string> write_kernel_outputs(const System& sys, const std::string& dir) {
  KernelOutputs out;
  for (const auto& k : sys.kernels()) k->outputs(out);
  std::vector<std::string> written;
  for (const KernelTable& t : out.tables) {
    std::string text;
    for (std::size_t c = 0; c < t.columns.size(); ++c) text += (c ? "," : "") + csv_field(t.columns[c]);
    text += "\n";
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) text += (c ? "," : "") + csv_field(row[c]);
      text += "\n";
    }
    write_file_whole(dir + "/" + t.name + ".csv", text);
    written.push_back(t.name + ".csv");
  }
  for (const KernelMap& m : out.maps) {
    std::string text = "x,y," + m.name + "\n";
    char row[96];
    for (std::size_t j = 0; j < m.ny; ++j)
      for (std::size_t i = 0; i < m.nx; ++i) {
        std::snprintf(row, sizeof row, "%.6g,%.6g,%.6g\n", m.x0 + (static_cast<double>(i) + 0.5) * m.cell,
                      m.y0 + (static_cast<double>(j) + 0.5) * m.cell, m.values[j * m.nx + i]);
        text += row;
      }
    write_file_whole(dir + "/" + m.name + ".csv", text);
    write_png(heat_map(m), dir + "/" + m.name + ".png");
    written.push_back(m.name + ".csv");
    written.push_back(m.name + ".png");
  }
  return written;
}

}  // namespace partix

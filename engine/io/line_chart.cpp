// Line charts drawn pixel by pixel into an Image (then write_png()).
#include "partix/io/line_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "font5x7.hpp"

namespace partix {
namespace {

using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kBlack{0, 0, 0}, kGrid{225, 225, 225}, kAxis{90, 90, 90}, kWhite{255, 255, 255};
constexpr int kScale = 2;             // font pixels per glyph pixel
constexpr int kAdvance = 6 * kScale;  // glyph and one column of space
constexpr int kLine = 9 * kScale;     // text line height

class Canvas {
 public:
  explicit Canvas(Image& im) : im_(im) {}
  void set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= im_.width || y >= im_.height) return;
    std::uint8_t* p = im_.pixel(x, y);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  void fill(int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int y = std::max(0, y0); y <= std::min(im_.height - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(im_.width - 1, x1); ++x) set(x, y, c);
  }
  // Bresenham, `thick` pixels wide; dashed: 10 on, 6 off along the line.
  void line(int x0, int y0, int x1, int y1, const Rgb& c, int thick, bool dashed) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy, k = 0;
    for (;;) {
      if (!dashed || k % 16 < 10) fill(x0 - thick / 2, y0 - thick / 2, x0 + (thick - 1) / 2, y0 + (thick - 1) / 2, c);
      ++k;
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y0 += sy;
      }
    }
  }
  // Left to right, or bottom to top (up: the y label); (x, y) is the
  // first glyph's top-left corner, or with up its bottom-left one.
  void text(int x, int y, const std::string& s, const Rgb& c, bool up = false) {
    for (char ch : s) {
      const auto& g = detail::glyph(ch);
      for (int r = 0; r < 7; ++r)
        for (int col = 0; col < 5; ++col) {
          if (!(g[r] & (0x10 >> col))) continue;
          const int gx = up ? x + r * kScale : x + col * kScale;
          const int gy = up ? y - col * kScale - kScale + 1 : y + r * kScale;
          fill(gx, gy, gx + kScale - 1, gy + kScale - 1, c);
        }
      (up ? y : x) += up ? -kAdvance : kAdvance;
    }
  }
  static int width(const std::string& s) { return static_cast<int>(s.size()) * kAdvance - kScale; }

 private:
  Image& im_;
};

// Ticks at 1, 2 or 5 times a power of ten, about `want` of them.
std::vector<double> ticks(double lo, double hi, int want) {
  const double raw = (hi - lo) / want;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  std::vector<double> out;
  const double first = std::ceil(lo / step - 1e-9);
  // By index, at most 4 * want + 2: a step lost in round-off cannot loop.
  for (int k = 0; k <= 4 * want + 1; ++k) {
    const double t = (first + k) * step;
    if (t > hi + 1e-9 * step) break;
    out.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return out;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void draw_panel(Canvas& c, const ChartPanel& p, int left, int top, int w, int h, bool legend) {
  const int x0 = left + 80, x1 = left + w - 20, y0 = top + 40, y1 = top + h - 60;  // plot area
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymax = p.y_max;
  for (const ChartSeries& s : p.series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      xmin = std::min(xmin, s.x[k]);
      xmax = std::max(xmax, s.x[k]);
      if (std::isfinite(s.y[k])) ymax = std::max(ymax, s.y[k]);
    }
  if (!(xmax > xmin)) {
    xmin -= 1.0;
    xmax += 1.0;
  }
  const double ymin = p.y_min;
  if (!(ymax > ymin)) ymax = ymin + 1.0;
  ymax += 0.05 * (ymax - ymin);
  // Pixels clamped to a few plot sizes: lines far outside are cut short,
  // never drawn across millions of pixels.
  auto clamp_px = [](double at, int lo, int hi) {
    const double span = 4.0 * (hi - lo);
    if (!std::isfinite(at)) at = lo - span;
    return static_cast<int>(std::lround(std::clamp(at, lo - span, hi + span)));
  };
  auto px = [&](double x) { return clamp_px(x0 + (x - xmin) / (xmax - xmin) * (x1 - x0), x0, x1); };
  auto py = [&](double y) { return clamp_px(y1 - (y - ymin) / (ymax - ymin) * (y1 - y0), y0, y1); };
  for (double t : ticks(ymin, ymax, 5)) {
    c.line(x0, py(t), x1, py(t), kGrid, 1, false);
    const std::string s = label(t);
    c.text(x0 - 8 - Canvas::width(s), py(t) - 7, s, kAxis);
  }
  for (double t : p.x_ticks.empty() ? ticks(xmin, xmax, 6) : p.x_ticks) {
    c.line(px(t), y0, px(t), y1, kGrid, 1, false);
    const std::string s = label(t);
    c.text(px(t) - Canvas::width(s) / 2, y1 + 8, s, kAxis);
  }
  c.line(x0, y1, x1, y1, kAxis, 2, false);
  c.line(x0, y0, x0, y1, kAxis, 2, false);
  c.text(left + (w - Canvas::width(p.title)) / 2, top + 10, p.title, kBlack);
  c.text((x0 + x1 - Canvas::width(p.x_label)) / 2, y1 + 8 + kLine + 6, p.x_label, kBlack);
  c.text(left + 8, (y0 + y1 + Canvas::width(p.y_label)) / 2, p.y_label, kBlack, true);
  for (const ChartSeries& s : p.series) {
    for (std::size_t k = 0; k + 1 < s.x.size(); ++k)
      if (std::isfinite(s.y[k]) && std::isfinite(s.y[k + 1]))
        c.line(px(s.x[k]), py(s.y[k]), px(s.x[k + 1]), py(s.y[k + 1]), s.color, 3, s.dashed);
    if (!s.dashed)
      for (std::size_t k = 0; k < s.x.size(); ++k)
        if (std::isfinite(s.y[k])) c.fill(px(s.x[k]) - 4, py(s.y[k]) - 4, px(s.x[k]) + 4, py(s.y[k]) + 4, s.color);
  }
  if (!legend) return;
  int longest = 0;
  for (const ChartSeries& s : p.series) longest = std::max(longest, Canvas::width(s.name));
  const int lx = x0 + 14, ly = y0 + 10;
  c.fill(lx - 6, ly - 6, lx + 40 + longest + 6, ly + static_cast<int>(p.series.size()) * kLine + 2, kWhite);
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const int y = ly + static_cast<int>(k) * kLine + 7;
    c.line(lx, y, lx + 30, y, p.series[k].color, 3, p.series[k].dashed);
    c.text(lx + 40, y - 7, p.series[k].name, kBlack);
  }
}

}  // namespace

std::array<std::uint8_t, 3> chart_color(std::size_t n) {
  static constexpr Rgb palette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                    {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {23, 190, 207}};
  return palette[n % (sizeof palette / sizeof palette[0])];
}

Image line_chart(const std::vector<ChartPanel>& panels, int width, int height) {
  if (width < 200 || height < 200 || width > 8192 || height > 8192)
    throw std::invalid_argument("line_chart: width and height must be in 200..8192");
  for (const ChartPanel& p : panels) {
    if (!std::isfinite(p.y_min) || !std::isfinite(p.y_max))
      throw std::invalid_argument("line_chart: panel '" + p.title + "' has a non-finite y limit");
    for (const ChartSeries& s : p.series) {
      if (s.x.size() != s.y.size()) throw std::invalid_argument("line_chart: series '" + s.name + "' x and y differ");
      for (double x : s.x)
        if (!std::isfinite(x)) throw std::invalid_argument("line_chart: series '" + s.name + "' has a non-finite x");
    }
    for (double x : p.x_ticks)
      if (!std::isfinite(x)) throw std::invalid_argument("line_chart: panel '" + p.title + "' has a non-finite tick");
  }
  Image im;
  im.width = width;
  im.height = height;
  im.rgb.assign(static_cast<std::size_t>(width) * height * 3, 255);
  Canvas c(im);
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  for (int k = 0; k < static_cast<int>(panels.size()); ++k)
    draw_panel(c, panels[k], k * width / n, 0, width / n, height, k == 0);
  return im;
}

}  // namespace partix

// Rendering: particles projected onto the image plane, then either mass
// deposited by cloud-in-cell (density) or dots drawn (speed, heading).
// Rows are split into bands, each drawn by one task from its own particles
// in index order, so the picture is the same bits on any thread count.
#include "partix/io/render.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "partix/core/particle_store.hpp"
#include "partix/io/particle_file.hpp"

namespace partix {

RenderInput RenderInput::of(const ParticleStore& s) {
  RenderInput in;
  in.n = s.size();
  for (int c = 0; c < 3; ++c) {
    in.x[c] = s.component(Attr::Position, c);
    in.v[c] = s.component(Attr::Velocity, c);
  }
  if (s.has(Attr::Mass)) in.mass = s.scalar(Attr::Mass);
  return in;
}

RenderInput RenderInput::of(const ParticleColumns& c) {
  RenderInput in;
  in.n = c.n;
  for (std::size_t k = 0; k < 3; ++k) {
    in.x[k] = c.position[k].data();
    if (!c.velocity[k].empty()) in.v[k] = c.velocity[k].data();
  }
  if (!c.mass.empty()) in.mass = c.mass.data();
  return in;
}

namespace {

struct Rgb {
  double r, g, b;
};

// A perceptually ordered dark-to-bright ramp (black, purple, red, orange,
// pale yellow), in the spirit of matplotlib's inferno.
Rgb ramp(double t) {
  static constexpr Rgb stops[] = {{0, 0, 4},     {40, 11, 84},   {101, 21, 110}, {159, 42, 99},
                                  {212, 72, 66}, {245, 125, 21}, {250, 193, 39}, {252, 255, 164}};
  constexpr int last = static_cast<int>(std::size(stops)) - 1;
  if (!(t >= 0.0)) t = 0.0;  // NaN too
  t = std::min(t, 1.0) * last;
  const int k = std::min(static_cast<int>(t), last - 1);
  const double f = t - k;
  const Rgb& a = stops[k];
  const Rgb& b = stops[k + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)};
}

// Hue around the colour wheel, full saturation and value.
Rgb hue(double angle) {
  if (!std::isfinite(angle)) angle = 0.0;
  const double h = (angle / (2.0 * std::numbers::pi) + 1.0) * 6.0;
  const double f = h - std::floor(h);
  const int sector = static_cast<int>(std::floor(h)) % 6;
  const double q = 255.0 * (1.0 - f), t = 255.0 * f;
  switch (sector) {
    case 0:
      return {255, t, 0};
    case 1:
      return {q, 255, 0};
    case 2:
      return {0, 255, t};
    case 3:
      return {0, q, 255};
    case 4:
      return {t, 0, 255};
    default:
      return {255, 0, q};
  }
}

Vec3 normalize(const Vec3& v) { return v * (1.0 / norm(v)); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// A separable Gaussian blur of sigma pixels: a lone particle becomes a
// faint disc instead of a bright speck, so sparse regions read as sparse.
void smooth(std::vector<double>& grid, int W, int H, double sigma) {
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
  double sum = 0.0;
  for (int k = -r; k <= r; ++k) sum += w[static_cast<std::size_t>(k + r)] = std::exp(-0.5 * k * k / (sigma * sigma));
  for (double& x : w) x /= sum;
  std::vector<double> tmp(grid.size(), 0.0);
  oneapi::tbb::parallel_for(0, H, [&](int y) {
    const double* row = grid.data() + static_cast<std::size_t>(y) * W;
    double* out = tmp.data() + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      double acc = 0.0;
      for (int k = std::max(-r, -x); k <= std::min(r, W - 1 - x); ++k)
        acc += w[static_cast<std::size_t>(k + r)] * row[x + k];
      out[x] = acc;
    }
  });
  oneapi::tbb::parallel_for(0, H, [&](int y) {
    double* out = grid.data() + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      double acc = 0.0;
      for (int k = std::max(-r, -y); k <= std::min(r, H - 1 - y); ++k)
        acc += w[static_cast<std::size_t>(k + r)] * tmp[static_cast<std::size_t>(y + k) * W + x];
      out[x] = acc;
    }
  });
}

struct Camera {
  Vec3 centre, right, up, forward;
  double distance = 0.0;  // perspective only
  bool perspective = false;
};

Camera camera_for(const RenderInput& in, RenderView view, double& extent) {
  Camera cam;
  std::vector<double> tmp(in.n);
  double centre[3];
  for (int c = 0; c < 3; ++c) {
    std::copy(in.x[c], in.x[c] + in.n, tmp.begin());
    centre[c] = quantile(tmp, 0.5);
  }
  cam.centre = {centre[0], centre[1], centre[2]};
  if (extent <= 0.0) {
    // The central 99% of the particles along the axes of the view.
    for (std::size_t i = 0; i < in.n; ++i) {
      double m = 0.0;
      for (int c = 0; c < 3; ++c) {
        const bool shown = view == RenderView::Perspective || (view == RenderView::XY && c != 2) ||
                           (view == RenderView::XZ && c != 1) || (view == RenderView::YZ && c != 0);
        if (shown) m = std::max(m, std::abs(in.x[c][i] - centre[c]));
      }
      tmp[i] = m;
    }
    extent = 1.1 * quantile(tmp, 0.99);
    if (!(extent > 0.0)) extent = 1.0;
  }
  switch (view) {
    case RenderView::XY:
      cam.right = {1, 0, 0}, cam.up = {0, 1, 0};
      break;
    case RenderView::XZ:
      cam.right = {1, 0, 0}, cam.up = {0, 0, 1};
      break;
    case RenderView::YZ:
      cam.right = {0, 1, 0}, cam.up = {0, 0, 1};
      break;
    case RenderView::Perspective: {
      // From above the xy plane at 30 degrees, looking at the centre.
      cam.perspective = true;
      cam.forward = normalize(Vec3{-0.5, 0.75, -0.45});
      cam.right = normalize(cross(cam.forward, Vec3{0, 0, 1}));
      cam.up = cross(cam.right, cam.forward);
      cam.distance = 3.0 * extent;
      break;
    }
  }
  return cam;
}

}  // namespace

Image render(const RenderInput& in, const RenderOptions& o) {
  if (o.width < 1 || o.width > 16384 || o.height < 1 || o.height > 16384)
    throw std::invalid_argument("render: size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                " (expected 1..16384 each)");
  if (o.color != RenderColor::Density && (!in.v[0] || !in.v[1] || !in.v[2]))
    throw std::invalid_argument("render: colour by speed or heading needs velocities, and the input has none");
  const int W = o.width, H = o.height;
  Image img{W, H, std::vector<std::uint8_t>(static_cast<std::size_t>(W) * H * 3, 0)};
  if (in.n == 0) return img;
  double extent = o.extent;
  const Camera cam = camera_for(in, o.view, extent);
  img.extent = extent;
  const double scale = 0.5 * std::min(W, H) / extent;

  // Image-plane coordinates (pixels, y down) of every particle; NaN marks
  // one behind the camera or far outside the picture (so no coordinate
  // beyond the image ever reaches an integer conversion).
  std::vector<float> px(in.n), py(in.n);
  const double margin = 8.0 + std::max(W, H) / 256.0;
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, in.n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 q = Vec3{in.x[0][i], in.x[1][i], in.x[2][i]} - cam.centre;
      double u = dot(q, cam.right), w = dot(q, cam.up);
      if (cam.perspective) {
        const double z = cam.distance + dot(q, cam.forward);
        if (!(z > 1e-3 * cam.distance)) {
          px[i] = py[i] = std::nanf("");
          continue;
        }
        u *= cam.distance / z;
        w *= cam.distance / z;
      }
      const double fx = 0.5 * W + u * scale, fy = 0.5 * H - w * scale;
      if (!(fx > -margin && fx < W + margin && fy > -margin && fy < H + margin)) {
        px[i] = py[i] = std::nanf("");
        continue;
      }
      px[i] = static_cast<float>(fx);
      py[i] = static_cast<float>(fy);
    }
  });

  // Bands of rows; a particle belongs to the band of its first row.
  constexpr int kBand = 16;
  const int bands = (H + kBand - 1) / kBand;
  const bool density = o.color == RenderColor::Density;
  const int dot_px = std::max(1, std::min(W, H) / 512);
  auto first_row = [&](std::size_t i) {
    return density ? static_cast<int>(std::floor(py[i] - 0.5f)) : static_cast<int>(std::floor(py[i])) - dot_px / 2;
  };
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(bands));
  for (std::size_t i = 0; i < in.n; ++i) {
    if (std::isnan(px[i])) continue;
    const int row = first_row(i);
    if (row < -dot_px - 1 || row >= H) continue;
    members[static_cast<std::size_t>(std::clamp(row, 0, H - 1) / kBand)].push_back(i);
  }

  if (density) {
    std::vector<double> grid(static_cast<std::size_t>(W) * H, 0.0);
    oneapi::tbb::parallel_for(0, bands, [&](int b) {
      const int r0 = b * kBand, r1 = std::min(H, r0 + kBand);
      // Particles of the band above reach one row into this one.
      for (int from : {b - 1, b}) {
        if (from < 0) continue;
        for (std::size_t i : members[static_cast<std::size_t>(from)]) {
          const double fx = px[i] - 0.5, fy = py[i] - 0.5;
          const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
          const double ax = fx - ix, ay = fy - iy;
          const double m = in.mass ? in.mass[i] : 1.0;
          for (int dy = 0; dy < 2; ++dy) {
            const int y = iy + dy;
            if (y < r0 || y >= r1) continue;
            const double wy = dy ? ay : 1.0 - ay;
            for (int dx = 0; dx < 2; ++dx) {
              const int x = ix + dx;
              if (x < 0 || x >= W) continue;
              grid[static_cast<std::size_t>(y) * W + x] += m * wy * (dx ? ax : 1.0 - ax);
            }
          }
        }
      }
    });
    smooth(grid, W, H, std::max(1.0, std::min(W, H) / 640.0));
    const double top = *std::max_element(grid.begin(), grid.end());
    // Three decades below the peak map onto the ramp; emptier pixels stay black.
    constexpr double kDecades = 3.0;
    if (top > 0.0)
      oneapi::tbb::parallel_for(0, H, [&](int y) {
        for (int x = 0; x < W; ++x) {
          const double rho = grid[static_cast<std::size_t>(y) * W + x];
          if (!(rho > 0.0)) continue;
          const double t = 1.0 + std::log10(rho / top) / kDecades;
          if (t <= 0.0) continue;
          const Rgb c = ramp(t);
          std::uint8_t* p = img.pixel(x, y);
          p[0] = static_cast<std::uint8_t>(std::lround(c.r));
          p[1] = static_cast<std::uint8_t>(std::lround(c.g));
          p[2] = static_cast<std::uint8_t>(std::lround(c.b));
        }
      });
    return img;
  }

  // Dots: speed on the ramp (up to the 99th percentile), heading on the
  // colour wheel (the direction of motion in the image plane).
  std::vector<double> speed(in.n);
  for (std::size_t i = 0; i < in.n; ++i) speed[i] = std::hypot(in.v[0][i], in.v[1][i], in.v[2][i]);
  double vmax = quantile(speed, 0.99);
  if (!(vmax > 0.0) || !std::isfinite(vmax)) vmax = 1.0;
  for (std::size_t k = 0; k < img.rgb.size(); k += 3) img.rgb[k] = 12, img.rgb[k + 1] = 12, img.rgb[k + 2] = 20;
  oneapi::tbb::parallel_for(0, bands, [&](int b) {
    const int r0 = b * kBand, r1 = std::min(H, r0 + kBand);
    const int reach = (dot_px + kBand - 1) / kBand;
    for (int from = b - reach; from <= b; ++from) {
      if (from < 0) continue;
      for (std::size_t i : members[static_cast<std::size_t>(from)]) {
        Rgb c;
        if (o.color == RenderColor::Speed) {
          c = ramp(0.15 + 0.85 * speed[i] / vmax);
        } else {
          const Vec3 v{in.v[0][i], in.v[1][i], in.v[2][i]};
          c = hue(std::atan2(dot(v, cam.up), dot(v, cam.right)));
        }
        const int x0 = static_cast<int>(std::floor(px[i])) - dot_px / 2, y0 = first_row(i);
        for (int y = std::max(y0, r0); y < std::min(y0 + dot_px, r1); ++y)
          for (int x = std::max(x0, 0); x < std::min(x0 + dot_px, W); ++x) {
            std::uint8_t* p = img.pixel(x, y);
            p[0] = static_cast<std::uint8_t>(std::lround(c.r));
            p[1] = static_cast<std::uint8_t>(std::lround(c.g));
            p[2] = static_cast<std::uint8_t>(std::lround(c.b));
          }
      }
    }
  });
  return img;
}

}  // namespace partix

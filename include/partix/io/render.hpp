#pragma once
/// \file
/// Pictures of particles: projected density with logarithmic tone mapping
/// (galaxies, clouds) or points coloured by speed or heading (flocks,
/// grains), written as PNG.
#include <cstdint>
#include <string>
#include <vector>

#include "partix/core/vec3.hpp"

namespace partix {

struct ParticleColumns;
class ParticleStore;

enum class RenderView { XY, XZ, YZ, Perspective };
enum class RenderColor { Density, Speed, Heading };

struct RenderOptions {
  RenderView view = RenderView::XY;
  RenderColor color = RenderColor::Density;
  int width = 1024;
  int height = 1024;
  /// Half the width of the field of view, in length units; 0 frames the
  /// central 99% of the particles (per axis) with a 10% margin.
  double extent = 0.0;
};

/// 8-bit RGB, row-major from the top row.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  double extent = 0.0;  ///< the half-width of the view drawn (to keep a movie's frames alike)
  std::uint8_t* pixel(int x, int y) { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
  const std::uint8_t* pixel(int x, int y) const { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
};

/// Particle positions (and velocities, masses where given) as renderable
/// arrays: views of a store or of a file's columns.
struct RenderInput {
  std::size_t n = 0;
  const double* x[3] = {nullptr, nullptr, nullptr};
  const double* v[3] = {nullptr, nullptr, nullptr};  ///< may be null (Speed/Heading need them)
  const double* mass = nullptr;                      ///< null: every particle weighs the same
  static RenderInput of(const ParticleStore& s);
  static RenderInput of(const ParticleColumns& c);
};

/// The same bits for any thread count. Throws std::invalid_argument for a
/// size outside 1..16384 or colours that need velocities the input lacks.
Image render(const RenderInput& in, const RenderOptions& o);

/// Through a temporary name, renamed when whole. Throws OutputError.
void write_png(const Image& image, const std::string& path);

}  // namespace partix

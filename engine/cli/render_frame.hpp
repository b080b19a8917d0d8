#pragma once
#include <string>

#include "partix/io/render.hpp"

namespace partix {
class System;
struct SceneDesc;
}  // namespace partix

namespace partix::cli {

RenderView parse_view(const std::string& v);
RenderColor parse_color(const std::string& c);

/// A run's frames: the scene's [output] frames_* keys, the field of view
/// fixed by the first frame so that a movie does not jump.
class FrameRenderer {
 public:
  /// extent: the field of view of earlier frames (0: the scene's, else the first frame's).
  FrameRenderer(const SceneDesc& scene, double extent);
  void draw(const System& s, const std::string& path);
  double extent() const { return extent_; }

 private:
  const SceneDesc& scene_;
  double extent_ = 0.0;
};

}  // namespace partix::cli

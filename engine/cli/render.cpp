// partix render: a snapshot to a PNG, a folder of frames to a movie, and
// the frames a run draws as it goes.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "commands.hpp"
#include "partix/io/particle_file.hpp"
#include "partix/io/render.hpp"
#include "partix/partix_scene.hpp"
#include "render_frame.hpp"
#include "run_folder.hpp"

namespace partix::cli {

RenderView parse_view(const std::string& v) {
  if (v == "xy") return RenderView::XY;
  if (v == "xz") return RenderView::XZ;
  if (v == "yz") return RenderView::YZ;
  if (v == "persp") return RenderView::Perspective;
  throw SceneError("--view: expected xy, xz, yz or persp, got \"" + v + "\"");
}

RenderColor parse_color(const std::string& c) {
  if (c == "density") return RenderColor::Density;
  if (c == "speed") return RenderColor::Speed;
  if (c == "heading") return RenderColor::Heading;
  throw SceneError("--color: expected density, speed or heading, got \"" + c + "\"");
}

FrameRenderer::FrameRenderer(const SceneDesc& scene, double extent)
    : scene_(scene), extent_(extent > 0.0 ? extent : scene.output.frames_extent) {}

void FrameRenderer::draw(const System& s, const std::string& path) {
  RenderOptions o;
  o.view = parse_view(scene_.output.frames_view);
  o.color = parse_color(scene_.output.frames_color);
  o.width = scene_.output.frames_width;
  o.height = scene_.output.frames_height;
  o.extent = extent_;
  const Image img = render(RenderInput::of(s.store()), o);
  extent_ = img.extent;  // every later frame frames the same field
  write_png(img, path);
}

namespace {

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::string dirs = path;
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::filesystem::path p = std::filesystem::path(dirs.substr(start, colon - start)) / program;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return true;
    start = colon + 1;
  }
  return false;
}

// ffmpeg reads numbered frames: links 000000.png, 000001.png, ... in a
// private folder stand for the run's frame_NNNNNN.png (whose numbers are
// steps), and ffmpeg gets its arguments as an argv (no shell, so no path
// is ever interpreted).
int movie(const RenderCommand& c) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(c.input, ec)) {
    std::fprintf(stderr, "error: %s: not a folder (expected a run's output folder with frame_*.png)\n",
                 c.input.c_str());
    return kExitScene;
  }
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(c.input, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("frame_", 0) == 0 && e.path().extension() == ".png") frames.push_back(fs::absolute(e.path()));
  }
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) {
    std::fprintf(stderr, "error: %s: no frame_*.png (run the scene with output.frames_every = K)\n", c.input.c_str());
    return kExitScene;
  }
  if (!on_path("ffmpeg")) {
    std::fprintf(stderr,
                 "error: ffmpeg is not on the PATH (Debian: apt-get install ffmpeg); the %zu frames are in %s\n",
                 frames.size(), c.input.c_str());
    return kExitOutput;
  }
  const fs::path links = fs::temp_directory_path() / ("partix_movie_" + std::to_string(::getpid()));
  fs::remove_all(links, ec);
  fs::create_directories(links, ec);
  for (std::size_t k = 0; k < frames.size() && !ec; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", k);
    fs::create_symlink(frames[k], links / name, ec);
  }
  if (ec) {
    std::fprintf(stderr, "error: %s: %s\n", links.c_str(), ec.message().c_str());
    fs::remove_all(links, ec);
    return kExitOutput;
  }
  std::vector<std::string> args = {"ffmpeg",     "-loglevel",
                                   "error",      "-y",
                                   "-framerate", std::to_string(c.fps),
                                   "-i",         (links / "%06d.png").string(),
                                   "-vf",        "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-pix_fmt",   "yuv420p",
                                   c.output};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  int status = -1;
  if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ) == 0) waitpid(pid, &status, 0);
  fs::remove_all(links, ec);
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    std::fprintf(stderr, "error: ffmpeg failed to write %s\n", c.output.c_str());
    return kExitOutput;
  }
  if (!c.quiet) std::printf("%s: %zu frames\n", c.output.c_str(), frames.size());
  return 0;
}

}  // namespace

int render_command(const RenderCommand& c) {
  try {
    if (c.movie) return movie(c);
    RenderOptions o;
    o.view = parse_view(c.view);
    o.color = parse_color(c.color);
    o.width = c.width;
    o.height = c.height;
    o.extent = c.extent;
    std::error_code ec;
    if (std::filesystem::equivalent(c.input, c.output, ec))
      throw SceneError(c.output + ": is the input snapshot (choose another -o)");
    const ParticleColumns cols = read_particle_file(c.input);
    write_png(render(RenderInput::of(cols), o), c.output);
    if (!c.quiet) std::printf("%s: %zu particles, %dx%d\n", c.output.c_str(), cols.n, c.width, c.height);
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitOutput;
  }
}

}  // namespace partix::cli

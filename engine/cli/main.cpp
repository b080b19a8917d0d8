#include <oneapi/tbb/info.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>

#include "commands.hpp"

namespace {

using partix::cli::kExitScene;

// Option values are read as text and parsed here, so that every bad value
// gets one `error:` line naming the option and its bound, and exit 2
// (CLI11's own conversions exit 104-114 with its bare text).
struct BadOption {
  std::string message;
};

std::int64_t parse_integer(const std::string& option, const std::string& text, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || v < lo || v > hi)
    throw BadOption{option + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                    "], got \"" + text + "\""};
  return v;
}

double parse_positive(const std::string& option, const std::string& text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || !(v > 0.0) || !std::isfinite(v))
    throw BadOption{option + ": expected a finite number > 0, got \"" + text + "\""};
  return v;
}

int main_checked(int argc, char** argv) {
  using partix::cli::RunOptions;
  CLI::App app{"partix: a data-parallel particle engine"};
  app.set_version_flag("--version", "partix " PARTIX_VERSION);
  app.require_subcommand(1);

  RunOptions ro;
  std::string steps, t_end, dt, threads;
  CLI::App* run = app.add_subcommand("run", "run a scene");
  run->add_option("scene", ro.scene, "scene file (TOML)")->required();
  run->add_option("--steps", steps, "number of steps, 0..1e12 (overrides simulation.steps and t_end)");
  run->add_option("--t-end", t_end, "time to run to, > 0 (overrides simulation.steps and t_end)");
  run->add_option("--dt", dt, "time step, > 0 (overrides simulation.dt)");
  run->add_option("--threads", threads, "worker threads, 0..4096 (0: all cores)");
  run->add_option("--out", ro.out, "output folder (default: output.dir, else out/<name>)");
  run->add_option("--set", ro.sets, "override a scene key: section.key=value")->take_all();
  run->add_flag("--profile", ro.profile, "print time per phase and kernel, write DIR/profile.csv");
  run->add_flag("--quiet", ro.quiet, "print nothing but errors");
  run->add_flag("--overwrite", ro.overwrite, "replace another run's outputs in the output folder");
  std::string checkpoint_every;
  run->add_option("--checkpoint-every", checkpoint_every, "steps between checkpoints (DIR/checkpoint.h5), 0..1e12");

  RunOptions resume_o;
  resume_o.resume = true;
  std::string resume_steps, resume_t_end, resume_threads, resume_every;
  CLI::App* resume = app.add_subcommand("resume", "continue a run from its folder's checkpoint");
  resume->add_option("dir", resume_o.scene, "the run's output folder (holds checkpoint.h5)")->required();
  resume->add_option("--steps", resume_steps, "run up to this step (default: the run's own steps or t_end)");
  resume->add_option("--t-end", resume_t_end, "run up to this time (default: the run's own steps or t_end)");
  resume->add_option("--threads", resume_threads, "worker threads, 0..4096 (0: all cores)");
  resume->add_option("--checkpoint-every", resume_every, "steps between checkpoints, 0..1e12");
  resume->add_flag("--profile", resume_o.profile, "print time per phase and kernel, write DIR/profile.csv");
  resume->add_flag("--quiet", resume_o.quiet, "print nothing but errors");

  partix::cli::ScaleOptions so;
  std::string scale_threads, scale_steps, scale_warmup;
  CLI::App* scale = app.add_subcommand("scale", "time a scene per phase and kernel at several thread counts");
  scale->add_option("scene", so.scene, "scene file (TOML)")->required();
  scale->add_option("--threads", scale_threads, "thread counts, comma-separated (default 1,2,4,...,cores)");
  scale->add_option("--steps", scale_steps, "timed steps per thread count, 1..1e9 (default 10)");
  scale->add_option("--warmup", scale_warmup, "untimed steps first, 0..1e9 (default 2)");
  scale->add_flag("--weak", so.weak, "grow the generators' counts with the thread count (weak scaling)");
  scale->add_option("--out", so.out, "folder for scaling.csv and scaling.png (default out/<name>-scaling)");
  scale->add_option("--set", so.sets, "override a scene key: section.key=value")->take_all();
  scale->add_flag("--quiet", so.quiet, "print the table and errors only");

  std::string scene;
  std::vector<std::string> sets;
  CLI::App* validate = app.add_subcommand("validate", "check a scene file and exit");
  validate->add_option("scene", scene, "scene file (TOML)")->required();
  validate->add_option("--set", sets, "override a scene key: section.key=value")->take_all();
  CLI::App* info = app.add_subcommand("info", "print what a scene allocates and computes");
  info->add_option("scene", scene, "scene file (TOML)")->required();
  info->add_option("--set", sets, "override a scene key: section.key=value")->take_all();

  partix::cli::RenderCommand rc;
  std::string size, extent, fps;
  CLI::App* render = app.add_subcommand("render", "draw a snapshot as a PNG, or a run's frames as a movie");
  render->add_option("input", rc.input, "snapshot (.hdf5 or .csv), or with --movie a run's folder")->required();
  render->add_option("-o,--output", rc.output, "PNG file (or with --movie the video file)")->required();
  render->add_option("--view", rc.view, "xy, xz, yz or persp (default xy)");
  render->add_option("--color", rc.color, "density (projected, log scale), speed or heading (default density)");
  render->add_option("--size", size, "WxH in pixels (default 1024x1024)");
  render->add_option("--extent", extent, "half-width of the view in length units (default: the central 99%)");
  render->add_flag("--movie", rc.movie, "assemble DIR/frame_*.png into a video with ffmpeg");
  render->add_option("--fps", fps, "frames per second of the movie (default 24)");
  render->add_flag("--quiet", rc.quiet, "print nothing but errors");

  bool markdown = false;
  CLI::App* plugins =
      app.add_subcommand("plugins", "list every registered kernel, generator, collider, shape, integrator");
  plugins->add_flag("--markdown", markdown, "print the scene-reference tables in Markdown");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s (see partix --help)\n", e.what());
    return kExitScene;
  }
  if (plugins->parsed()) return partix::cli::plugins(markdown);
  if (run->parsed()) {
    try {
      if (!steps.empty()) ro.steps = parse_integer("--steps", steps, 0, 1'000'000'000'000);
      if (!t_end.empty()) ro.t_end = parse_positive("--t-end", t_end);
      if (ro.steps && ro.t_end) throw BadOption{"give --steps or --t-end, not both"};
      if (!dt.empty()) ro.dt = parse_positive("--dt", dt);
      if (!threads.empty()) ro.threads = static_cast<int>(parse_integer("--threads", threads, 0, 4096));
      if (!checkpoint_every.empty())
        ro.checkpoint_every = parse_integer("--checkpoint-every", checkpoint_every, 0, 1'000'000'000'000);
    } catch (const BadOption& e) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      return kExitScene;
    }
#ifdef PARTIX_HAVE_MPI
    if (partix::cli::mpi_ranks() > 0) return partix::cli::run_distributed(ro);
#endif
    return partix::cli::run(ro);
  }
  // Under mpirun only `run` and `resume` are distributed; the rest run on one process.
  if (partix::cli::mpi_ranks() > 1 && !resume->parsed()) {
    std::fprintf(stderr,
                 "error: only `partix run` and `partix resume` run on several MPI ranks; start the other commands "
                 "without mpirun\n");
    return kExitScene;
  }
  if (resume->parsed()) {
    try {
      if (!resume_steps.empty()) resume_o.steps = parse_integer("--steps", resume_steps, 0, 1'000'000'000'000);
      if (!resume_t_end.empty()) resume_o.t_end = parse_positive("--t-end", resume_t_end);
      if (resume_o.steps && resume_o.t_end) throw BadOption{"give --steps or --t-end, not both"};
      if (!resume_threads.empty())
        resume_o.threads = static_cast<int>(parse_integer("--threads", resume_threads, 0, 4096));
      if (!resume_every.empty()) {
        resume_o.checkpoint_every = parse_integer("--checkpoint-every", resume_every, 0, 1'000'000'000'000);
        resume_o.checkpoint_every_given = true;
      }
    } catch (const BadOption& e) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      return kExitScene;
    }
#ifdef PARTIX_HAVE_MPI
    if (partix::cli::mpi_ranks() > 0) return partix::cli::run_distributed(resume_o);
#endif
    return partix::cli::run(resume_o);
  }
  if (scale->parsed()) {
    try {
      if (scale_threads.empty()) {
        // Powers of two up to the cores, and the cores themselves.
        // TBB's count: the cores this process may use (pinning respected).
        const int cores = std::max(1, oneapi::tbb::info::default_concurrency());
        for (int t = 1; t < cores; t *= 2) so.threads.push_back(t);
        so.threads.push_back(cores);
      } else {
        std::size_t at = 0;
        while (at <= scale_threads.size()) {
          const std::size_t comma = std::min(scale_threads.find(',', at), scale_threads.size());
          const int t = static_cast<int>(parse_integer("--threads", scale_threads.substr(at, comma - at), 1, 4096));
          if (!so.threads.empty() && t <= so.threads.back())
            throw BadOption{"--threads: expected increasing counts, got \"" + scale_threads + "\""};
          so.threads.push_back(t);
          at = comma + 1;
        }
      }
      if (!scale_steps.empty()) so.steps = parse_integer("--steps", scale_steps, 1, 1'000'000'000);
      if (!scale_warmup.empty()) so.warmup = parse_integer("--warmup", scale_warmup, 0, 1'000'000'000);
    } catch (const BadOption& e) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      return kExitScene;
    }
    return partix::cli::scale(so);
  }
  if (render->parsed()) {
    try {
      if (!size.empty()) {
        const std::size_t x = size.find('x');
        if (x == std::string::npos)
          throw BadOption{"--size: expected WxH (for example 1024x768), got \"" + size + "\""};
        rc.width = static_cast<int>(parse_integer("--size", size.substr(0, x), 1, 16384));
        rc.height = static_cast<int>(parse_integer("--size", size.substr(x + 1), 1, 16384));
      }
      if (!extent.empty()) rc.extent = parse_positive("--extent", extent);
      if (!fps.empty()) rc.fps = static_cast<int>(parse_integer("--fps", fps, 1, 240));
    } catch (const BadOption& e) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      return kExitScene;
    }
    return partix::cli::render_command(rc);
  }
  if (validate->parsed()) return partix::cli::validate(scene, sets);
  return partix::cli::info(scene, sets);
}

}  // namespace

// No exception leaves main: whatever the commands did not turn into an exit
// code is reported here (exit 4, as an output or system failure).
int main(int argc, char** argv) {
  const partix::cli::MpiSession mpi(&argc, &argv);
  try {
    return main_checked(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "error: unexpected failure\n");
  }
  return partix::cli::kExitOutput;
}

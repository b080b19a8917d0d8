#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  using partix::cli::RunOptions;
  CLI::App app{"partix: a data-parallel particle engine"};
  app.require_subcommand(1);

  RunOptions ro;
  CLI::App* run = app.add_subcommand("run", "run a scene");
  run->add_option("scene", ro.scene, "scene file (TOML)")->required();
  run->add_option("--steps", ro.steps, "number of steps (overrides simulation.steps)");
  run->add_option("--dt", ro.dt, "time step (overrides simulation.dt)");
  run->add_option("--threads", ro.threads, "worker threads (0: all cores)");
  run->add_option("--out", ro.out, "output folder (default: output.dir, else out/<name>)");
  run->add_option("--set", ro.sets, "override a scene key: section.key=value")->take_all();
  run->add_flag("--profile", ro.profile, "print time per phase and kernel, write DIR/profile.csv");
  run->add_flag("--quiet", ro.quiet, "print nothing but errors");

  std::string scene;
  std::vector<std::string> sets;
  CLI::App* validate = app.add_subcommand("validate", "check a scene file and exit");
  validate->add_option("scene", scene, "scene file (TOML)")->required();
  validate->add_option("--set", sets, "override a scene key: section.key=value")->take_all();
  CLI::App* info = app.add_subcommand("info", "print what a scene allocates and computes");
  info->add_option("scene", scene, "scene file (TOML)")->required();
  info->add_option("--set", sets, "override a scene key: section.key=value")->take_all();

  bool markdown = false;
  CLI::App* plugins =
      app.add_subcommand("plugins", "list every registered kernel, generator, collider, shape, integrator");
  plugins->add_flag("--markdown", markdown, "print the scene-reference tables in Markdown");

  CLI11_PARSE(app, argc, argv);
  if (plugins->parsed()) return partix::cli::plugins(markdown);
  if (run->parsed()) return partix::cli::run(ro);
  if (validate->parsed()) return partix::cli::validate(scene, sets);
  return partix::cli::info(scene, sets);
}

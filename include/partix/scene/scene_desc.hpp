#pragma once
/// \file
/// A scene as plain data: everything a scene file says, validated, with the
/// defaults a C++ host gets by leaving fields alone. build_system() turns it
/// into a running System. Forces, generators, colliders and emitter shapes
/// are plug-in descriptions (plugin/descs.hpp): any registered kind, the
/// host's own included.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "partix/core/units.hpp"
#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"
#include "partix/system.hpp"
#include "partix/system/emitter.hpp"

namespace partix {

/// One explicitly placed particle.
struct BodyDesc {
  Vec3 position{};
  Vec3 velocity{};
  std::optional<double> mass{};    ///< unset: the uniform mass
  std::optional<double> radius{};  ///< unset: the uniform radius (if any)
  bool pinned = false;
  std::vector<AttributeFill> set{};  ///< values of other attributes (constants; the index is the body's)
};

struct OutputDesc {
  std::int64_t diagnostics_every = 1;    ///< steps between diagnostics rows (0: none)
  std::int64_t snapshot_every = 0;       ///< steps between snapshots (0: none)
  std::string dir;                       ///< output folder (CLI --out overrides)
  std::string format = "hdf5";           ///< snapshot format: "hdf5" or "csv"
  std::int64_t frames_every = 0;         ///< steps between rendered PNG frames (0: none)
  std::string frames_view = "xy";        ///< "xy", "xz", "yz" or "persp"
  std::string frames_color = "density";  ///< "density", "speed" or "heading"
  int frames_width = 1024;
  int frames_height = 1024;
  double frames_extent = 0.0;  ///< half-width of the view (0: from the first frame's particles)
  /// Times at which a snapshot and a diagnostics row are written, besides
  /// the step cadences: steps land on each exactly (System::step_until).
  std::vector<double> times{};  ///< increasing, > 0
  double interval = 0.0;        ///< ... and every interval in time (0: none)
};

/// Checks of a run's accuracy ([simulation] keys; the CLI applies them).
struct AccuracyDesc {
  /// Bound on |E - E0| / |E0|, checked at each diagnostics row. Unset: 1e-2
  /// when the scene conserves energy (System::conserves_energy()), off
  /// otherwise; 0: off.
  std::optional<double> max_energy_error{};
  bool stop_on_energy_error = true;  ///< on_energy_error: "stop" (exit 5) or "warn"
  double close_encounter = 0.0;      ///< report pairs closer than this (0: off)
  static constexpr double kDefaultMaxEnergyError = 1e-2;
};

struct SceneDesc {
  std::string name = "scene";
  SystemDesc system;              ///< dt, integrator, seed, uniform mass, cull, threads
  std::int64_t steps = 1000;      ///< steps to run (accepted steps, for adaptive methods) ...
  std::optional<double> t_end{};  ///< ... or, when set, the time to run to (the last step lands on it)
  OutputDesc output;
  AccuracyDesc accuracy{};
  Units units{};                   ///< what the code units are in CGS (snapshots' /Parameters)
  std::optional<double> radius{};  ///< uniform particle radius: allocates radii
  std::vector<BodyDesc> bodies{};
  std::vector<GeneratorDesc> generators{};
  std::vector<ForceDesc> forces{};
  std::vector<ColliderDesc> colliders{};
  std::vector<EmitterDesc> emitters{};
};

/// Builds the system: allocates every attribute the scene's plug-ins need,
/// places particles (bodies, then generators in order), adds kernels (the
/// generators' springs first, then the forces in order), colliders and
/// emitters. Throws SceneError on inconsistencies that only the whole scene
/// reveals.
std::unique_ptr<System> build_system(const SceneDesc& scene);

/// Attributes the scene needs, all allocated before any particle is placed.
AttrSet scene_attributes(const SceneDesc& scene);

/// Every distinct mass the scene places or emits, sorted (unset: the
/// uniform mass), with -1 first when some particles draw theirs from a
/// distribution. One value: no mass array, that value is the uniform mass.
std::vector<double> scene_masses(const SceneDesc& scene);

/// Particles the scene places before the first step (bodies and generators).
std::size_t placed_particles(const SceneDesc& scene);

}  // namespace partix

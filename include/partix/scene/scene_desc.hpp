#pragma once
// A scene as plain data: everything a scene file says, validated, with the
// defaults a C++ host gets by leaving fields alone. build_system() turns it
// into a running System.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/forces/boids.hpp"
#include "partix/forces/central_attractor.hpp"
#include "partix/forces/drag.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/forces/uniform_field.hpp"
#include "partix/scene/initial_conditions.hpp"
#include "partix/system.hpp"
#include "partix/system/collider.hpp"
#include "partix/system/emitter.hpp"

namespace partix {

// One explicitly placed particle.
struct BodyDesc {
  Vec3 position{};
  Vec3 velocity{};
  std::optional<double> mass{};    // unset: the uniform mass
  std::optional<double> radius{};  // unset: the uniform radius (if any)
  bool pinned = false;
};

// A mass-spring rope from start to end: `count` particles, springs between
// neighbours at their initial spacing.
struct RopeDesc {
  int count = 20;
  Vec3 start{0.0, 0.0, 0.0};
  Vec3 end{1.0, 0.0, 0.0};
  std::optional<double> mass{};  // per particle; unset: the uniform mass
  double stiffness = 1e3;        // ks, force / length
  double damping = 1.0;          // kd, force * time / length
  bool pin_start = true;
  bool pin_end = false;
};

// One body on a Kepler orbit about a central attractor, placed at
// pericentre on +x of the centre and moving in +y.
struct OrbitDesc {
  double semi_major_axis = 1.0;
  double eccentricity = 0.0;
  double gm = 1.0;  // the attractor's GM (the loader takes the scene's)
  Vec3 center{};
  std::optional<double> mass{};
};

// `count` particles uniform in a box with speed `speed` in uniformly random
// directions (in the x-y plane at the box's mid z for 2D), plus `velocity`.
struct UniformBoxDesc {
  std::int64_t count = 1000;
  Vec3 min{0.0, 0.0, 0.0};
  Vec3 max{1.0, 1.0, 1.0};
  double speed = 1.0;
  Vec3 velocity{};
  int dimensions = 3;
};

// A square cloth in the plane z = origin.z: count x count particles on a
// grid of side `size` from origin along +x and +y, with structural springs
// (grid neighbours), shear springs (diagonals) and bending springs (every
// second particle along x and y), all resting at their initial lengths.
// Pinned at the two corners of the far (+y) edge.
struct ClothDesc {
  int count = 20;                // particles per side, >= 2
  double size = 1.0;             // side length, length
  Vec3 origin{0.0, 0.0, 0.0};    // corner particle (0, 0)
  std::optional<double> mass{};  // per particle; unset: the uniform mass
  double stiffness = 1e3;        // structural ks, force / length
  double shear_stiffness = 1e2;  // diagonal springs, force / length
  double bend_stiffness = 1e1;   // bending springs, force / length
  double damping = 0.0;          // kd of every spring, force * time / length
  bool pin_corners = true;       // pin the corners (0, count-1) and (count-1, count-1)
};

using GeneratorDesc =
    std::variant<RopeDesc, OrbitDesc, ClothDesc, PlummerDesc, DiskGalaxyDesc, GalaxyPairDesc, UniformBoxDesc>;

// Springs between explicit particle indices (bodies first, then generators,
// in file order).
struct SpringsDesc {
  double stiffness = 1.0;
  double damping = 0.0;
  std::optional<double> rest_length{};  // unset: each spring's initial length
  std::vector<std::array<std::uint32_t, 2>> pairs{};
};

using ForceDesc = std::variant<UniformFieldDesc, DragDesc, SpringsDesc, CentralAttractorDesc, GravityDesc, BoidsDesc>;

struct OutputDesc {
  std::int64_t diagnostics_every = 1;  // steps between diagnostics rows (0: none)
  std::int64_t snapshot_every = 0;     // steps between CSV snapshots (0: initial and final only when asked)
  std::string dir;                     // output folder (CLI --out overrides)
};

struct SceneDesc {
  std::string name = "scene";
  SystemDesc system;  // dt, integrator, seed, uniform mass, cull, threads
  std::int64_t steps = 1000;
  OutputDesc output;
  std::optional<double> radius{};  // uniform particle radius: allocates radii
  std::vector<BodyDesc> bodies{};
  std::vector<GeneratorDesc> generators{};
  std::vector<ForceDesc> forces{};
  std::vector<ColliderDesc> colliders{};
  std::vector<EmitterDesc> emitters{};
};

// Builds the system: allocates what the scene needs, places particles,
// adds kernels, colliders and emitters. Throws SceneError on inconsistencies
// that only the whole scene reveals.
std::unique_ptr<System> build_system(const SceneDesc& scene);

// Attributes the scene needs (for `partix info` and the store).
AttrSet scene_attributes(const SceneDesc& scene);

}  // namespace partix

#pragma once
/// \file
/// The one interface every force kernel implements.
///
/// A kernel declares what it needs, adds its accelerations for a given state
/// (which may be an integrator's stage, not the store's own arrays), and may
/// report its potential energy. Each kernel writes only the acceleration
/// slots of the particles it owns in a pass, summing in a fixed order, so
/// results do not depend on the thread count. accumulate() is const and a
/// kernel keeps no state that it depends on: the system owns every spatial
/// structure and cache and hands them over in ForceState.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "partix/core/attributes.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/forces/kepler_part.hpp"
#include "partix/spatial/neighbor_types.hpp"

namespace partix {

class Neighbors;  ///< partix/spatial/neighbors.hpp
class Octree;     ///< partix/spatial/octree.hpp
class Collider;   ///< partix/system/collider.hpp
class Profile;    ///< partix/system/profile.hpp

/// Neighbour structure a kernel prefers under simulation.neighbors = "auto".
enum class Spatial : std::uint8_t { None, Grid, KdTree };

/// The Barnes-Hut octree a kernel asks the system for. Kernels with the
/// same parameters share one tree; it is built from each state the
/// integrator evaluates (once per derivative evaluation).
struct OctreeNeeds {
  int leaf_size = 0;   ///< most particles in a leaf (0: no octree)
  double theta = 0.0;  ///< opening angle the nodes' acceptance radii are set for (< 0: any; the kernel sets its own)
  bool active() const { return leaf_size > 0; }
  bool operator==(const OctreeNeeds&) const = default;
};

struct KernelNeeds {
  AttrSet attributes;               ///< attributes read beyond position/velocity
  Spatial spatial = Spatial::None;  ///< neighbour-structure preference (Grid / KdTree) under neighbors = "auto"
  NeighborNeeds neighbors{};        ///< radius / k / periodic box of its neighbour queries
  OctreeNeeds octree{};             ///< the octree it walks
  /// The system keeps a per-particle potential buffer for this kernel,
  /// filled alongside the forces, so diagnostics of the last evaluated
  /// state cost no second evaluation (see ForceState::potential).
  bool potential_cache = false;
  /// The kernel applies torques: the system then integrates each sphere's
  /// angular velocity with its velocity (ParticleStore::enable_spin); the
  /// state blocks the kernel sees hold omega after v (rows 3..5) and it
  /// adds angular accelerations (torque / I) to rows 3..5 of a.
  bool spin = false;
};

/// A state of the system as a kernel reads it. x and v are full 3*stride
/// blocks in the store's layout: component c of particle i is at c*stride+i.
/// Every structure the kernel declared in its needs is here, built for this
/// state (the octree) or for the step's start (neighbour search).
struct ForceState {
  const ParticleStore& store;  ///< masses, radii, ids, pinned flags
  const double* x;
  const double* v;
  double t;
  /// Built by the rebuild phase when some kernel declared NeighborNeeds;
  /// null otherwise. Query it with points() (this state's positions).
  const Neighbors* neighbors = nullptr;
  /// Built from x when some kernel declared OctreeNeeds; null otherwise.
  const Octree* octree = nullptr;
  /// Kernels with needs().potential_cache: where accumulate() writes
  /// each particle's potential (kernel-defined units), and whether the
  /// buffer already holds it for exactly this state (potential() may then
  /// sum it instead of evaluating again). Owned by the system, which
  /// counts it current for this state after accumulate(), potential() or
  /// particle_energies(): a kernel with the cache fills it in each.
  double* potential = nullptr;
  bool potential_current = false;
  /// The Boris pusher's split evaluation: kernels with a magnetic part
  /// (has_magnetic()) leave q v x B / m out of accumulate() and report it
  /// through magnetic() instead.
  bool split_magnetic = false;
  std::size_t n() const { return store.size(); }
  PointsView points() const { return {x, store.stride(), store.size()}; }
  std::size_t stride() const { return store.stride(); }
  double mass(std::size_t i) const { return store.mass(i); }
};

/// What a position-based kernel (PBF) projects: the store holds the step's
/// predicted state, the integrator's unconstrained (x*, v*) under the other
/// kernels' forces, which the kernel moves onto its constraints.
struct ProjectionState {
  ParticleStore& store;
  double dt;          ///< the step just taken
  double dt_nominal;  ///< the scene's step (larger than dt when a step was shortened to land on a time)
  std::int64_t step;  ///< its number (1 for the first)
  /// Brought up to date with the predicted positions: the kernel's pairs
  /// are those of x*, found once per step as Macklin & Mueller do.
  const Neighbors* neighbors = nullptr;
  /// The scene's colliders, for the kernel to apply inside its iterations
  /// (the system applies them once more afterwards; a particle the kernel
  /// left on a collider's surface gets no restitution or friction response
  /// there: its velocity comes from its position change).
  std::span<const std::unique_ptr<Collider>> colliders{};
  /// Where the kernel may time its parts (`partix run --profile`); may be null.
  Profile* profile = nullptr;
};

/// What a kernel without a Jacobian knows of its fastest motion, for the
/// stability advisor (`partix info`): an angular frequency and what sets it.
struct FrequencyHint {
  double omega = 0.0;  ///< rad/time; infinity: unbounded (gravity at zero softening)
  std::string what;    ///< "contact of two grains of radius 2 mm", ...
  /// True when a step past the method's limit at omega blows the run up
  /// (a contact spring); false when it only leaves the motion unresolved
  /// (two bodies passing inside the softening length).
  bool bounds_stability = true;
};

/// What a kernel leaves in the run folder when a run ends: tables (the CLI
/// writes `<name>.csv`) and maps of a quantity on a grid in the xy plane
/// (`<name>.csv` and a heat map `<name>.png` with `lines` drawn over it).
struct KernelTable {
  std::string name;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};
struct KernelMap {
  std::string name, unit;
  double x0 = 0.0, y0 = 0.0, cell = 1.0;  ///< the lower-left corner and the cell size
  std::size_t nx = 0, ny = 0;
  std::vector<double> values;                ///< nx * ny, row by row from y0 up
  double scale_max = 0.0;                    ///< the heat map's top colour (0: the largest value)
  std::vector<std::array<double, 4>> lines;  ///< segments (x0, y0, x1, y1) drawn over the map (walls)
};
struct KernelOutputs {
  std::vector<KernelTable> tables;
  std::vector<KernelMap> maps;
};

class ForceKernel {
 public:
  virtual ~ForceKernel() = default;
  virtual std::string_view name() const = 0;
  virtual KernelNeeds needs() const { return {}; }
  /// One line for `partix info`: method, parameters, precision.
  virtual std::string describe() const { return std::string(name()); }
  /// Adds this kernel's acceleration to a (a state_len() block: 3*stride,
  /// or 6*stride with spins, whose rows 3..5 take angular accelerations).
  virtual void accumulate(const ForceState& s, double* a) const = 0;
  /// Block time steps: adds the accelerations of the listed targets only
  /// (their rows of a), every particle acting on them, for kernels that say
  /// so in accumulates_subsets(): forces of the positions alone, no state.
  virtual bool accumulates_subsets() const { return false; }
  virtual void accumulate_subset(const ForceState& s, double* a, std::span<const std::uint32_t> targets) const;
  virtual bool has_potential() const { return false; }
  virtual double potential(const ForceState&) const { return 0.0; }
  /// Adds each particle's share of potential() to e (n values; a pair's
  /// energy split half and half), for the energy guard's report of where
  /// energy went. False: the kernel cannot split it (e is left alone).
  virtual bool particle_energies(const ForceState& /*s*/, double* /*e*/) const { return false; }
  /// False for kernels that dissipate or feed energy (damping, contacts,
  /// agents), so that the total energy is no conservation check: the
  /// energy guard is then off unless a scene asks for it.
  virtual bool conservative() const { return has_potential(); }
  /// Implicit integrators need the derivative of the accelerations. A kernel
  /// that can supply it says so and adds (da/dx) ux + (da/dv) uv for its own
  /// particles' slots to out (a matrix-free product: no global matrix). A
  /// kernel without one makes such integrators refuse the system.
  virtual bool has_jacobian() const { return false; }
  virtual void jacobian_product(const ForceState& /*s*/, const double* /*ux*/, const double* /*uv*/,
                                double* /*out*/) const {}
  /// Called after particles are removed or reordered: old_index[new] gives
  /// the previous index of each surviving particle. Kernels that hold
  /// particle indices (springs) remap them here.
  virtual void on_reindex(std::span<const std::uint32_t> /*old_index*/, std::size_t /*old_size*/) {}
  /// Velocity constraints applied after each step, in the collide phase
  /// (boids keep their speeds within bounds and add heading noise here).
  /// dt is the step just taken. Returns whether it changed the state.
  virtual bool constrain(ParticleStore& /*store*/, std::int64_t /*step*/, double /*dt*/) const { return false; }
  /// Position-based dynamics: true for a kernel whose constraints act on
  /// positions after each step (PBF), in the collide phase before the
  /// colliders. project() moves the store's predicted positions x* to x
  /// and adds (x - x*) / dt to the velocities (the paper's v = (x - x_0) /
  /// dt, since x* = x_0 + dt v* under semi-implicit Euler). Such a kernel
  /// usually adds no acceleration of its own.
  virtual bool projects() const { return false; }
  virtual void project(const ProjectionState& /*s*/) const {}
  /// Particles the kernel takes out after each committed step, in the cull
  /// phase (a crowd's agents that reached an exit): cull() clears keep[i]
  /// for each (s is the new state, s.t its time) and may record them.
  /// Returns whether it cleared any. Only called when culls() is true.
  virtual bool culls() const { return false; }
  virtual bool cull(const ForceState& /*s*/, std::span<std::uint8_t> /*keep*/) { return false; }
  /// A velocity-dependent magnetic part a = (q/m) v x B, which the Boris
  /// pusher rotates exactly: such a kernel adds its gyro vectors
  /// Omega_i = q_i B(x_i) / m_i (3*stride block, rad/time) to omega, and
  /// omits the part from accumulate() when s.split_magnetic is set.
  virtual bool has_magnetic() const { return false; }
  virtual void magnetic(const ForceState& /*s*/, double* /*omega*/) const {}
  /// Called once a step has passed its checks, with its new state (t is
  /// the new time, dt the step taken): kernels that carry history between
  /// steps (contact springs) advance it here, so a failed step never
  /// touches it.
  virtual void end_step(const ForceState& /*s*/, double /*dt*/) {}
  /// What the kernel carries from step to step (contact histories), as
  /// bytes restore_state() takes back exactly: a checkpoint resumes with the
  /// same bits. Empty for the stateless kernels (most).
  virtual std::vector<std::uint8_t> save_state() const { return {}; }
  /// Takes back save_state()'s bytes, for the same particles in the same
  /// order. Throws std::invalid_argument for bytes it cannot read.
  virtual void restore_state(std::span<const std::uint8_t> /*bytes*/) {}
  /// The fastest motion this kernel can drive, for kernels whose Jacobian
  /// does not tell (the advisor measures those that have one); none: no hint.
  virtual std::optional<FrequencyHint> frequency_hint(const ForceState& /*s*/) const { return std::nullopt; }
  /// The unsoftened Newtonian gravity this kernel computes, for the
  /// Wisdom-Holman map (Derivatives::kepler_part); none by default.
  virtual KeplerPart kepler_part() const { return {}; }
  /// Tables and maps for the run folder (a crowd's exit times and density
  /// map), filled from what the kernel gathered over the run.
  virtual void outputs(KernelOutputs& /*out*/) const {}
  /// Extra named diagnostics of the state (columns of diagnostics.csv).
  virtual void measures(const ForceState& /*s*/, std::vector<std::pair<std::string, double>>& /*out*/) const {}
};

inline void ForceKernel::accumulate_subset(const ForceState&, double*, std::span<const std::uint32_t>) const {
  throw std::logic_error(std::string(name()) + ": cannot evaluate the accelerations of a subset of particles");
}

}  // namespace partix

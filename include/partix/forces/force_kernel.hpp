#pragma once
// The one interface every force kernel implements.
//
// A kernel declares what it needs, adds its accelerations for a given state
// (which may be an integrator's stage, not the store's own arrays), and may
// report its potential energy. Each kernel writes only the acceleration
// slots of the particles it owns in a pass, summing in a fixed order, so
// results do not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "partix/core/attributes.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/spatial/neighbor_types.hpp"

namespace partix {

class Neighbors;  // partix/spatial/neighbors.hpp

// Spatial structures a kernel may ask the system to keep up to date.
enum class Spatial : std::uint8_t { None, Grid, KdTree, Octree };

struct KernelNeeds {
  AttrSet attributes;  // attributes read beyond position/velocity
  Spatial spatial =
      Spatial::None;  // structure to rebuild before integrating (Grid / KdTree: a preference under neighbors = "auto")
  NeighborNeeds neighbors{};  // radius / k / periodic box of its neighbour queries
};

// A state of the system as a kernel reads it. x and v are full 3*stride
// blocks in the store's layout: component c of particle i is at c*stride+i.
struct ForceState {
  const ParticleStore& store;  // masses, radii, ids, pinned flags
  const double* x;
  const double* v;
  double t;
  // Built by the rebuild phase when some kernel declared NeighborNeeds;
  // null otherwise. Query it with points() (this state's positions).
  const Neighbors* neighbors = nullptr;
  std::size_t n() const { return store.size(); }
  PointsView points() const { return {x, store.stride(), store.size()}; }
  std::size_t stride() const { return store.stride(); }
  double mass(std::size_t i) const { return store.mass(i); }
};

class ForceKernel {
 public:
  virtual ~ForceKernel() = default;
  virtual std::string_view name() const = 0;
  virtual KernelNeeds needs() const { return {}; }
  // One line for `partix info`: method, parameters, precision.
  virtual std::string describe() const { return std::string(name()); }
  // Adds this kernel's acceleration to a (3*stride block).
  virtual void accumulate(const ForceState& s, double* a) const = 0;
  virtual bool has_potential() const { return false; }
  virtual double potential(const ForceState&) const { return 0.0; }
  // Implicit integrators need the derivative of the accelerations. A kernel
  // that can supply it says so and adds (da/dx) ux + (da/dv) uv for its own
  // particles' slots to out (a matrix-free product: no global matrix). A
  // kernel without one makes such integrators refuse the system.
  virtual bool has_jacobian() const { return false; }
  virtual void jacobian_product(const ForceState& /*s*/, const double* /*ux*/, const double* /*uv*/,
                                double* /*out*/) const {}
  // Called after particles are removed or reordered: old_index[new] gives
  // the previous index of each surviving particle. Kernels that hold
  // particle indices (springs) remap them here.
  virtual void on_reindex(std::span<const std::uint32_t> /*old_index*/, std::size_t /*old_size*/) {}
  // Velocity constraints applied after each step, in the collide phase
  // (boids keep their speeds within bounds and add heading noise here).
  // Returns whether it changed the state.
  virtual bool constrain(ParticleStore& /*store*/, std::int64_t /*step*/) const { return false; }
  // Extra named diagnostics of the state (columns of diagnostics.csv).
  virtual void measures(const ForceState& /*s*/, std::vector<std::pair<std::string, double>>& /*out*/) const {}
};

}  // namespace partix

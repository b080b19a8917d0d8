#pragma once
/// \file
/// Self-gravity: softened direct summation (the O(N^2) reference) and a
/// Barnes-Hut octree with quadrupole moments. Both share GravityDesc.
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "partix/forces/force_kernel.hpp"
#include "partix/forces/gravity_let.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

enum class GravitySolver : std::uint8_t { Direct, BarnesHut };
/// Mixed: Barnes-Hut interactions in single precision on offsets from each
/// group's centre, sums of lanes in double; tree, moments and state stay
/// double. Direct summation is the reference and always double.
enum class GravityPrecision : std::uint8_t { Double, Mixed };

struct GravityDesc {
  static constexpr std::string_view kType = "gravity";
  GravitySolver solver = GravitySolver::BarnesHut;
  double G = 1.0;                                         ///< gravitational constant (N-body units: 1)
  double softening = 0.01;                                ///< Plummer softening length eps, length units
  double theta = 0.5;                                     ///< Barnes-Hut opening angle (0: exact walk)
  int leaf_size = 16;                                     ///< most particles in a tree leaf
  int group_size = 64;                                    ///< most targets sharing one tree walk
  bool quadrupole = true;                                 ///< quadrupole moments (false: monopole only)
  GravityPrecision precision = GravityPrecision::Double;  ///< Barnes-Hut interaction arithmetic
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// Counters of the last evaluation, for benchmarks (observations only:
/// nothing computed depends on them).
struct GravityStats {
  double interactions = 0.0;  ///< particle-particle + particle-cell, last evaluation
  std::size_t nodes = 0;      ///< tree nodes, last evaluation (0 for direct)
  double walk_s = 0.0;        ///< force time, last evaluation (the system times the tree build)
};

class DirectGravity final : public ForceKernel {
 public:
  explicit DirectGravity(const GravityDesc& d) : d_(d) {}
  std::string_view name() const override { return "gravity_direct"; }
  std::string describe() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool accumulates_subsets() const override { return true; }
  void accumulate_subset(const ForceState& s, double* a, std::span<const std::uint32_t> targets) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  /// Potential per unit mass at each particle (phi_i), for tests.
  void potentials(const ForceState& s, double* phi) const;
  bool particle_energies(const ForceState& s, double* e) const override;
  std::optional<FrequencyHint> frequency_hint(const ForceState& s) const override;
  KeplerPart kepler_part() const override { return {.G = d_.G}; }
  const GravityDesc& desc() const { return d_; }

 private:
  GravityDesc d_;
};

/// Barnes-Hut over the system's shared octree (ForceState::octree). The
/// potential comes almost free with the forces (the sums share every term),
/// so each evaluation fills the system's potential cache: diagnostics at the
/// last evaluated state (every leapfrog step) cost no second walk.
class BarnesHutGravity final : public ForceKernel {
 public:
  explicit BarnesHutGravity(const GravityDesc& d) : d_(d) {}
  std::string_view name() const override { return "gravity_barnes_hut"; }
  std::string describe() const override;
  KernelNeeds needs() const override {
    KernelNeeds k;
    k.octree = {.leaf_size = d_.leaf_size, .theta = d_.theta};
    k.potential_cache = true;
    return k;
  }
  void accumulate(const ForceState& s, double* a) const override;
  bool accumulates_subsets() const override { return true; }
  void accumulate_subset(const ForceState& s, double* a, std::span<const std::uint32_t> targets) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  /// Potential per unit mass at each particle (phi_i), for tests.
  void potentials(const ForceState& s, double* phi) const;
  bool particle_energies(const ForceState& s, double* e) const override;
  std::optional<FrequencyHint> frequency_hint(const ForceState& s) const override;
  KeplerPart kepler_part() const override { return {.G = d_.G}; }
  const GravityDesc& desc() const { return d_; }
  const GravityStats& stats() const { return stats_; }
  /// Forces (a, added) and potentials (phi, written; either may be null) of
  /// this process's particles and of other processes' locally essential
  /// trees (forces/gravity_let.hpp) on this process's particles; with
  /// particle_work, each target's interaction count (store order). No
  /// remote trees: the bits of accumulate().
  void accumulate_with(const ForceState& s, double* a, double* phi, std::span<const LetTree> remote,
                       double* particle_work) const;

 private:
  /// active: null, or one flag a particle (store order) for the targets
  /// whose accelerations are wanted (block time steps); phi then null.
  void evaluate(const ForceState& s, double* a, double* phi, const std::uint8_t* active = nullptr,
                std::span<const LetTree> remote = {}, double* particle_work = nullptr) const;
  const double* current_potentials(const ForceState& s, std::vector<double>& own) const;
  GravityDesc d_;
  mutable GravityStats stats_;
};

/// Two bodies of the largest mass inside the softening length oscillate at
/// sqrt(2 G m / eps^3) (the curvature of the Plummer potential at its
/// centre); unbounded at zero softening. Not a stability bound of the run:
/// a step past it leaves such close pairs unresolved.
FrequencyHint softened_pair_frequency(const ForceState& s, double G, double softening);

/// The kernel of d.solver (what GravityDesc::build makes).
std::unique_ptr<ForceKernel> make_gravity(const GravityDesc& d);

}  // namespace partix

#pragma once
// Self-gravity: softened direct summation (the O(N^2) reference) and a
// Barnes-Hut octree with quadrupole moments. Both share GravityDesc.
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "partix/forces/force_kernel.hpp"

namespace partix {

enum class GravitySolver : std::uint8_t { Direct, BarnesHut };
// Mixed: Barnes-Hut interactions in single precision on offsets from each
// group's centre, sums of lanes in double; tree, moments and state stay
// double. Direct summation is the reference and always double.
enum class GravityPrecision : std::uint8_t { Double, Mixed };

struct GravityDesc {
  GravitySolver solver = GravitySolver::BarnesHut;
  double G = 1.0;                                         // gravitational constant (N-body units: 1)
  double softening = 0.01;                                // Plummer softening length eps, length units
  double theta = 0.5;                                     // Barnes-Hut opening angle (0: exact walk)
  int leaf_size = 16;                                     // most particles in a tree leaf
  int group_size = 64;                                    // most targets sharing one tree walk
  bool quadrupole = true;                                 // quadrupole moments (false: monopole only)
  GravityPrecision precision = GravityPrecision::Double;  // Barnes-Hut interaction arithmetic
};

// Per-evaluation counters, for benchmarks and `partix info`.
struct GravityStats {
  double interactions = 0.0;  // particle-particle + particle-cell, last evaluation
  std::size_t nodes = 0;      // tree nodes, last evaluation (0 for direct)
  double build_s = 0.0;       // tree build time, last evaluation
  double walk_s = 0.0;        // force time, last evaluation
};

class DirectGravity final : public ForceKernel {
 public:
  explicit DirectGravity(const GravityDesc& d) : d_(d) {}
  std::string_view name() const override { return "gravity_direct"; }
  std::string describe() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  // Potential per unit mass at each particle (phi_i), for tests.
  void potentials(const ForceState& s, double* phi) const;
  const GravityDesc& desc() const { return d_; }

 private:
  GravityDesc d_;
};

class Octree;

class BarnesHutGravity final : public ForceKernel {
 public:
  explicit BarnesHutGravity(const GravityDesc& d);
  ~BarnesHutGravity() override;
  std::string_view name() const override { return "gravity_barnes_hut"; }
  std::string describe() const override;
  KernelNeeds needs() const override { return {.attributes = {}, .spatial = Spatial::Octree}; }
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  void potentials(const ForceState& s, double* phi) const;
  const GravityDesc& desc() const { return d_; }
  const GravityStats& stats() const { return stats_; }
  // Bytes held between evaluations (tree, sorted copies), for memory reports.
  std::size_t bytes() const;

 private:
  void evaluate(const ForceState& s, double* a, double* phi) const;
  void ensure_potential(const ForceState& s) const;
  GravityDesc d_;
  std::unique_ptr<Octree> tree_;
  mutable std::vector<double> phi_;  // potential per unit mass of the last evaluation
  mutable GravityStats stats_;
};

std::unique_ptr<ForceKernel> make_gravity(const GravityDesc& d);

}  // namespace partix

#pragma once
/// \file
/// Coulomb forces between charged particles: a_i = (k q_i / m_i) E(x_i),
/// E(x) = sum_j q_j (x - x_j) / (|x - x_j|^2 + eps^2)^(3/2). Direct
/// summation (the O(N^2) reference) and a Barnes-Hut walk of the system's
/// octree with signed sources: monopole, dipole, quadrupole and octupole
/// moments about each cell's geometric centre (a centre of charge is
/// undefined for a neutral cell, and a neutral cell's field is its dipole's
/// and higher), a cell accepted when every target lies beyond l / theta of
/// that centre, l the longest side of the cell's box (gravity's theta; every
/// source lies within sqrt(3) l / 2, so the expansion converges for
/// theta < 1). Charges are the `charge` attribute.
#include <cstdint>
#include <memory>
#include <string_view>

#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

enum class CoulombSolver : std::uint8_t { Direct, Tree };

struct CoulombDesc {
  static constexpr std::string_view kType = "coulomb";
  CoulombSolver solver = CoulombSolver::Tree;
  double k = 1.0;          ///< Coulomb constant k_e: 1 in N-body-style units, 8.9875517923e9 N m^2/C^2 in SI
  double softening = 0.0;  ///< Plummer softening eps, length (0: exact)
  double theta = 0.5;      ///< tree opening angle, in (0, 1)
  int leaf_size = 16;      ///< most particles in a tree leaf
  int group_size = 64;     ///< most targets sharing one tree walk
  int order = 3;           ///< expansion order: 1 dipole, 2 quadrupole, 3 octupole
  AttrSet attributes() const { return {Attr::Charge}; }
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// Counters of the last evaluation, for benchmarks (observations only).
struct CoulombStats {
  double interactions = 0.0;  ///< particle-particle + particle-cell, last evaluation
  double walk_s = 0.0;        ///< moments and walk, last evaluation
};

class DirectCoulomb final : public ForceKernel {
 public:
  explicit DirectCoulomb(const CoulombDesc& d) : d_(d) {}
  std::string_view name() const override { return "coulomb_direct"; }
  std::string describe() const override;
  KernelNeeds needs() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  /// Electric potential per unit charge at each particle (k sum_j q_j / r),
  /// without its own term.
  void potentials(const ForceState& s, double* phi) const;
  bool particle_energies(const ForceState& s, double* e) const override;
  const CoulombDesc& desc() const { return d_; }

 private:
  CoulombDesc d_;
};

class TreeCoulomb final : public ForceKernel {
 public:
  explicit TreeCoulomb(const CoulombDesc& d) : d_(d) {}
  std::string_view name() const override { return "coulomb_tree"; }
  std::string describe() const override;
  KernelNeeds needs() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  void potentials(const ForceState& s, double* phi) const;
  bool particle_energies(const ForceState& s, double* e) const override;
  const CoulombDesc& desc() const { return d_; }
  const CoulombStats& stats() const { return stats_; }

 private:
  void evaluate(const ForceState& s, double* a, double* phi) const;
  CoulombDesc d_;
  mutable CoulombStats stats_;
};

}  // namespace partix

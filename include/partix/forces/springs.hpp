#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

struct Spring {
  std::uint32_t a = 0;       ///< particle index
  std::uint32_t b = 0;       ///< particle index
  double rest_length = 0.0;  ///< length units
  double stiffness = 0.0;    ///< ks, force / length
  double damping = 0.0;      ///< kd, force * time / length, along the axis
};

/// Springs between explicit particle indices (bodies first, then generators,
/// in file order).
struct SpringsDesc {
  static constexpr std::string_view kType = "springs";
  double stiffness = 1.0;
  double damping = 0.0;
  std::optional<double> rest_length{};  ///< unset: each spring's initial length
  std::vector<std::array<std::uint32_t, 2>> pairs{};
  std::unique_ptr<ForceKernel> build(BuildContext& c) const;
  void check(const SceneDesc& s, Keys& k) const;
};

/// Damped Hooke springs: F_a = -[ks (|l| - r) + kd (dl/dt . l)/|l|] l/|l|,
/// l = x_a - x_b, and F_b = -F_a. For determinism each particle sums its
/// own incident springs in a fixed order (a CSR adjacency), so no two tasks
/// write one slot.
class Springs final : public ForceKernel {
 public:
  explicit Springs(std::vector<Spring> springs);
  std::string_view name() const override { return "springs"; }
  void accumulate(const ForceState& s, double* a) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_product(const ForceState& s, const double* ux, const double* uv, double* out) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  bool particle_energies(const ForceState& s, double* e) const override;
  bool conservative() const override;
  void on_reindex(std::span<const std::uint32_t> old_index, std::size_t old_size) override;
  /// The springs as they are now (culling and reordering renumber and drop
  /// them), for a checkpoint.
  std::vector<std::uint8_t> save_state() const override;
  void restore_state(std::span<const std::uint8_t> bytes) override;
  const std::vector<Spring>& springs() const { return springs_; }

 private:
  void build_adjacency();
  std::vector<Spring> springs_;
  std::vector<std::uint32_t> offsets_;   ///< CSR over particles
  std::vector<std::uint32_t> incident_;  ///< spring indices, in spring order
  std::uint32_t max_index_ = 0;
};

}  // namespace partix

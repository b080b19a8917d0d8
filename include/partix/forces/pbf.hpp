#pragma once
/// \file
/// Position Based Fluids (Macklin & Mueller, SIGGRAPH 2013): an
/// incompressible liquid as a density constraint on each particle, solved
/// by Jacobi iterations on the predicted positions after every step.
///
/// The step, as the paper's Algorithm 1 and the engine's phases read it:
/// the integrator applies the other kernels' forces (gravity) and predicts
/// x* (semi-implicit Euler: v* = v + dt a, x* = x + dt v*); the collide
/// phase hands x* to project(), which finds each particle's neighbours
/// within h once, then `iterations` times computes
///   rho_i = sum_j m_j W_poly6(x_i - x_j, h),  C_i = rho_i / rho_0 - 1,
///   lambda_i = -C_i / (sum_k |grad_k C_i|^2 + epsilon),
///   dx_i = (1 / rho_0) sum_j m_j (lambda_i + lambda_j + s_corr) grad W_spiky(x_i - x_j, h),
///   s_corr = -k (W(x_i - x_j) / W(dq))^n,
/// moves every particle by dx_i and out of the colliders, sets
/// v = v* + (x - x*) / dt, then applies vorticity confinement and XSPH
/// viscosity to v. Each particle writes only its own slots, in a fixed
/// neighbour order, so the result has the same bits with any thread count.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"
#include "partix/spatial/uniform_grid.hpp"

namespace partix {

struct PbfDesc {
  static constexpr std::string_view kType = "pbf";
  double smoothing_length = 0.0;  ///< h, length (> 0): the kernels' support
  double rest_density = 1000.0;   ///< rho_0, mass/length^3
  int iterations = 4;             ///< Jacobi iterations of the density constraint per step
  /// epsilon of lambda's denominator, as a fraction of the constraint's
  /// stiffness at rest (lattice_gradient_norm): constraint force mixing
  /// that keeps lambda bounded where a particle has few neighbours.
  double relaxation = 0.01;
  /// Only compression is corrected (C_i = max(C_i, 0)): a free surface,
  /// where neighbours are missing, is not pulled together. The artificial
  /// pressure then still keeps particles from clumping.
  bool unilateral = true;
  /// k of s_corr (0: off), as a compression: s_corr = -k (W / W(dq))^n
  /// enters lambda as a density excess of k (W / W(dq))^n would, so that k
  /// means the same at every scale and resolution (the paper's k = 0.1 is
  /// in its own units).
  double artificial_pressure = 0.001;
  double artificial_pressure_radius = 0.2;  ///< |dq| / h, in (0, 1)
  int artificial_pressure_exponent = 4;     ///< n
  double xsph_viscosity = 0.01;             ///< c of v_i += c sum_j (m_j / rho_0) (v_j - v_i) W_ij
  double vorticity = 0.0;                   ///< epsilon of f = epsilon (N x omega), length/time (0: off)
  /// Whole-scene checks with the table's file and line: semi-implicit
  /// Euler, and h against the spacing of every mass the scene places.
  void check(const SceneDesc& s, Keys& k) const;
  std::unique_ptr<ForceKernel> build(BuildContext& c) const;
};

class Pbf final : public ForceKernel {
 public:
  /// spacing: the lattice spacing of the liquid at rest, (m / rho_0)^(1/3)
  /// (PbfDesc::build passes it; 0: no calibration). The SPH sum over a
  /// cubic lattice of that spacing is not exactly rho_0 (1.0098 rho_0 at
  /// h = 2 spacings), so the constraint's target is that sum: a block at
  /// rest stays at rest instead of springing apart by a per cent.
  explicit Pbf(const PbfDesc& d, double spacing = 0.0);
  /// The density the constraint holds: rho_0 times the lattice factor.
  double target_density() const { return rho_target_; }
  /// sum over the sites of a cubic lattice of spacing s of s^3 W_poly6(r, h).
  static double lattice_factor(double spacing, double h);
  /// sum_k |grad_k C_i|^2 of a particle inside that lattice at rest: the
  /// constraint's stiffness, which makes s_corr and epsilon scale free.
  static double lattice_gradient_norm(double spacing, double h);
  std::string_view name() const override { return "pbf"; }
  KernelNeeds needs() const override;
  std::string describe() const override;
  /// No acceleration: the liquid acts through project().
  void accumulate(const ForceState&, double*) const override {}
  bool conservative() const override { return false; }
  bool projects() const override { return true; }
  void project(const ProjectionState& s) const override;
  /// density_error_mean / density_error_max: the compression
  /// max(rho / target_density() - 1, 0) over the particles, at the current positions
  /// (a free surface's particles lack neighbours, so their rho is below
  /// rho_0 by construction and tells nothing of incompressibility);
  /// pbf_iterations: the iterations each step ran. --profile splits the
  /// kernel's time into pbf_neighbours, pbf_constraint and pbf_viscosity.
  void measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const override;
  const PbfDesc& desc() const { return d_; }
  /// Bytes of the last step's neighbour lists and scratch.
  std::size_t bytes() const;
  /// Neighbour pairs (each counted from both sides) of the last step's lists.
  std::size_t neighbour_pairs() const { return list_.size(); }

  /// The SPH kernels of the paper (3D), public for their tests.
  static double poly6(double r2, double h);
  /// d/dr of the spiky kernel 15 / (pi h^6) (h - r)^3, as a factor g with
  /// grad W(d) = g * d (d the displacement, r = |d|).
  static double spiky_gradient_factor(double r, double h);
  /// Each particle's density at positions p, with pairs from a grid built
  /// for p (cells of at least h).
  void densities(const ParticleStore& store, const PointsView& p, const UniformGrid& grid,
                 std::vector<double>& rho) const;

 private:
  PbfDesc d_;
  double h2_, w_dq_, epsilon_, rho_target_, s_corr_scale_;
  /// Scratch of project(), reused between steps (no state: every step
  /// recomputes it from the store).
  mutable std::vector<std::uint32_t> start_{}, list_{};
  mutable std::vector<double> lambda_{}, dx_{}, x_star_{}, omega_{}, dv_{};
};

}  // namespace partix

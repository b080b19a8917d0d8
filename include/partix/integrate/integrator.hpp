#pragma once
/// \file
/// The one integrator interface. An integrator sees the system only through
/// "accelerations of this state": it never knows which kernels exist. State
/// vectors are the store's full 3*stride blocks, so whole-state algebra is a
/// loop over one contiguous array (Eigen maps in the implementations).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "partix/forces/kepler_part.hpp"

namespace partix {

/// What the integrator may ask of the system.
class Derivatives {
 public:
  virtual ~Derivatives() = default;
  /// Writes into a (3*stride) the accelerations of the state (x, v) at t.
  virtual void accelerations(const double* x, const double* v, double t, double* a) = 0;

  /// For implicit methods. The Jacobian is only ever applied, never formed
  /// (matrix-free Newton-CG), so a kernel adds its part without the system
  /// needing a global sparse matrix.
  ///
  /// Writes out = (da/dx) ux + (da/dv) uv at the state (x, v, t); rows of
  /// constrained (pinned) particles are zero, as their accelerations are.
  virtual void jacobian_product(const double* /*x*/, const double* /*v*/, double /*t*/, const double* /*ux*/,
                                const double* /*uv*/, double* /*out*/) {}
  /// The name of a force kernel that cannot supply its Jacobian, or "" when
  /// every kernel can (then jacobian_product is exact up to the kernels'
  /// documented approximations).
  virtual std::string_view missing_jacobian() const { return "no Jacobian available"; }
  /// Writes the mass of each slot of a 3*stride block (1 in padding slots),
  /// so an implicit method can form the symmetric M - h K_v - h^2 K_x.
  virtual void masses(double* m) const = 0;
  /// Zeroes the components of u that belong to constrained particles: the
  /// filter S of Baraff & Witkin's modified conjugate gradient.
  virtual void filter_constrained(double* /*u*/) const {}

  /// The particles in the block: slots from here to stride are padding.
  /// 0: every slot is a particle.
  virtual std::size_t particles() const { return 0; }
  /// For the Wisdom-Holman map: the Keplerian part of the forces, which it
  /// drifts exactly and takes out of the kicks.
  virtual KeplerPart kepler_part() const { return {}; }

  /// For block time steps: writes the accelerations of the listed
  /// particles (their three rows of a; other rows untouched) at the state
  /// (x, v, t), every particle acting on them. Only systems whose kernels
  /// all restrict themselves to targets (ForceKernel::accumulates_subsets)
  /// take block steps; the default evaluates everything.
  virtual void accelerations_of(const double* x, const double* v, double t, double* a, std::size_t len,
                                std::span<const std::uint32_t> active) {
    std::vector<double> all(len);
    accelerations(x, v, t, all.data());
    const std::size_t stride = len / 3;
    for (const std::uint32_t i : active)
      for (int c = 0; c < 3; ++c) a[c * stride + i] = all[c * stride + i];
  }
  /// For the Boris pusher: writes into a the accelerations of every force
  /// but the magnetic part (q/m) v x B, and into omega (3*stride) the gyro
  /// vectors q B / m of that part, at (x, v, t). Returns false when nothing
  /// is magnetic (a then holds the full accelerations, omega is untouched).
  virtual bool split_magnetic(const double* x, const double* v, double t, double* a, double* omega) {
    accelerations(x, v, t, a);
    (void)omega;
    return false;
  }
};

/// Work counters of a run, for reports and the work-precision benchmark.
struct StepCounters {
  std::int64_t accepted = 0;           ///< steps kept
  std::int64_t rejected = 0;           ///< steps an adaptive method tried and threw away
  std::int64_t evaluations = 0;        ///< derivative (acceleration) evaluations
  std::int64_t jacobian_products = 0;  ///< Jacobian-vector products (implicit methods)
  std::int64_t newton_iterations = 0;  ///< Newton iterations (implicit methods)
  std::int64_t cg_iterations = 0;      ///< conjugate-gradient iterations (implicit methods)
  std::int64_t cg_unconverged = 0;     ///< linear solves that stopped at the iteration limit (round-off bound)
  /// Block time steps: particle accelerations evaluated (a full evaluation
  /// counts every particle), against particles times sub-steps for one step
  /// shared by all.
  std::int64_t particle_evaluations = 0;
  std::int64_t substeps = 0;  ///< block time steps: sub-steps of the smallest occupied bin taken
};

/// The phase-space state of one step: the integrator reads the step's start
/// (x0, v0) and writes the new state to (x, v), so the system can keep the
/// last good state until the step has passed its checks. x may alias x0 and
/// v alias v0 (the step then works in place): read x0 / v0 only before
/// writing the same elements of x / v, pass by pass.
struct PhaseSpace {
  const double* x0;  ///< positions at the step's start, 3*stride
  const double* v0;  ///< velocities at the step's start, 3*stride
  double* x;         ///< new positions, 3*stride
  double* v;         ///< new velocities, 3*stride
  double* a;         ///< accelerations, 3*stride (the store's attribute): of (x0, v0) on entry when a_valid,
                     /// of (x, v) on return when StepResult::a_valid
  std::size_t len;   ///< 3*stride
  /// The same step in place on (x, v): for methods composed of sub-steps.
  PhaseSpace in_place() const { return {x, v, x, v, a, len}; }
};

/// What one step did. Fixed-step methods take the dt they are given;
/// adaptive methods may take less and propose the next dt.
struct StepResult {
  bool a_valid = false;   ///< s.a holds the accelerations of the new state
  double dt_taken = 0.0;  ///< the step actually made
  double dt_next = 0.0;   ///< the step to try next (fixed-step: the same dt)
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view doc() const = 0;
  /// Order of the global error (for tests and reports).
  virtual int order() const = 0;
  /// Advances (x, v) from t by (about) dt. On entry s.a holds the
  /// accelerations of (x, v) when a_valid is true.
  virtual StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) = 0;
  /// True for methods that call Derivatives::jacobian_product.
  virtual bool needs_jacobian() const { return false; }
  /// Steps rejected and solver iterations so far (the system counts accepted
  /// steps and evaluations itself).
  virtual StepCounters counters() const { return {}; }
  /// The method's own state between steps (a step controller's history), so
  /// a failed step can be undone and a checkpoint resumed exactly; empty for
  /// methods that keep none.
  virtual std::vector<double> state() const { return {}; }
  /// state() written into out, reusing its storage: the system saves the
  /// state before every step, where an allocation a step is felt by
  /// few-body runs.
  virtual void state_into(std::vector<double>& out) const { out = state(); }
  virtual void set_state(std::span<const double> /*state*/) {}
};

struct IntegratorOptions;
/// Creates a registered integrator by scene name; nullptr for an unknown name.
std::unique_ptr<Integrator> make_integrator(std::string_view name);
/// The same, with the adaptive and implicit settings of a scene.
std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& options);
/// Every registered name, sorted (validation messages and docs).
std::vector<std::string_view> integrator_names();
/// True for the registered methods that choose their own step.
bool is_adaptive_integrator(std::string_view name);

}  // namespace partix

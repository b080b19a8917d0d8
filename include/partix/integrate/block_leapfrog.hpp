#pragma once
/// \file
/// Block (power-of-two) individual time steps with a kick-drift-kick
/// leapfrog, as GADGET-2 and GADGET-4 take them for collisionless N-body
/// systems: each particle has a bin b and the step dt / 2^b, chosen from
/// its acceleration by dt_i = sqrt(2 eta length / |a_i|) (length: the
/// gravitational softening), so a galaxy's dense centre no longer sets
/// everyone's step.
///
/// One system step of dt is a sequence of sub-steps between the boundaries
/// of the occupied bins. At each boundary the particles whose step ends
/// there (the active ones) get new accelerations, every particle acting on
/// them at its drifted position, and a closing half kick; every particle
/// drifts at every sub-step. A particle may move to a smaller step at any
/// of its step ends, and to a larger one only where the larger step's grid
/// meets the current time, so bins stay nested. All bins end together at
/// dt: the state returned is synchronised and its accelerations are a full
/// evaluation (diagnostics, outputs and checkpoints see one time). Bins are
/// chosen afresh at each step's start from the accelerations, so the method
/// keeps no state between steps.
///
/// Kernels must evaluate subsets of targets (ForceKernel::
/// accumulates_subsets: gravity, direct or Barnes-Hut). With every
/// particle in bin 0 a step is leapfrog's.
#include <cstdint>
#include <vector>

#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"

namespace partix {

class BlockLeapfrog final : public Integrator {
 public:
  /// Refuses (std::invalid_argument) eta <= 0, length < 0 and max_level
  /// outside 1..30, as the scene loader does.
  explicit BlockLeapfrog(const BlockDesc& d);
  std::string_view name() const override { return "block-leapfrog"; }
  std::string_view doc() const override {
    return "kick-drift-kick leapfrog with block (power-of-two) individual time steps, dt_i = sqrt(2 eta length / "
           "|a_i|) (GADGET); order 2; gravity only";
  }
  int order() const override { return 2; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  StepCounters counters() const override { return counters_; }
  const BlockDesc& desc() const { return d_; }
  /// The bin whose step suits an acceleration of magnitude |a| (0: dt).
  int level_for(double a_norm, double dt) const;

 private:
  BlockDesc d_;
  StepCounters counters_;
  std::vector<std::uint8_t> level_;
  std::vector<std::uint32_t> active_;
  std::vector<std::int64_t> count_;  ///< particles in each bin
};

}  // namespace partix

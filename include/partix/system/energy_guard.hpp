#pragma once
/// \file
/// The accuracy guard: a run whose total energy has drifted from its start
/// by more than a bound is stopped or flagged, with the step, the time and
/// the particles whose energy changed most (simulation.max_energy_error).
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "partix/core/error.hpp"
#include "partix/core/vec3.hpp"

namespace partix {

class System;
struct Diagnostics;

struct EnergyContributor {
  std::uint64_t id = 0;
  double change = 0.0;  ///< its energy now minus at the guard's reference
  Vec3 position{};
};

struct EnergyReport {
  std::int64_t step = 0;
  double time = 0.0;
  double e0 = 0.0, e = 0.0;
  double relative_error = 0.0;  ///< |E - E0| / scale (|E0|, or K0 + |U0| when E0 = 0)
  double bound = 0.0;
  /// The particles whose energy changed most since the reference (two at
  /// most, largest |change| first); empty with a note when a kernel cannot
  /// split its energy or the particles are not those of the reference.
  std::vector<EnergyContributor> contributors{};
  std::string note{};
  std::string message() const;
};

/// Thrown by the CLI when the guard stops a run (exit 5).
class AccuracyError : public Error {
 public:
  explicit AccuracyError(EnergyReport r) : Error(r.message()), report(std::move(r)) {}
  EnergyReport report;
};

class EnergyGuard {
 public:
  /// Takes the system's current state as the reference: its energy E0 and
  /// each particle's energy by id. A resumed run passes the E0 of its
  /// start (and the scale) so the bound still means "since the start".
  EnergyGuard(const System& sys, double bound, std::optional<std::pair<double, double>> e0_and_scale = {});
  double e0() const { return e0_; }
  /// What the relative error divides by: |E0|, or K0 + |U0| when E0 is 0.
  double scale() const { return scale_; }
  double bound() const { return bound_; }
  double relative_error(double e) const { return std::abs(e - e0_) / scale_; }
  /// A report when the energy in d (the diagnostics of sys's current
  /// state) is off by more than the bound; nothing otherwise. Costs a
  /// per-particle energy evaluation only when it reports.
  std::optional<EnergyReport> check(const System& sys, const Diagnostics& d) const;

 private:
  double bound_;
  double e0_ = 0.0, scale_ = 1.0;
  std::vector<std::pair<std::uint64_t, double>> start_{};  // (id, energy), sorted by id
  bool split_ = true;
};

}  // namespace partix

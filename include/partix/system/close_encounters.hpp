#pragma once
/// \file
/// The close-encounter report (simulation.close_encounter): every pair of
/// particles that comes closer than a distance, with the step and time of
/// its closest approach, how close, how fast, and whether the step
/// resolved it.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace partix {

class System;

struct Encounter {
  std::uint64_t a = 0, b = 0;  ///< particle ids, a < b
  std::int64_t first_step = 0, closest_step = 0, last_step = 0;
  double closest_time = 0.0;
  double distance = 0.0;  ///< at the closest sampled approach
  double speed = 0.0;     ///< relative speed there
  /// |v_rel| dt / distance at the closest approach: above 1 the pair moved
  /// further in one step than it was apart, so the step did not resolve
  /// the encounter (its energy is not to be trusted).
  double step_over_distance = 0.0;
  bool resolved() const { return step_over_distance <= 1.0; }
  std::string describe() const;
};

/// Samples the pairs closer than the distance after each step (a cell
/// hash with cells of that size: O(N) per call plus the pairs found).
class CloseEncounters {
 public:
  explicit CloseEncounters(double distance);
  double distance() const { return distance_; }
  /// Looks at the system's current state; returns the encounters that
  /// ended at it (the pair is apart again), in (a, b) order.
  std::vector<Encounter> observe(const System& sys);
  /// The encounters still under way, ended now (at the end of a run).
  std::vector<Encounter> finish();
  std::size_t count() const { return count_; }
  /// The closest approach seen so far (open or ended).
  const std::optional<Encounter>& closest() const { return closest_; }

 private:
  double distance_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, Encounter> open_{};
  std::optional<Encounter> closest_{};
  std::size_t count_ = 0;
};

}  // namespace partix

#pragma once
/// \file
/// Wall time per named phase or kernel, for `partix run --profile`.
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace partix {

class Profile {
 public:
  struct Entry {
    std::string name;
    std::int64_t calls = 0;
    double total_s = 0.0;
  };
  void record(std::string_view name, double seconds);
  const std::vector<Entry>& entries() const { return entries_; }
  const Entry* find(std::string_view name) const;
  /// Timing costs two clock reads per phase and per kernel evaluation (~40%
  /// of a step for a one-body problem), so it is off until asked for
  /// (`partix run --profile`, System::set_profiling(true)).
  void set_enabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }

 private:
  bool enabled_ = false;
  std::vector<Entry> entries_;  ///< in first-recorded order: phases, then kernels
};

/// Records the lifetime of the scope under a name.
class ScopedTimer {
 public:
  ScopedTimer(Profile& p, std::string_view name)
      : p_(p),
        name_(name),
        t0_(p.enabled() ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{}) {}
  ~ScopedTimer() {
    if (p_.enabled()) p_.record(name_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Profile& p_;
  std::string_view name_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace partix

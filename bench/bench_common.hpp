#pragma once
// Shared by the benchmark programs: sizes (tiny when PARTIX_BENCH_TINY is
// set, which CI uses to keep every program working), thread sweeps, and
// scene set-up shared with the tests.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string_view>
#include <vector>

#include "partix/system/profile.hpp"

namespace partix::bench {

inline bool tiny() { return std::getenv("PARTIX_BENCH_TINY") != nullptr; }

// The full sizes, or one small size in tiny mode.
inline std::vector<long> sizes(std::vector<long> full) { return tiny() ? std::vector<long>{1000} : full; }

inline std::vector<long> thread_counts() { return {1, 2}; }

inline void rate(benchmark::State& st, const char* name, double per_iteration) {
  st.counters[name] =
      benchmark::Counter(per_iteration * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}

// Seconds a phase or kernel took between two copies of a system's profile.
inline double seconds_since(const Profile& now, const Profile& before, std::string_view name) {
  const Profile::Entry* a = now.find(name);
  const Profile::Entry* b = before.find(name);
  return (a ? a->total_s : 0.0) - (b ? b->total_s : 0.0);
}

}  // namespace partix::bench

#pragma once
// A one-line progress bar on a terminal; plain periodic lines otherwise.
#include <chrono>
#include <cstdint>
#include <cstdio>

namespace partix::cli {

class Progress {
 public:
  Progress(std::int64_t total_steps, bool quiet);
  void update(std::int64_t step, double time, std::size_t n);
  void finish(std::int64_t step, double time, std::size_t n);
  /// A run to a time rather than a step count: the bar and ETA follow time.
  void set_time_goal(double t_start, double t_end);

 private:
  void draw(std::int64_t step, double time, std::size_t n, bool final);
  std::int64_t total_;
  bool quiet_;
  bool tty_;
  std::int64_t next_plain_ = 0;
  double t_start_ = 0.0, t_end_ = 0.0;  ///< t_end_ > t_start_: a run to a time
  double next_plain_frac_ = 0.1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace partix::cli

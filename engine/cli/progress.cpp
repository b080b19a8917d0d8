#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <string>

namespace partix::cli {

Progress::Progress(std::int64_t total_steps, bool quiet)
    : total_(total_steps), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  next_plain_ = total_ / 10;
}

void Progress::set_time_goal(double t_start, double t_end) {
  t_start_ = t_start;
  t_end_ = t_end;
}

void Progress::update(std::int64_t step, double time, std::size_t n) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    // Ten redraws a second are plenty and cost nothing against a step.
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(step, time, n, false);
  } else if (t_end_ > t_start_) {
    if ((time - t_start_) / (t_end_ - t_start_) >= next_plain_frac_ && time < t_end_) {
      next_plain_frac_ += 0.1;
      draw(step, time, n, false);
    }
  } else if (step >= next_plain_ && step < total_) {
    next_plain_ += std::max<std::int64_t>(1, total_ / 10);
    draw(step, time, n, false);
  }
}

void Progress::finish(std::int64_t step, double time, std::size_t n) {
  if (!quiet_) draw(step, time, n, true);
}

void Progress::draw(std::int64_t step, double time, std::size_t n, bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(step) / elapsed : 0.0;
  const bool by_time = t_end_ > t_start_;
  const double frac = by_time      ? std::clamp((time - t_start_) / (t_end_ - t_start_), 0.0, 1.0)
                      : total_ > 0 ? static_cast<double>(step) / static_cast<double>(total_)
                                   : 1.0;
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  char where[96];
  if (by_time)
    std::snprintf(where, sizeof where, "step %lld  t=%.6g/%.6g", static_cast<long long>(step), time, t_end_);
  else
    std::snprintf(where, sizeof where, "step %lld/%lld  t=%.6g", static_cast<long long>(step),
                  static_cast<long long>(total_), time);
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    // \033[K clears what a longer earlier line left behind.
    std::fprintf(stderr, "\r\033[K[%s] %s  n=%zu  %.1f steps/s  ETA %.0fs", bar.c_str(), where, n, rate, eta);
    if (final) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "%s (%3.0f%%)  n=%zu  %.1f steps/s  ETA %.0fs\n", where, 100.0 * frac, n, rate, eta);
  }
  std::fflush(stderr);
}

}  // namespace partix::cli

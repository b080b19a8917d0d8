#include "progress.hpp"

#include <unistd.h>

#include <string>

namespace partix::cli {

Progress::Progress(std::int64_t total_steps, bool quiet)
    : total_(total_steps), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  next_plain_ = total_ / 10;
}

void Progress::update(std::int64_t step, double time, std::size_t n) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    // Ten redraws a second are plenty and cost nothing against a step.
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(step, time, n, false);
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
  const double eta = rate > 0 ? static_cast<double>(total_ - step) / rate : 0.0;
  const double frac = total_ > 0 ? static_cast<double>(step) / static_cast<double>(total_) : 1.0;
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    // \033[K clears what a longer earlier line left behind.
    std::fprintf(stderr, "\r\033[K[%s] step %lld/%lld  t=%.6g  n=%zu  %.1f steps/s  ETA %.0fs", bar.c_str(),
                 static_cast<long long>(step), static_cast<long long>(total_), time, n, rate, eta);
    if (final) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "step %lld/%lld (%3.0f%%)  t=%.6g  n=%zu  %.1f steps/s  ETA %.0fs\n",
                 static_cast<long long>(step), static_cast<long long>(total_), 100.0 * frac, time, n, rate, eta);
  }
  std::fflush(stderr);
}

}  // namespace partix::cli

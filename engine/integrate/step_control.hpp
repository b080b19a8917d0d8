#pragma once
// What every adaptive method shares: the scaled error norm and the step
// size controller.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "partix/core/error.hpp"
#include "partix/integrate/options.hpp"
#include "vector_ops.hpp"

namespace partix::detail {

// max_i |e_i| / (atol + rtol * max(|y0_i|, |y1_i|)) over one state block.
// The maximum rather than Hairer's RMS: in an N-particle state the RMS
// dilutes one particle's close encounter among N quiet ones, and it would
// also count the zero padding slots. Order-independent, so deterministic.
inline double scaled_error(const double* err, const double* y0, const double* y1, std::size_t len, double atol,
                           double rtol) {
  auto block_max = [&](std::size_t b, std::size_t e) {
    double m = 0.0;
    for (std::size_t i = b; i < e; ++i) {
      const double sc = atol + rtol * std::max(std::abs(y0[i]), std::abs(y1[i]));
      // A zero error is no error even where the scale is 0 (atol = 0 on a
      // component that is exactly 0, as z in a plane problem), and a NaN
      // error must reject the step, hence the negated comparison.
      const double r = err[i] == 0.0 ? 0.0 : std::abs(err[i]) / sc;
      m = !(r <= m) ? r : m;
    }
    return m;
  };
  // Small states (every step of a few-body problem): no tasks, no heap.
  if (len <= kReduceBlock) return block_max(0, len);
  const std::size_t chunks = (len + kReduceBlock - 1) / kReduceBlock;
  std::vector<double> part(chunks, 0.0);
  parallel_for(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) part[c] = block_max(c * kReduceBlock, std::min(len, (c + 1) * kReduceBlock));
  });
  double m = 0.0;
  for (double p : part) m = !(p <= m) ? p : m;
  return m;
}

// The largest |y_i| of a state block (0 for an empty one).
inline double max_abs(const double* y, std::size_t len) {
  double m = 0.0;
  for (std::size_t i = 0; i < len; ++i) m = std::max(m, std::abs(y[i]));
  return m;
}

// The absolute tolerances of positions and velocities. A scene's own atol
// is used as given for both. Without one they scale with the scene, fixed
// at the first step: atol_x = rtol X and atol_v = rtol V, with X the
// largest |x| and V the largest |v| component then. A tolerance in the
// state's units cannot be right for both a cloth in metres and a planet in
// AU and AU/day (a fixed 1e-9 on velocities of 0.017 AU/day is a relative
// 6e-8, and it swamps rtol = 1e-11); these make the norm invariant under a
// change of units, so a scene gets the same accuracy in any. Fallbacks for
// degenerate starts: V = sqrt(X max|a|) (what a fall across the scene
// reaches) when nothing moves, X = V h when everything sits at the origin.
// Kept in the integrator's state, so a resumed or rolled-back run uses the
// same ones.
class Tolerances {
 public:
  explicit Tolerances(const AdaptiveDesc& d) : rtol_(d.rtol) {
    if (d.atol) ax_ = av_ = *d.atol;
  }
  void fix(const double* x, const double* v, const double* a, std::size_t len, double h) {
    if (ax_ >= 0.0) return;
    double X = max_abs(x, len), V = max_abs(v, len);
    const double A = max_abs(a, len);
    if (V == 0.0) V = std::sqrt(X * A);
    if (X == 0.0) X = V * h;
    ax_ = rtol_ * X;
    av_ = rtol_ * V;
  }
  double x() const { return ax_; }
  double v() const { return av_; }
  void save(std::vector<double>& out) const {
    out.push_back(ax_);
    out.push_back(av_);
  }
  // Reads (atol_x, atol_v) where the bytes have them (a state from before
  // the scaled default has not: the next step fixes them afresh).
  std::span<const double> load(std::span<const double> in) {
    if (in.size() < 2) return in;
    ax_ = in[0];
    av_ = in[1];
    return in.subspan(2);
  }

 private:
  double rtol_;
  double ax_ = -1.0, av_ = -1.0;  // < 0: not fixed yet
};

// PI step-size controller (Gustafsson; Hairer & Wanner II, IV.2):
//   factor = safety * err^-alpha * err_prev^beta,
// alpha = 1/k - 0.75 beta, beta = 0.2/k (0.04 for Dormand-Prince, Hairer's
// choice), k = the order of the local error estimate. The integral
// controller is beta = 0. The factor is clamped to [factor_min,
// factor_max], and a step that follows a rejection may not grow.
class Controller {
 public:
  Controller(const AdaptiveDesc& d, int k)
      : d_(d),
        tol_(d),
        beta_(d.controller == StepController::PI ? 0.2 / k : 0.0),
        alpha_(1.0 / k - 0.75 * beta_),
        k_(k) {}

  // Factor for the next step after an accepted step of scaled error err <= 1.
  double accepted(double err) {
    // One exp/log pair instead of two pow calls: this runs every step.
    double f = err == 0.0 ? d_.factor_max : d_.safety * std::exp(beta_ * std::log(err_prev_) - alpha_ * std::log(err));
    f = std::clamp(f, d_.factor_min, d_.factor_max);
    if (after_reject_) f = std::min(f, 1.0);
    // Hairer's floor: one exceptionally exact step must not license a huge
    // jump through the beta term next time.
    err_prev_ = std::max(err, 1e-4);
    after_reject_ = false;
    return f;
  }
  // Factor for the retry after a rejected step (err > 1, or NaN).
  double rejected(double err) {
    after_reject_ = true;
    if (!(err < 1e300)) return d_.factor_min;  // NaN / overflow: shrink hard
    return std::clamp(d_.safety * std::pow(err, -1.0 / k_), d_.factor_min, 1.0);
  }
  // History between steps: (err_prev, after_reject, atol_x, atol_v).
  void save(std::vector<double>& out) const {
    out.push_back(err_prev_);
    out.push_back(after_reject_ ? 1.0 : 0.0);
    tol_.save(out);
  }
  std::span<const double> load(std::span<const double> in) {
    err_prev_ = in[0];
    after_reject_ = in[1] != 0.0;
    return tol_.load(in.subspan(2));
  }
  Tolerances& tolerances() { return tol_; }
  // The scaled error of a step: the larger of the position and velocity
  // norms, each against its own absolute tolerance.
  double error(const double* ex, const double* x0, const double* x1, const double* ev, const double* v0,
               const double* v1, std::size_t len) const {
    return std::max(scaled_error(ex, x0, x1, len, tol_.x(), d_.rtol), scaled_error(ev, v0, v1, len, tol_.v(), d_.rtol));
  }
  // Clamps a proposed step to dt_max.
  double limit(double h) const { return d_.dt_max > 0.0 ? std::min(h, d_.dt_max) : h; }

 private:
  AdaptiveDesc d_;
  Tolerances tol_;
  double beta_;
  double alpha_;
  int k_;
  double err_prev_ = 1e-4;
  bool after_reject_ = false;
};

}  // namespace partix::detail

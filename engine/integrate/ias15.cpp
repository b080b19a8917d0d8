#include "partix/integrate/ias15.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "partix/core/error.hpp"
#include "partix/plugin/keys.hpp"
#include "plugin.hpp"

namespace partix {
namespace {

constexpr int N = 7;

// The Gauss-Radau nodes on [0, 1] after 0: the roots of
// (P_7 + P_8)(2h - 1) / h (Everhart 1985), to 30 digits.
constexpr double kH[N + 1] = {0.0,
                              0.0562625605369221464656521910318,
                              0.180240691736892364987579942780,
                              0.352624717113169637373907769648,
                              0.547153626330555383001448554766,
                              0.734210177215410531523210605558,
                              0.885320946839095768090359771030,
                              0.977520613561287501891174488626};

// C[j][k]: the coefficient of h^(k+1) in the Newton basis function
// h (h - h_1) ... (h - h_j), so that b_k = sum_j C[j][k] g_j. Expanded in
// long double once.
struct Basis {
  double c[N][N]{};
  Basis() {
    for (int j = 0; j < N; ++j) {
      long double p[N + 1] = {0.0L};  // p[m]: coefficient of h^(m+1)
      p[0] = 1.0L;
      for (int i = 1; i <= j; ++i) {
        for (int m = i; m >= 1; --m) p[m] = p[m - 1] - static_cast<long double>(kH[i]) * p[m];
        p[0] = -static_cast<long double>(kH[i]) * p[0];
      }
      for (int k = 0; k <= j; ++k) c[j][k] = static_cast<double>(p[k]);
    }
  }
};
const Basis& basis() {
  static const Basis b;
  return b;
}

double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

}  // namespace

Ias15::Ias15(const IntegratorOptions& o) : desc_(o.ias15), adaptive_(o.adaptive) {
  if (!(desc_.epsilon >= Ias15Desc::kMinEpsilon))
    throw std::invalid_argument("ias15: epsilon " + format_number(desc_.epsilon) + " is below " +
                                format_number(Ias15Desc::kMinEpsilon) +
                                ", where the series' last term is rounding noise and the step would shrink without "
                                "bound");
}

void Ias15::resize(std::size_t len) {
  if (len == len_) return;
  // New particles (or the first step): no series to predict from.
  len_ = len;
  dt_last_done_ = 0.0;
  for (Series* s : {&b_, &e_, &br_, &er_, &g_})
    for (auto& v : *s) v.assign(len, 0.0);
  for (auto* v : {&csx_, &csv_, &a0_, &at_, &xs_, &vs_}) v->assign(len, 0.0);
}

void Ias15::predict(double q) {
  // The series of the next step is that of this one continued past its end
  // and rescaled: a(1 + q u) in powers of u. A step far larger than the
  // last (q > 20) gives no useful prediction.
  if (dt_last_done_ == 0.0 || !(q <= 20.0)) {
    for (int k = 0; k < N; ++k) {
      std::fill(e_[k].begin(), e_[k].end(), 0.0);
      std::fill(b_[k].begin(), b_[k].end(), 0.0);
    }
    return;
  }
  double shift[N][N]{};  // shift[k][j]: weight of br_j in e_k
  for (int k = 0; k < N; ++k)
    for (int j = k; j < N; ++j) shift[k][j] = binomial(j + 1, k + 1) * std::pow(q, k + 1);
  for (std::size_t i = 0; i < len_; ++i) {
    double e[N];
    for (int k = 0; k < N; ++k) {
      double s = 0.0;
      for (int j = N - 1; j >= k; --j) s += shift[k][j] * br_[j][i];
      e[k] = s;
    }
    // The correction the last step's iteration made to its prediction is
    // carried on: b = e + (br - er).
    for (int k = 0; k < N; ++k) {
      b_[k][i] = e[k] + (br_[k][i] - er_[k][i]);
      e_[k][i] = e[k];
    }
  }
}

StepResult Ias15::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  resize(s.len);
  const Basis& B = basis();
  const std::size_t len = s.len;
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  std::copy(s.a, s.a + len, a0_.begin());
  const double safety = 0.25;
  // With a(h) = a0 + sum_k b_k h^(k+1) over the step (h in [0, 1]):
  // x(h) = x0 + v0 h dt + (h dt)^2 (a0 / 2 + h sum_k b_k h^k / ((k + 2)(k + 3)))
  // and v(h) = v0 + h dt (a0 + h sum_k b_k h^k / (k + 2)); series() is the sum.
  static constexpr double kX[N] = {1.0 / 6, 1.0 / 12, 1.0 / 20, 1.0 / 30, 1.0 / 42, 1.0 / 56, 1.0 / 72};
  static constexpr double kV[N] = {1.0 / 2, 1.0 / 3, 1.0 / 4, 1.0 / 5, 1.0 / 6, 1.0 / 7, 1.0 / 8};
  auto series = [&](std::size_t i, double h, const double* c) {
    double acc = b_[N - 1][i] * c[N - 1];
    for (int k = N - 2; k >= 0; --k) acc = acc * h + b_[k][i] * c[k];
    return acc;
  };
  if (adaptive_.dt_max > 0.0) dt = std::min(dt, adaptive_.dt_max);
  for (int rejections = 0;; ++rejections) {
    // g from the predicted b (back-substitution in the unit-triangular C).
    for (std::size_t i = 0; i < len; ++i)
      for (int j = N - 1; j >= 0; --j) {
        double gj = b_[j][i];
        for (int m = j + 1; m < N; ++m) gj -= B.c[m][j] * g_[m][i];
        g_[j][i] = gj;
      }
    double pc_error = 1e300, pc_error_last = 2e300;
    double max_a = 0.0;
    for (int it = 0; it < 12; ++it) {
      // Converged to rounding, or no longer improving (the iteration can
      // stall one ulp above its fixed point).
      if (pc_error < 1e-16 || (it > 2 && pc_error_last <= pc_error)) break;
      pc_error_last = pc_error;
      double max_db6 = 0.0;
      max_a = 0.0;
      for (int n = 1; n <= N; ++n) {
        const double h = kH[n], hdt = h * dt;
        for (std::size_t i = 0; i < len; ++i) {
          xs_[i] = (a0_[i] / 2.0 + h * series(i, h, kX)) * hdt * hdt + s.v0[i] * hdt - csx_[i] + s.x0[i];
          vs_[i] = (a0_[i] + h * series(i, h, kV)) * hdt - csv_[i] + s.v0[i];
        }
        d.accelerations(xs_.data(), vs_.data(), t + hdt, at_.data());
        ++counters_.evaluations;
        const int j = n - 1;
        for (std::size_t i = 0; i < len; ++i) {
          // Divided differences at the nodes so far: the new g_j.
          double tmp = (at_[i] - a0_[i]) / h;
          for (int m = 0; m < j; ++m) tmp = (tmp - g_[m][i]) / (h - kH[m + 1]);
          const double dg = tmp - g_[j][i];
          g_[j][i] = tmp;
          for (int k = 0; k <= j; ++k) b_[k][i] += B.c[j][k] * dg;
          if (n == N) {
            max_db6 = std::max(max_db6, std::abs(dg));
            max_a = std::max(max_a, std::abs(at_[i]));
          }
        }
      }
      pc_error = max_a > 0.0 ? max_db6 / max_a : 0.0;
      if (!std::isfinite(pc_error)) break;
    }
    // Step control from the last coefficient (the global form of Rein &
    // Spiegel 2015): max|b6| / max|a| ~ (dt / dt_ideal)^7 epsilon.
    double max_b6 = 0.0;
    for (std::size_t i = 0; i < len; ++i) max_b6 = std::max(max_b6, std::abs(b_[6][i]));
    const double err = max_a > 0.0 ? max_b6 / max_a : 0.0;
    double dt_new;
    if (err > 0.0 && std::isfinite(err))
      dt_new = dt * std::pow(desc_.epsilon / err, 1.0 / 7.0);
    else if (err == 0.0)
      dt_new = dt / safety;  // an exactly polynomial motion: grow
    else
      dt_new = dt * 0.1;  // a non-finite series: retry much smaller
    if (std::abs(dt_new / dt) < safety) {
      ++counters_.rejected;
      if (rejections + 1 >= adaptive_.max_rejections || !(dt_new > 0.0) || t + dt_new == t)
        throw SolverError("ias15: step size underflow at t = " + format_number(t) + " (h = " + format_number(dt_new) +
                          " after " + std::to_string(rejections + 1) +
                          " consecutive rejections); the accuracy cannot be met (raise ias15.epsilon or check the "
                          "forces)");
      if (dt_last_done_ != 0.0) predict(dt_new / dt_last_done_);
      dt = dt_new;
      continue;
    }
    dt_new = std::min(dt_new, dt / safety);
    if (adaptive_.dt_max > 0.0) dt_new = std::min(dt_new, adaptive_.dt_max);
    // Accepted: the step's end with compensated sums (Kahan), so that
    // rounding does not accumulate along the run.
    for (std::size_t i = 0; i < len; ++i) {
      const double dx = (a0_[i] / 2.0 + series(i, 1.0, kX)) * dt * dt + s.v0[i] * dt;
      const double yx = dx - csx_[i], tx = s.x0[i] + yx;
      csx_[i] = (tx - s.x0[i]) - yx;
      const double dv = (a0_[i] + series(i, 1.0, kV)) * dt;
      const double yv = dv - csv_[i], tv = s.v0[i] + yv;
      csv_[i] = (tv - s.v0[i]) - yv;
      s.x[i] = tx;
      s.v[i] = tv;
    }
    ++counters_.accepted;
    dt_last_done_ = dt;
    for (int k = 0; k < N; ++k) {
      er_[k] = e_[k];
      br_[k] = b_[k];
    }
    predict(dt_new / dt);
    return {false, dt, dt_new};
  }
}

std::vector<double> Ias15::state() const {
  std::vector<double> out;
  state_into(out);
  return out;
}

void Ias15::state_into(std::vector<double>& out) const {
  out.assign({dt_last_done_, static_cast<double>(len_)});
  for (const Series* s : {&b_, &e_, &br_, &er_})
    for (const auto& v : *s) out.insert(out.end(), v.begin(), v.end());
  out.insert(out.end(), csx_.begin(), csx_.end());
  out.insert(out.end(), csv_.begin(), csv_.end());
}

void Ias15::set_state(std::span<const double> s) {
  if (s.size() < 2) throw std::invalid_argument("ias15: state truncated");
  const auto len = static_cast<std::size_t>(s[1]);
  if (s.size() != 2 + (4 * N + 2) * len) throw std::invalid_argument("ias15: state of another size");
  len_ = 0;
  resize(len);
  dt_last_done_ = s[0];
  std::size_t at = 2;
  for (Series* ser : {&b_, &e_, &br_, &er_})
    for (auto& v : *ser) {
      std::copy(s.begin() + static_cast<std::ptrdiff_t>(at), s.begin() + static_cast<std::ptrdiff_t>(at + len),
                v.begin());
      at += len;
    }
  std::copy(s.begin() + static_cast<std::ptrdiff_t>(at), s.begin() + static_cast<std::ptrdiff_t>(at + len),
            csx_.begin());
  at += len;
  std::copy(s.begin() + static_cast<std::ptrdiff_t>(at), s.begin() + static_cast<std::ptrdiff_t>(at + len),
            csv_.begin());
}

}  // namespace partix

PARTIX_PLUGIN(integrators_ias15) {
  using namespace partix;
  using detail::integrator_plugin;
  registry.integrators.add(integrator_plugin(IntegratorFamily::Adaptive,
                                             [](const IntegratorOptions& o) { return std::make_unique<Ias15>(o); }));
}

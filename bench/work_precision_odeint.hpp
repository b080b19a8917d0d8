#pragma once
// The peer in the work-precision study: Boost.Odeint's runge_kutta4,
// controlled runge_kutta_dopri5 and velocity_verlet on the same Kepler
// problems, timed the same way. Compiled only where the Boost headers are
// (Debian libboost-dev); otherwise odeint_peer says so and does nothing.
#include <cstdio>

#include "work_precision_problems.hpp"

#if __has_include(<boost/numeric/odeint.hpp>)
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <utility>

namespace partix::bench {

namespace odeint_detail {

namespace oi = boost::numeric::odeint;
using State = std::array<double, 4>;  // x, y, vx, vy (the orbit is planar)
using Vec2 = std::array<double, 2>;

struct Counts {
  long long evaluations = 0, accepted = 0;
};

struct Result {
  double pos_error = 0.0, max_de = 0.0;
  Counts counts{};
};

inline double energy(double x, double y, double vx, double vy) {
  return 0.5 * (vx * vx + vy * vy) - 1.0 / std::sqrt(x * x + y * y);
}

// One run of `method` at `param` (h or tol) to T from y0; tracks max |dE/E|
// when asked (the timed runs do not).
inline Result run(const std::string& method, double param, double T, const State& y0, bool track) {
  Result r;
  const double e0 = energy(y0[0], y0[1], y0[2], y0[3]);
  auto note = [&](double x, double y, double vx, double vy) {
    if (track) r.max_de = std::max(r.max_de, std::abs(energy(x, y, vx, vy) / e0 - 1.0));
  };
  auto rhs = [&](const State& s, State& ds, double) {
    ++r.counts.evaluations;
    const double r2 = s[0] * s[0] + s[1] * s[1], inv_r3 = 1.0 / (r2 * std::sqrt(r2));
    ds = {s[2], s[3], -s[0] * inv_r3, -s[1] * inv_r3};
  };
  State s = y0;
  if (method == "odeint-rk4") {
    oi::runge_kutta4<State> st;
    const auto n = std::llround(T / param);
    for (long long k = 0; k < n; ++k) {
      st.do_step(rhs, s, static_cast<double>(k) * param, param);
      note(s[0], s[1], s[2], s[3]);
    }
    r.counts.accepted = n;
  } else if (method == "odeint-dopri5") {
    auto st = oi::make_controlled(param, param, oi::runge_kutta_dopri5<State>());
    r.counts.accepted = -1;  // the observer sees the initial state too
    oi::integrate_adaptive(st, rhs, s, 0.0, T, T / 100, [&](const State& o, double) {
      ++r.counts.accepted;
      note(o[0], o[1], o[2], o[3]);
    });
  } else {
    oi::velocity_verlet<Vec2> st;
    std::pair<Vec2, Vec2> q{{y0[0], y0[1]}, {y0[2], y0[3]}};
    auto acc = [&](const Vec2& x, const Vec2&, Vec2& a, double) {
      ++r.counts.evaluations;
      const double r2 = x[0] * x[0] + x[1] * x[1], inv_r3 = 1.0 / (r2 * std::sqrt(r2));
      a = {-x[0] * inv_r3, -x[1] * inv_r3};
    };
    const auto n = std::llround(T / param);
    for (long long k = 0; k < n; ++k) {
      st.do_step(acc, q, static_cast<double>(k) * param, param);
      note(q.first[0], q.first[1], q.second[0], q.second[1]);
    }
    s = {q.first[0], q.first[1], q.second[0], q.second[1]};
    r.counts.accepted = n;
  }
  r.pos_error = std::hypot(s[0] - y0[0], s[1] - y0[1]);  // back at pericentre
  return r;
}

inline void point(std::FILE* f, const Problem& p, const std::string& method, const char* kind, double param,
                  const State& y0, bool tiny, double min_total) {
  const Result r = run(method, param, p.T, y0, true);
  std::vector<double> times;
  double total = 0.0;
  do {
    const auto t0 = std::chrono::steady_clock::now();
    run(method, param, p.T, y0, false);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    total += times.back();
  } while (!tiny && (total < min_total || times.size() < 3) && times.front() < 1.0);
  std::sort(times.begin(), times.end());
  const double errs[2] = {r.pos_error, r.max_de};
  for (int k = 0; k < 2; ++k)
    std::fprintf(f, "%s,%s,%s,%.17g,%s,%.6e,%.6e,%.6e,%zu,%lld,%lld,-1,odeint\n", p.name.c_str(), method.c_str(), kind,
                 param, p.measures[k].c_str(), errs[k], times.front(), times[times.size() / 2], times.size(),
                 r.counts.evaluations, r.counts.accepted);
}

}  // namespace odeint_detail

inline void odeint_peer(std::FILE* f, const Problem& p, bool tiny, double min_total) {
  using namespace odeint_detail;
  auto sys = build_system(p.scene());
  const ParticleStore& st = sys->store();
  const State y0 = {st.component(Attr::Position, 0)[0], st.component(Attr::Position, 1)[0],
                    st.component(Attr::Velocity, 0)[0], st.component(Attr::Velocity, 1)[0]};
  for (const char* m : {"odeint-rk4", "odeint-verlet"}) {
    double prev = INFINITY;
    for (int k = 0; k <= 20; ++k) {
      const double h = p.T / (100.0 * std::ldexp(1.0, k));
      const Result r = run(m, h, p.T, y0, false);
      point(f, p, m, "dt", h, y0, tiny, min_total);
      if (tiny || r.pos_error < 1e-15 || (r.pos_error < 1e-6 && r.pos_error > 0.7 * prev)) break;
      if (static_cast<double>(r.counts.evaluations) > 2e8) break;  // the partix sweep's time cap, in work
      prev = r.pos_error;
    }
  }
  for (int k = 3; k <= 14; ++k) {
    point(f, p, "odeint-dopri5", "tol", std::pow(10.0, -k), y0, tiny, min_total);
    if (tiny) break;
  }
  std::fflush(f);
}

}  // namespace partix::bench

#else

namespace partix::bench {
inline void odeint_peer(std::FILE*, const Problem&, bool, double) {
  static bool said = false;
  if (!said) std::fprintf(stderr, "Boost.Odeint headers not found: no peer curves (install libboost-dev)\n");
  said = true;
}
}  // namespace partix::bench

#endif

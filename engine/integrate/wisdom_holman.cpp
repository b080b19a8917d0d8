#include "partix/integrate/wisdom_holman.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kepler_drift.hpp"
#include "plugin.hpp"

namespace partix {
namespace {

// The corrector's drift times a_k = k a_1 and kick weights b (Wisdom,
// Holman & Touma 1996, as tabulated for WHFast by Rein & Tamayo 2015), in
// units of the step, by order; b[0] goes with the outermost a.
constexpr double kA1 = 0.41833001326703777398908601289259374469640768464934;
constexpr std::array<double, 1> kB3 = {-0.024900596027799867499350357910273437184309981229127};
constexpr std::array<double, 2> kB5 = {-0.0083001986759332891664501193034244790614366604097090,
                                       0.041500993379666445832250596517122395307183302048545};
constexpr std::array<double, 3> kB7 = {0.0024926811426922105779030593952776964450539008582219,
                                       -0.018270923246702131478062356884535264841652263842597,
                                       0.053964399093127498721765893493510877532452806339655};
constexpr std::array<double, 5> kB11 = {
    0.00020361579647854651301632818774633716473696537436847, -0.0023487215292295354188307328851055489876255097419754,
    0.012309078592019946317544564763237909911330686448336, -0.038121613681288650508647613260247372125243616270670,
    0.072593394748842738674253180742744961827622366521517};
constexpr std::array<double, 8> kB17 = {-0.0000043347415473373580190650223498124944896789841432241,
                                        0.000076436355227935738363241846979413475106795392377415,
                                        -0.00063599983075817658983166881625078545864140848560259,
                                        0.0033132577069380655655490196833451994080066801611459,
                                        -0.012071760822342291062449751726959664253913904872527,
                                        0.032422198864713580293681523029577130832258806467604,
                                        -0.065192863576377893658290760803725762027864651086787,
                                        0.093056103771425958591541059067553547100903397724386};

std::span<const double> corrector_weights(int order) {
  switch (order) {
    case 3:
      return kB3;
    case 5:
      return kB5;
    case 7:
      return kB7;
    case 11:
      return kB11;
    case 17:
      return kB17;
    default:
      return {};
  }
}

using V3 = std::array<double, 3>;

}  // namespace

WisdomHolman::WisdomHolman(const IntegratorOptions& o) : desc_(o.wh) {
  if (!WhDesc::valid_corrector(desc_.corrector))
    throw std::invalid_argument("wh: corrector " + std::to_string(desc_.corrector) +
                                " is not one of 0, 3, 5, 7, 11, 17");
}

void WisdomHolman::set_frame(Derivatives& d, const double* x, std::size_t n, std::size_t stride) {
  kepler_ = d.kepler_part();
  n_ = n;
  stride_ = stride;
  std::vector<double> mass(3 * stride);
  d.masses(mass.data());
  slot_.resize(n);
  std::iota(slot_.begin(), slot_.end(), std::size_t{0});
  if (jacobi() && n > 0) {
    // Jacobi coordinates: the most massive body first, then the others by
    // their distance from it, so each orbit is about the mass inside it.
    const auto central = static_cast<std::size_t>(std::max_element(mass.begin(), mass.begin() + n) - mass.begin());
    if (!(mass[central] > 0.0))
      throw std::invalid_argument("wh: no particle has a positive mass to be the central body");
    auto dist2 = [&](std::size_t i) {
      double r2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double dx = x[c * stride + i] - x[c * stride + central];
        r2 += dx * dx;
      }
      return r2;
    };
    std::stable_sort(slot_.begin(), slot_.end(), [&](std::size_t a, std::size_t b) {
      if (a == central || b == central) return a == central && b != central;
      return dist2(a) < dist2(b);
    });
  }
  m_.resize(n);
  interior_.resize(n);
  double sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    m_[j] = mass[slot_[j]];
    sum += m_[j];
    interior_[j] = sum;
  }
  xs_.assign(3 * stride, 0.0);
  vs_.assign(3 * stride, 0.0);
}

bool WisdomHolman::continues(const PhaseSpace& s, double dt) const {
  if (w_.empty() || dt != dt_ || s.len != 3 * stride_) return false;
  for (std::size_t j = 0; j < n_; ++j)
    for (int c = 0; c < 3; ++c) {
      const std::size_t i = c * stride_ + slot_[j];
      if (s.x0[i] != out_[6 * j + c] || s.v0[i] != out_[6 * j + 3 + c]) return false;
    }
  return true;
}

void WisdomHolman::to_jacobi(const double* x, const double* v, Coords& w) const {
  w.assign(6 * n_, 0.0);
  auto at = [&](const double* p, std::size_t j, int c) { return p[c * stride_ + slot_[j]]; };
  if (!jacobi()) {
    for (std::size_t j = 0; j < n_; ++j)
      for (int c = 0; c < 3; ++c) {
        w[6 * j + c] = at(x, j, c) - kepler_.centre[static_cast<std::size_t>(c)];
        w[6 * j + 3 + c] = at(v, j, c);
      }
    return;
  }
  if (n_ == 0) return;
  // Body j relative to the centre of mass of bodies 0..j-1; body 0's slot
  // holds the centre of mass of all.
  V3 sx{}, sv{};
  for (int c = 0; c < 3; ++c) {
    sx[c] = m_[0] * at(x, 0, c);
    sv[c] = m_[0] * at(v, 0, c);
  }
  for (std::size_t j = 1; j < n_; ++j)
    for (int c = 0; c < 3; ++c) {
      w[6 * j + c] = at(x, j, c) - sx[c] / interior_[j - 1];
      w[6 * j + 3 + c] = at(v, j, c) - sv[c] / interior_[j - 1];
      sx[c] += m_[j] * at(x, j, c);
      sv[c] += m_[j] * at(v, j, c);
    }
  for (int c = 0; c < 3; ++c) {
    w[c] = sx[c] / interior_[n_ - 1];
    w[3 + c] = sv[c] / interior_[n_ - 1];
  }
}

void WisdomHolman::from_jacobi(const Coords& w, double* x, double* v) const {
  auto put = [&](double* p, std::size_t j, int c, double value) { p[c * stride_ + slot_[j]] = value; };
  if (!jacobi()) {
    for (std::size_t j = 0; j < n_; ++j)
      for (int c = 0; c < 3; ++c) {
        put(x, j, c, w[6 * j + c] + kepler_.centre[static_cast<std::size_t>(c)]);
        put(v, j, c, w[6 * j + 3 + c]);
      }
    return;
  }
  if (n_ == 0) return;
  V3 rx{w[0], w[1], w[2]}, rv{w[3], w[4], w[5]};  // centre of mass of bodies 0..j
  for (std::size_t j = n_ - 1; j >= 1; --j) {
    const double share = m_[j] / interior_[j];
    for (int c = 0; c < 3; ++c) {
      rx[c] -= share * w[6 * j + c];
      rv[c] -= share * w[6 * j + 3 + c];
      put(x, j, c, w[6 * j + c] + rx[c]);
      put(v, j, c, w[6 * j + 3 + c] + rv[c]);
    }
  }
  for (int c = 0; c < 3; ++c) {
    put(x, 0, c, rx[c]);
    put(v, 0, c, rv[c]);
  }
}

void WisdomHolman::drift(Coords& w, double h) const {
  const bool fixed = !jacobi();
  for (std::size_t j = 0; j < n_; ++j) {
    V3 r{w[6 * j], w[6 * j + 1], w[6 * j + 2]}, v{w[6 * j + 3], w[6 * j + 4], w[6 * j + 5]};
    // Body 0 of Jacobi coordinates is the centre of mass: a straight line.
    const double mu = fixed ? kepler_.fixed_gm : (j == 0 ? 0.0 : kepler_.G * interior_[j]);
    detail::kepler_drift(mu, h, r, v);
    for (int c = 0; c < 3; ++c) {
      w[6 * j + c] = r[c];
      w[6 * j + 3 + c] = v[c];
    }
  }
}

void WisdomHolman::kick(Coords& w, double h, double t, Derivatives& d, double* a) {
  from_jacobi(w, xs_.data(), vs_.data());
  d.accelerations(xs_.data(), vs_.data(), t, a);
  auto acc = [&](std::size_t j, int c) { return a[c * stride_ + slot_[j]]; };
  // The kick is the force less its Kepler part, which the drift has taken:
  // a' + mu r' / |r'|^3 in the drift's coordinates.
  auto kepler_back = [&](std::size_t j, double mu, const V3& aj) {
    const double* r = &w[6 * j];
    const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const double k = r2 > 0.0 ? mu / (r2 * std::sqrt(r2)) : 0.0;
    for (int c = 0; c < 3; ++c) w[6 * j + 3 + c] += h * (aj[c] + k * r[c]);
  };
  if (!jacobi()) {
    for (std::size_t j = 0; j < n_; ++j) kepler_back(j, kepler_.fixed_gm, {acc(j, 0), acc(j, 1), acc(j, 2)});
    return;
  }
  if (n_ == 0) return;
  // Accelerations go to Jacobi coordinates as positions do.
  V3 sa{};
  for (int c = 0; c < 3; ++c) sa[c] = m_[0] * acc(0, c);
  for (std::size_t j = 1; j < n_; ++j) {
    V3 aj{};
    for (int c = 0; c < 3; ++c) aj[c] = acc(j, c) - sa[c] / interior_[j - 1];
    kepler_back(j, kepler_.G * interior_[j], aj);
    for (int c = 0; c < 3; ++c) sa[c] += m_[j] * acc(j, c);
  }
  // The centre of mass feels only what is external (nothing, under gravity).
  for (int c = 0; c < 3; ++c) w[3 + c] += h * sa[c] / interior_[n_ - 1];
}

void WisdomHolman::corrector_z(Coords& w, double a, double b, double t, Derivatives& d, double* a_buf) {
  drift(w, a);
  kick(w, -b, t, d, a_buf);
  drift(w, -2.0 * a);
  kick(w, b, t, d, a_buf);
  drift(w, a);
}

void WisdomHolman::corrector(Coords& w, double dt, double inverse, double t, Derivatives& d, double* a) {
  const std::span<const double> b = corrector_weights(desc_.corrector);
  const auto k = b.size();
  if (k == 0) return;
  if (k == 1) {
    // The third-order corrector's two stages run the other way round.
    corrector_z(w, kA1 * dt, -inverse * b[0] * dt, t, d, a);
    corrector_z(w, -kA1 * dt, inverse * b[0] * dt, t, d, a);
    return;
  }
  for (std::size_t j = k; j >= 1; --j)
    corrector_z(w, -static_cast<double>(j) * kA1 * dt, -inverse * b[k - j] * dt, t, d, a);
  for (std::size_t j = 1; j <= k; ++j)
    corrector_z(w, static_cast<double>(j) * kA1 * dt, inverse * b[k - j] * dt, t, d, a);
}

StepResult WisdomHolman::step(PhaseSpace& s, bool /*a_valid*/, Derivatives& d, double t, double dt) {
  const std::size_t stride = s.len / 3;
  const std::size_t n = d.particles() ? d.particles() : stride;
  if (n != n_ || !continues(s, dt)) {
    // A new start (first step, particles changed, a new step size, or a
    // state someone else moved): the map's variables from the inertial
    // state, corrected for this step size.
    set_frame(d, s.x0, n, stride);
    to_jacobi(s.x0, s.v0, w_);
    corrector(w_, dt, 1.0, t, d, s.a);
    dt_ = dt;
  }
  drift(w_, 0.5 * dt);
  kick(w_, dt, t + 0.5 * dt, d, s.a);
  drift(w_, 0.5 * dt);
  if (s.x != s.x0)
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = n; i < stride; ++i) {
        s.x[c * stride + i] = s.x0[c * stride + i];
        s.v[c * stride + i] = s.v0[c * stride + i];
      }
  if (desc_.corrector) {
    sync_ = w_;  // into kept storage: no allocation a step
    corrector(sync_, dt, -1.0, t + dt, d, s.a);
    from_jacobi(sync_, s.x, s.v);
  } else {
    from_jacobi(w_, s.x, s.v);
  }
  out_.resize(6 * n_);
  for (std::size_t j = 0; j < n_; ++j)
    for (int c = 0; c < 3; ++c) {
      out_[6 * j + c] = s.x[c * stride + slot_[j]];
      out_[6 * j + 3 + c] = s.v[c * stride + slot_[j]];
    }
  // s.a holds the accelerations of a kick's positions, not of the result.
  return {false, dt, dt};
}

std::vector<double> WisdomHolman::state() const {
  std::vector<double> out;
  state_into(out);
  return out;
}

void WisdomHolman::state_into(std::vector<double>& out) const {
  out.clear();
  if (w_.empty()) return;
  out.assign({static_cast<double>(n_), static_cast<double>(stride_), dt_, kepler_.G, kepler_.fixed_gm,
              kepler_.centre[0], kepler_.centre[1], kepler_.centre[2]});
  for (std::size_t j = 0; j < n_; ++j) out.push_back(static_cast<double>(slot_[j]));
  out.insert(out.end(), m_.begin(), m_.end());
  out.insert(out.end(), interior_.begin(), interior_.end());
  out.insert(out.end(), w_.begin(), w_.end());
  out.insert(out.end(), out_.begin(), out_.end());
}

void WisdomHolman::set_state(std::span<const double> s) {
  w_.clear();
  n_ = 0;
  if (s.empty()) return;
  if (s.size() < 8) throw std::invalid_argument("wh: state truncated");
  const auto n = static_cast<std::size_t>(s[0]);
  if (s.size() != 8 + 15 * n) throw std::invalid_argument("wh: state of another size");
  stride_ = static_cast<std::size_t>(s[1]);
  dt_ = s[2];
  kepler_ = {.G = s[3], .fixed_gm = s[4], .centre = {s[5], s[6], s[7]}};
  auto take = [&, at = std::size_t{8}](std::size_t count) mutable {
    std::vector<double> v(s.begin() + static_cast<std::ptrdiff_t>(at),
                          s.begin() + static_cast<std::ptrdiff_t>(at + count));
    at += count;
    return v;
  };
  const std::vector<double> slots = take(n);
  slot_.assign(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    slot_[j] = static_cast<std::size_t>(slots[j]);
    if (slot_[j] >= stride_) throw std::invalid_argument("wh: state names a slot past the block");
  }
  m_ = take(n);
  interior_ = take(n);
  w_ = take(6 * n);
  out_ = take(6 * n);
  n_ = n;
  xs_.assign(3 * stride_, 0.0);
  vs_.assign(3 * stride_, 0.0);
}

}  // namespace partix

PARTIX_PLUGIN(integrators_wisdom_holman) {
  using namespace partix;
  registry.integrators.add(detail::integrator_plugin(
      IntegratorFamily::Fixed, [](const IntegratorOptions& o) { return std::make_unique<WisdomHolman>(o); }));
}

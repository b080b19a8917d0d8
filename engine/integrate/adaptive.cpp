#include "partix/integrate/adaptive.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "partix/plugin/keys.hpp"
#include "plugin.hpp"
#include "step_control.hpp"
#include "vector_ops.hpp"

namespace partix {
using detail::at;
using detail::for_segments;
using detail::new_state_pass;
using detail::seg;

namespace detail {

// An explicit embedded pair whose last stage is evaluated at the new
// solution (first same as last), so an accepted step leaves the next
// step's first stage in the store's acceleration block.
struct Tableau {
  const char* name;
  const char* doc;
  int stages;
  int order;      // of the propagated solution
  int est_order;  // k: the local error estimate is O(h^k)
  double c[7];
  double a[7][7];
  double e[7];  // b - b_hat: weights of the error estimate
};

// Dormand & Prince (1980), the pair of MATLAB's ode45 and Hairer's DOPRI5:
// 7 stages, 6 evaluations per step thanks to FSAL; 5th-order solution.
constexpr Tableau kDormandPrince{
    "dopri5",
    "Dormand-Prince 5(4) embedded pair with FSAL and a PI step controller; 6 evaluations per step",
    7,
    5,
    5,
    {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0},
    {{},
     {1.0 / 5},
     {3.0 / 40, 9.0 / 40},
     {44.0 / 45, -56.0 / 15, 32.0 / 9},
     {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
     {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
     {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}},
    {71.0 / 57600, 0.0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40}};

// Bogacki & Shampine (1989), the pair of MATLAB's ode23: 4 stages, 3
// evaluations per step with FSAL; 3rd-order solution.
constexpr Tableau kBogackiShampine{
    "bs32",
    "Bogacki-Shampine 3(2) embedded pair with FSAL and a PI step controller; 3 evaluations per step",
    4,
    3,
    3,
    {0.0, 1.0 / 2, 3.0 / 4, 1.0},
    {{}, {1.0 / 2}, {0.0, 3.0 / 4}, {2.0 / 9, 1.0 / 3, 4.0 / 9}},
    {-5.0 / 72, 1.0 / 12, 1.0 / 9, -1.0 / 8}};

}  // namespace detail

namespace {

// Stops a run whose step size collapsed instead of looping for ever.
[[noreturn]] void step_underflow(std::string_view method, double t, double h, int rejections) {
  throw SolverError(std::string(method) + ": step size underflow at t = " + format_number(t) +
                    " (h = " + format_number(h) + " after " + std::to_string(rejections) +
                    " consecutive rejections); the tolerance cannot be met (loosen rtol/atol or check the forces)");
}

}  // namespace

EmbeddedRk::EmbeddedRk(const detail::Tableau& tab, const AdaptiveDesc& d)
    : tab_(tab), desc_(d), ctl_(std::make_unique<detail::Controller>(d, tab.est_order)) {}
EmbeddedRk::~EmbeddedRk() = default;

std::unique_ptr<EmbeddedRk> EmbeddedRk::dormand_prince(const AdaptiveDesc& d) {
  return std::unique_ptr<EmbeddedRk>(new EmbeddedRk(detail::kDormandPrince, d));
}
std::unique_ptr<EmbeddedRk> EmbeddedRk::bogacki_shampine(const AdaptiveDesc& d) {
  return std::unique_ptr<EmbeddedRk>(new EmbeddedRk(detail::kBogackiShampine, d));
}

std::string_view EmbeddedRk::name() const { return tab_.name; }
std::string_view EmbeddedRk::doc() const { return tab_.doc; }
int EmbeddedRk::order() const { return tab_.order; }

std::vector<double> EmbeddedRk::state() const {
  std::vector<double> s;
  state_into(s);
  return s;
}

void EmbeddedRk::state_into(std::vector<double>& out) const {
  out.clear();
  ctl_->save(out);
}

void EmbeddedRk::set_state(std::span<const double> s) { ctl_->load(s); }

std::vector<double> StepDoubling::state() const {
  std::vector<double> s;
  ctl_->save(s);
  const std::vector<double> b = base_->state();
  s.insert(s.end(), b.begin(), b.end());
  return s;
}

void StepDoubling::set_state(std::span<const double> s) { base_->set_state(ctl_->load(s)); }

double EmbeddedRk::attempt(const PhaseSpace& s, Derivatives& d, double t, double h) {
  // Workspace: stage velocities V_k and accelerations A_k for k >= 1 (stage
  // 0 is the state itself), the stage position X (its last value is the new
  // position) and the two halves of the error vector.
  const int S = tab_.stages;
  const int nbuf = 2 * (S - 1) + 3;
  const double* V[7];
  const double* A[7];
  V[0] = s.v0;
  A[0] = s.a;
  double* X = ws_.get(0, s.len, nbuf);
  double* ex = ws_.get(1, s.len, nbuf);
  double* ev = ws_.get(2, s.len, nbuf);
  for (int k = 1; k < S; ++k) {
    double* vk = ws_.get(1 + 2 * k, s.len, nbuf);
    double* ak = ws_.get(2 + 2 * k, s.len, nbuf);
    const double* row = tab_.a[k];
    double c[7];
    const double *vs[7], *as[7];
    int terms = 0;
    for (int j = 0; j < k; ++j)
      if (row[j] != 0.0) c[terms] = h * row[j], vs[terms] = V[j], as[terms] = A[j], ++terms;
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
      detail::combine(X, s.x0, vs, c, terms, b, static_cast<std::size_t>(m));
      detail::combine(vk, s.v0, as, c, terms, b, static_cast<std::size_t>(m));
    });
    d.accelerations(X, vk, t + tab_.c[k] * h, ak);
    V[k] = vk;
    A[k] = ak;
  }
  double c[7];
  const double *vs[7], *as[7];
  int terms = 0;
  for (int j = 0; j < S; ++j)
    if (tab_.e[j] != 0.0) c[terms] = h * tab_.e[j], vs[terms] = V[j], as[terms] = A[j], ++terms;
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    detail::combine(ex, nullptr, vs, c, terms, b, static_cast<std::size_t>(m));
    detail::combine(ev, nullptr, as, c, terms, b, static_cast<std::size_t>(m));
  });
  return ctl_->error(ex, s.x0, X, ev, s.v0, V[S - 1], s.len);
}

StepResult EmbeddedRk::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const int S = tab_.stages;
  const int nbuf = 2 * (S - 1) + 3;
  double h = ctl_->limit(dt);
  ctl_->tolerances().fix(s.x0, s.v0, s.a, s.len, h);
  for (int rejections = 0;; ++rejections) {
    const double err = attempt(s, d, t, h);
    if (err <= 1.0) {
      const double* x1 = ws_.get(0, s.len, nbuf);
      const double* v1 = ws_.get(1 + 2 * (S - 1), s.len, nbuf);
      const double* a1 = ws_.get(2 + 2 * (S - 1), s.len, nbuf);
      new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
        put(s.x + i, at(x1, i));
        put(s.v + i, at(v1, i));
        put(s.a + i, at(a1, i));  // FSAL: the last stage is a(x1, v1)
      });
      ++counters_.accepted;
      return {true, h, ctl_->limit(h * ctl_->accepted(err))};
    }
    ++counters_.rejected;
    if (rejections + 1 >= desc_.max_rejections) step_underflow(tab_.name, t, h, rejections + 1);
    h *= ctl_->rejected(err);
    if (!(h > 0.0) || t + h == t) step_underflow(tab_.name, t, h, rejections + 1);
  }
}

StepDoubling::StepDoubling(const IntegratorOptions& o) : desc_(o.adaptive), base_(make_integrator(o.adaptive.base, o)) {
  const AdaptiveDesc& d = desc_;
  if (!base_ || d.base == "doubling" || d.base == "dopri5" || d.base == "bs32" || d.base == "block-leapfrog")
    throw std::invalid_argument("step doubling: base '" + d.base + "' is not a fixed-step integrator");
  // The two-half-step solution's local error is O(h^(p+1)).
  ctl_ = std::make_unique<detail::Controller>(d, base_->order() + 1);
}
StepDoubling::~StepDoubling() = default;

int StepDoubling::order() const { return base_->order() + (desc_.richardson ? 1 : 0); }

StepCounters StepDoubling::counters() const {
  StepCounters c = base_->counters();
  c.accepted = counters_.accepted;
  c.rejected = counters_.rejected;
  return c;
}

StepResult StepDoubling::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  // Saved state (x0, v0, a0), the big step (xb, vb, ab), the error (ex, ev).
  double* buf[8];
  for (int k = 0; k < 8; ++k) buf[k] = ws_.get(k, s.len, 8);
  double *x0 = buf[0], *v0 = buf[1], *a0 = buf[2], *xb = buf[3], *vb = buf[4], *ab = buf[5];
  double *ex = buf[6], *ev = buf[7];
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  // Copies of the start: s.x may alias s.x0, and every attempt starts here.
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    seg(x0, b, m) = seg(s.x0, b, m);
    seg(v0, b, m) = seg(s.v0, b, m);
    seg(a0, b, m) = seg(s.a, b, m);
  });
  // y2 - y1 = (2^p - 1) C h^(p+1) + ...: the estimate of the error left in
  // the two-half-step solution y2 (Richardson).
  const double scale = 1.0 / (std::ldexp(1.0, base_->order()) - 1.0);
  double h = ctl_->limit(dt);
  ctl_->tolerances().fix(x0, v0, a0, s.len, h);
  for (int rejections = 0;; ++rejections) {
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
      seg(xb, b, m) = seg(x0, b, m);
      seg(vb, b, m) = seg(v0, b, m);
      seg(ab, b, m) = seg(a0, b, m);
    });
    PhaseSpace big{xb, vb, xb, vb, ab, s.len};
    base_->step(big, true, d, t, h);
    PhaseSpace first{x0, v0, s.x, s.v, s.a, s.len};
    const StepResult r1 = base_->step(first, true, d, t, 0.5 * h);
    PhaseSpace second = s.in_place();
    const StepResult r2 = base_->step(second, r1.a_valid, d, t + 0.5 * h, 0.5 * h);
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
      seg(ex, b, m) = scale * (seg(s.x, b, m) - seg(xb, b, m));
      seg(ev, b, m) = scale * (seg(s.v, b, m) - seg(vb, b, m));
    });
    const double err = ctl_->error(ex, x0, s.x, ev, v0, s.v, s.len);
    if (err <= 1.0) {
      ++counters_.accepted;
      bool valid = r2.a_valid;
      if (desc_.richardson) {
        for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
          seg(s.x, b, m) += seg(ex, b, m);
          seg(s.v, b, m) += seg(ev, b, m);
        });
        valid = false;
      }
      return {valid, h, ctl_->limit(h * ctl_->accepted(err))};
    }
    ++counters_.rejected;
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) { seg(s.a, b, m) = seg(a0, b, m); });
    if (rejections + 1 >= desc_.max_rejections) step_underflow("doubling", t, h, rejections + 1);
    h *= ctl_->rejected(err);
    if (!(h > 0.0) || t + h == t) step_underflow("doubling", t, h, rejections + 1);
  }
}

}  // namespace partix

PARTIX_PLUGIN(integrators_adaptive) {
  using namespace partix;
  using detail::integrator_plugin;
  registry.integrators.add(integrator_plugin(
      IntegratorFamily::Adaptive, [](const IntegratorOptions& o) { return EmbeddedRk::dormand_prince(o.adaptive); }));
  registry.integrators.add(integrator_plugin(
      IntegratorFamily::Adaptive, [](const IntegratorOptions& o) { return EmbeddedRk::bogacki_shampine(o.adaptive); }));
  // Not sampled: its default base is itself looked up in the registry.
  registry.integrators.add(
      {.doc = {.name = "doubling",
               .summary = "step doubling: one step of h against two of h/2 of the base method (adaptive.base), "
                          "error (y2 - y1)/(2^p - 1)"},
       .family = IntegratorFamily::Adaptive,
       .order = 0,  // the base's (+1 with Richardson)
       .make = [](const IntegratorOptions& o) -> std::unique_ptr<Integrator> {
         return std::make_unique<StepDoubling>(o);
       }});
}

#include "partix/integrate/splitting.hpp"

#include <stdexcept>
#include <utility>

#include "plugin.hpp"
#include "vector_ops.hpp"

namespace partix {
using detail::for_segments;
using detail::seg;

namespace {
// Both halves of a palindrome from its first half and middle.
std::vector<double> mirrored(std::vector<double> half, double middle) {
  std::vector<double> out = half;
  out.push_back(middle);
  out.insert(out.end(), half.rbegin(), half.rend());
  return out;
}
double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

SplittingScheme mclachlan_sb3a() {
  // exp(a1 hA) exp(b1 hB) exp(a2 hA) exp(b2 hB) exp(a3 hA) exp(b3 hB) exp(a3 hA) ...
  // with A the drift and B the kick; a1, a2, b1, b2 McLachlan's (1995).
  const double a1 = 0.40518861839525227722, a2 = -0.28714404081652408900, a3 = 0.5 - (a1 + a2);
  const double b1 = -3.0 / 73.0, b2 = 17.0 / 59.0, b3 = 1.0 - 2.0 * (b1 + b2);
  return {.name = "sb3a",
          .doc =
              "McLachlan's SB3A symmetric splitting (order 4, symplectic, 5 evaluations per step; odeint's "
              "symplectic_rkn_sb3a_mclachlan)",
          .order = 4,
          .kick_first = false,
          .drifts = {a1, a2, a3, a3, a2, a1},
          .kicks = mirrored({b1, b2}, b3)};
}

SplittingScheme blanes_moan6() {
  // Blanes & Moan (2002), Table 3, SRKN_11^b: the kicks b1..b6 (b6 to make
  // the half sum 1/2) and drifts a1..a6 (a6 to make the sum 1).
  const std::vector<double> b{0.0414649985182624, 0.198128671918067, -0.0400061921041533, 0.0752539843015807,
                              -0.0115113874206879};
  const std::vector<double> a{0.123229775946271, 0.290553797799558, -0.127049212625417, -0.246331761062075,
                              0.357208872795928};
  const double b6 = 0.5 - sum(b), a6 = 1.0 - 2.0 * sum(a);
  std::vector<double> kicks = b;
  kicks.push_back(b6);
  kicks.push_back(b6);
  kicks.insert(kicks.end(), b.rbegin(), b.rend());
  return {.name = "blanes-moan6",
          .doc = "Blanes & Moan's 6th-order symmetric splitting SRKN_11^b (symplectic, 11 evaluations per step)",
          .order = 6,
          .kick_first = true,
          .drifts = mirrored(a, a6),
          .kicks = std::move(kicks)};
}

SplittingMethod::SplittingMethod(SplittingScheme s) : s_(std::move(s)) {
  const std::size_t nd = s_.drifts.size(), nk = s_.kicks.size();
  if (s_.kick_first ? nk != nd + 1 : nd != nk + 1)
    throw std::invalid_argument("splitting method '" + s_.name + "': drifts and kicks do not alternate");
}

StepResult SplittingMethod::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  // Every sub-step in place on (x, v), starting from a copy of the start.
  if (s.x != s.x0)
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
      seg(s.x, b, m) = seg(s.x0, b, m);
      seg(s.v, b, m) = seg(s.v0, b, m);
    });
  double c = 0.0;  // the drifts so far: the time of the positions, in steps
  bool valid = a_valid;
  auto kick = [&](double w) {
    if (!valid) d.accelerations(s.x, s.v, t + c * dt, s.a);
    const double h = w * dt;
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) { seg(s.v, b, m) += h * seg(s.a, b, m); });
    valid = true;  // of these positions: a velocity-independent force (as the method assumes)
  };
  auto drift = [&](double w) {
    const double h = w * dt;
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) { seg(s.x, b, m) += h * seg(s.v, b, m); });
    c += w;
    valid = false;
  };
  const std::size_t nd = s_.drifts.size();
  for (std::size_t k = 0; k < nd; ++k) {
    if (s_.kick_first) kick(s_.kicks[k]);
    drift(s_.drifts[k]);
    if (!s_.kick_first && k + 1 < nd) kick(s_.kicks[k]);
  }
  if (s_.kick_first) kick(s_.kicks[nd]);
  // The last kick's accelerations are of the final positions, but of the
  // velocities before it: valid for the next step where forces do not
  // depend on velocity, which is the same assumption leapfrog makes.
  return {valid, dt, dt};
}

}  // namespace partix

PARTIX_PLUGIN(integrators_splitting) {
  using namespace partix;
  using detail::integrator_plugin;
  registry.integrators.add(integrator_plugin(IntegratorFamily::Fixed, [](const IntegratorOptions&) {
    return std::make_unique<SplittingMethod>(mclachlan_sb3a());
  }));
  registry.integrators.add(integrator_plugin(IntegratorFamily::Fixed, [](const IntegratorOptions&) {
    return std::make_unique<SplittingMethod>(blanes_moan6());
  }));
}

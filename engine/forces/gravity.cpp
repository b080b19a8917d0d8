// Self-gravity as a plug-in: the scene keys, and the solver they choose.
#include "partix/forces/gravity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "partix/plugin/registry.hpp"
#include "partix/system.hpp"

namespace partix {

FrequencyHint softened_pair_frequency(const ForceState& s, double G, double softening) {
  double m = 0.0;
  for (std::size_t i = 0; i < s.n(); ++i) m = std::max(m, s.mass(i));
  FrequencyHint h;
  h.bounds_stability = false;
  if (!(softening > 0.0)) {
    h.omega = std::numeric_limits<double>::infinity();
    h.what = "close encounters at zero softening (no step resolves a pair closer than |v| dt)";
  } else {
    h.omega = std::sqrt(2.0 * G * m / (softening * softening * softening));
    h.what = "two bodies of mass " + format_number(m) + " inside the softening length " + format_number(softening);
  }
  return h;
}

std::optional<FrequencyHint> DirectGravity::frequency_hint(const ForceState& s) const {
  return softened_pair_frequency(s, d_.G, d_.softening);
}
std::optional<FrequencyHint> BarnesHutGravity::frequency_hint(const ForceState& s) const {
  return softened_pair_frequency(s, d_.G, d_.softening);
}

std::unique_ptr<ForceKernel> make_gravity(const GravityDesc& d) {
  if (d.solver == GravitySolver::Direct) return std::make_unique<DirectGravity>(d);
  return std::make_unique<BarnesHutGravity>(d);
}

namespace {

// Particles at one point have no defined pull on each other at zero
// softening; the sums leave such pairs out, which the loader says aloud.
void warn_coincident(System& sys) {
  const ParticleStore& st = sys.store();
  const std::size_t n = st.size(), stride = st.stride();
  const double* x = st.vec(Attr::Position);
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto key = [&](std::size_t i) { return std::array<double, 3>{x[i], x[stride + i], x[2 * stride + i]}; };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::size_t pairs = 0, first = 0, second = 0;
  for (std::size_t k = 1; k < n; ++k)
    if (key(order[k]) == key(order[k - 1])) {
      if (pairs++ == 0) {
        first = std::min(order[k - 1], order[k]);
        second = std::max(order[k - 1], order[k]);
      }
    }
  if (pairs == 0) return;
  const std::array<double, 3> at = key(first);
  sys.add_warning(std::to_string(pairs) + " pair(s) of particles coincide (the first: particles " +
                  std::to_string(first) + " and " + std::to_string(second) + " at (" + format_number(at[0]) + ", " +
                  format_number(at[1]) + ", " + format_number(at[2]) +
                  ")) and gravity has softening 0: their pull on each other is left out (give a softening, or "
                  "separate them)");
}

}  // namespace

std::unique_ptr<ForceKernel> GravityDesc::build(BuildContext& ctx) const {
  if (!(softening > 0.0)) warn_coincident(ctx.system);
  return make_gravity(*this);
}

}  // namespace partix

PARTIX_PLUGIN(kernel_gravity) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "gravity",
               .summary = "self-gravity: softened direct summation or a Barnes-Hut octree with quadrupoles",
               .keys = {{"solver", "\"barnes-hut\"", "", "\"barnes-hut\" or \"direct\" (O(N^2), the reference)"},
                        {"G", "1", "length^3/(mass time^2)", "gravitational constant, > 0"},
                        {"softening", "0.01", "length", "Plummer softening eps, >= 0"},
                        {"theta", "0.5", "", "opening angle, in (0, 1.15]"},
                        {"leaf_size", "16", "", "most particles in a tree leaf, 1..1024"},
                        {"group_size", "64", "", "most targets sharing one tree walk, 1..4096"},
                        {"quadrupole", "true", "", "quadrupole moments (false: monopole only)"},
                        {"precision", "\"double\"", "", "\"double\" or \"mixed\" (single-precision interactions)"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         GravityDesc d;
         d.solver = r.choice("solver", "barnes-hut", {"barnes-hut", "direct"}) == "direct" ? GravitySolver::Direct
                                                                                           : GravitySolver::BarnesHut;
         d.G = r.number("G", d.G, kPositive);
         d.softening = r.number("softening", d.softening, kNonNegative);
         // Above ~1.15 an accepted cell could contain its target (l/theta +
         // delta must exceed the cell's reach sqrt(3)/2 l + delta).
         d.theta = r.number("theta", d.theta, Range{0.0, 1.15, false, false});
         d.leaf_size = static_cast<int>(r.integer("leaf_size", d.leaf_size, 1, 1024));
         d.group_size = static_cast<int>(r.integer("group_size", d.group_size, 1, 4096));
         d.quadrupole = r.boolean("quadrupole", d.quadrupole);
         d.precision = r.choice("precision", "double", {"double", "mixed"}) == "mixed" ? GravityPrecision::Mixed
                                                                                       : GravityPrecision::Double;
         return d;
       }});
}

// Coulomb forces: the plug-in, its keys, and direct summation.
#include "partix/forces/coulomb.hpp"

#include <cmath>
#include <stdexcept>

#include "coulomb_sums.hpp"
#include "gravity_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"

namespace partix {
namespace {

// As direct gravity: one target against every source per task iteration.
constexpr std::size_t kDirectGrain = 16;

// Adds k q_i/m_i E_i to a and/or writes phi_i (per unit charge, without
// the self term) for every particle of the state.
void direct(const ForceState& st, const CoulombDesc& d, double* a, double* phi) {
  const std::size_t n = st.n(), stride = st.stride();
  const double* q = st.store.scalar(Attr::Charge);
  const double *x = st.x, *y = st.x + stride, *z = st.x + 2 * stride;
  const double eps2 = d.softening * d.softening;
  parallel_for(n, kDirectGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      // sum_points' a is sum_j q_j (x_j - x_i)/r^3 = -E_i.
      const detail::GravitySum g = detail::sum_points(x, y, z, q, n, x[i], y[i], z[i], eps2);
      if (a) {
        const double f = -d.k * q[i] / st.mass(i);
        for (int c = 0; c < 3; ++c) a[c * stride + i] += f * g.a[c];
      }
      if (phi) phi[i] = d.k * (g.phi - (eps2 > 0.0 ? q[i] / std::sqrt(eps2) : 0.0));
    }
  });
}

}  // namespace

KernelNeeds DirectCoulomb::needs() const {
  KernelNeeds k;
  k.attributes = {Attr::Charge};
  return k;
}

std::string DirectCoulomb::describe() const {
  return "coulomb_direct: direct summation, k = " + format_number(d_.k) + ", eps = " + format_number(d_.softening);
}

void DirectCoulomb::accumulate(const ForceState& s, double* a) const { direct(s, d_, a, nullptr); }

void DirectCoulomb::potentials(const ForceState& s, double* phi) const { direct(s, d_, nullptr, phi); }

bool DirectCoulomb::particle_energies(const ForceState& s, double* e) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  detail::add_charge_energies(s, phi.data(), e);
  return true;
}

double DirectCoulomb::potential(const ForceState& s) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  return detail::charge_energy(s, phi.data());
}

std::unique_ptr<ForceKernel> CoulombDesc::build(BuildContext&) const {
  if (order < 1 || order > 3) throw std::invalid_argument("coulomb: order must be 1, 2 or 3");
  if (!(theta > 0.0 && theta < 1.0)) throw std::invalid_argument("coulomb: theta must be in (0, 1)");
  if (solver == CoulombSolver::Direct) return std::make_unique<DirectCoulomb>(*this);
  return std::make_unique<TreeCoulomb>(*this);
}

}  // namespace partix

PARTIX_PLUGIN(kernel_coulomb) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "coulomb",
               .summary = "Coulomb forces between charges: direct summation or a tree with moments up to the octupole",
               .keys = {{"solver", "\"tree\"", "",
                         "\"tree\" (Barnes-Hut over the shared octree) or \"direct\" (O(N^2))"},
                        {"k", "1", "force length^2/charge^2", "Coulomb constant k_e, > 0 (SI: 8.9875517923e9)"},
                        {"softening", "0", "length", "Plummer softening eps, >= 0"},
                        {"theta", "0.5", "", "opening angle: cells accepted beyond side/theta, in (0, 1)"},
                        {"leaf_size", "16", "", "most particles in a tree leaf, 1..1024"},
                        {"group_size", "64", "", "most targets sharing one tree walk, 1..4096"},
                        {"order", "3", "", "tree expansion order: 1 dipole, 2 quadrupole, 3 octupole"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         CoulombDesc d;
         d.solver =
             r.choice("solver", "tree", {"tree", "direct"}) == "direct" ? CoulombSolver::Direct : CoulombSolver::Tree;
         d.k = r.number("k", d.k, kPositive);
         d.softening = r.number("softening", d.softening, kNonNegative);
         d.theta = r.number("theta", d.theta, Range{0.0, 1.0, true, true});
         d.leaf_size = static_cast<int>(r.integer("leaf_size", d.leaf_size, 1, 1024));
         d.group_size = static_cast<int>(r.integer("group_size", d.group_size, 1, 4096));
         d.order = static_cast<int>(r.integer("order", d.order, 1, 3));
         return d;
       }});
}

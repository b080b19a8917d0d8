// The PBF kernel's scene keys, and the checks only a whole scene allows:
// semi-implicit Euler, and a smoothing length that spans neighbours.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "partix/core/error.hpp"
#include "partix/forces/pbf.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

// v = v* + (x - x*) / dt is the paper's (x - x_0) / dt only when
// x* = x_0 + dt v*: semi-implicit Euler. Under another method a particle
// resting on the floor would keep a velocity of order dt g.
constexpr std::string_view kIntegrator = "semi-implicit-euler";

std::string integrator_problem(const std::string& name) {
  if (name == kIntegrator) return "";
  return "pbf projects the positions semi-implicit Euler predicts (x* = x + dt v*, so that (x - x*) / dt is the "
         "velocity correction); simulation.integrator is '" +
         name + "', expected \"" + std::string(kIntegrator) + "\"";
}

// The particle volume m / rho_0 gives the spacing a liquid at rest has; the
// paper's kernels need about two spacings of support (26 to 40
// neighbours). Far from that the constraint is too stiff or too soft.
std::string spacing_problem(double h, double mass, double rest_density) {
  const double spacing = std::cbrt(mass / rest_density), ratio = h / spacing;
  if (ratio >= 1.5 && ratio <= 4.0) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "h = %g is %.3g particle spacings (the spacing %.4g is (m / rest_density)^(1/3) for particles of "
                "mass %g); expected 1.5 to 4 (2 is usual)",
                h, ratio, spacing, mass);
  return buf;
}

}  // namespace

void PbfDesc::check(const SceneDesc& s, Keys& k) const {
  if (const std::string e = integrator_problem(s.system.integrator); !e.empty()) k.fail("type", e);
  for (double mass : scene_masses(s))  // (-1: masses drawn from a distribution, unknown here)
    if (mass > 0.0)
      if (const std::string e = spacing_problem(smoothing_length, mass, rest_density); !e.empty())
        k.fail("smoothing_length", e);
}

std::unique_ptr<ForceKernel> PbfDesc::build(BuildContext& c) const {
  // A C++ host reaches this without the loader's check().
  if (const std::string e = integrator_problem(c.scene.system.integrator); !e.empty()) throw SceneError(e);
  const ParticleStore& store = c.system.store();
  // The lattice the liquid stands on: the placed particles' mean mass, or
  // (a scene that starts empty and pours) the uniform mass emitters give.
  double mass = store.uniform_mass();
  if (store.size() > 0) {
    mass = 0.0;
    for (std::size_t i = 0; i < store.size(); ++i) mass += store.mass(i);
    mass /= static_cast<double>(store.size());
  } else if (!c.scene.emitters.empty() && c.scene.emitters.front().mass > 0.0) {
    mass = c.scene.emitters.front().mass;
  }
  if (const std::string e = spacing_problem(smoothing_length, mass, rest_density); !e.empty())
    throw SceneError("pbf.smoothing_length: " + e);
  return std::make_unique<Pbf>(*this, std::cbrt(mass / rest_density));
}

}  // namespace partix

PARTIX_PLUGIN(kernel_pbf) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "pbf",
               .summary = "Position Based Fluids (Macklin & Mueller 2013): an incompressible liquid by density "
                          "constraints, XSPH viscosity, vorticity confinement",
               .keys = {{"smoothing_length", "required", "length", "h, support of the poly6 and spiky kernels, > 0"},
                        {"rest_density", "1000", "mass/length^3", "rho_0, > 0"},
                        {"iterations", "4", "", "Jacobi iterations of the density constraint per step, 1 to 100"},
                        {"relaxation", "0.01", "",
                         "epsilon of lambda's denominator as a fraction of the constraint's stiffness at rest, > 0"},
                        {"unilateral", "true", "", "correct compression only (a free surface is not pulled in)"},
                        {"artificial_pressure", "0.001", "",
                         "k of the tensile correction s_corr, as a compression (see README), >= 0"},
                        {"artificial_pressure_radius", "0.2", "h", "|dq| / h of s_corr, in (0, 1)"},
                        {"artificial_pressure_exponent", "4", "", "n of s_corr, 1 to 8"},
                        {"xsph_viscosity", "0.01", "", "c of the XSPH velocity smoothing, in [0, 1]"},
                        {"vorticity", "0", "length/time", "epsilon of vorticity confinement, >= 0 (0: off)"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         PbfDesc d;
         d.smoothing_length = r.require_number("smoothing_length", kPositive);
         d.rest_density = r.number("rest_density", d.rest_density, kPositive);
         d.iterations = static_cast<int>(r.integer("iterations", d.iterations, 1, 100));
         d.relaxation = r.number("relaxation", d.relaxation, kPositive);
         d.unilateral = r.boolean("unilateral", d.unilateral);
         d.artificial_pressure = r.number("artificial_pressure", d.artificial_pressure, kNonNegative);
         d.artificial_pressure_radius =
             r.number("artificial_pressure_radius", d.artificial_pressure_radius, Range{0.0, 1.0, true, true});
         d.artificial_pressure_exponent =
             static_cast<int>(r.integer("artificial_pressure_exponent", d.artificial_pressure_exponent, 1, 8));
         d.xsph_viscosity = r.number("xsph_viscosity", d.xsph_viscosity, kUnit);
         d.vorticity = r.number("vorticity", d.vorticity, kNonNegative);
         return d;
       }});
}

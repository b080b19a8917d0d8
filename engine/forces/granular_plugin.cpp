// The granular kernel's scene keys, walls, periodic box, and the time-step
// guard that compares dt with the shortest contact.
#include <cmath>
#include <limits>

#include "partix/core/error.hpp"
#include "partix/forces/granular.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

GranularWall read_wall(Keys& w) {
  GranularWall g;
  const std::string type = w.require_choice("type", {"plane", "box", "sphere", "cylinder"});
  g.velocity = w.vec3("velocity", g.velocity);
  auto unit_vector = [&](std::string_view key, Vec3 fallback) {
    const Vec3 v = w.vec3(key, fallback);
    if (!(v.x * v.x + v.y * v.y + v.z * v.z > 0.0)) w.fail(key, "expected a non-zero vector");
    return v;
  };
  if (type == "plane") {
    g.kind = GranularWall::Kind::Plane;
    g.point = w.vec3("point", g.point);
    g.normal = unit_vector("normal", g.normal);
  } else if (type == "box") {
    g.kind = GranularWall::Kind::Box;
    g.min = w.require_vec3("min");
    g.max = w.require_vec3("max");
    w.require_ordered("max", g.min, g.max);
    g.inside = w.boolean("inside", true);
    g.open_top = w.boolean("open_top", false);
    if (g.open_top && !g.inside) w.fail("open_top", "expected only on a container (inside = true)");
  } else if (type == "sphere") {
    g.kind = GranularWall::Kind::Sphere;
    g.point = w.vec3("center", g.point);
    g.radius = w.require_number("radius", kPositive);
    g.inside = w.boolean("inside", true);
  } else {
    g.kind = GranularWall::Kind::Cylinder;
    g.point = w.vec3("base", g.point);
    g.normal = unit_vector("axis", g.normal);
    g.radius = w.require_number("radius", kPositive);
    g.height = w.require_number("height", kPositive);
    g.inside = w.boolean("inside", true);
  }
  w.finish();
  return g;
}

}  // namespace

std::unique_ptr<ForceKernel> GranularDesc::build(BuildContext& c) const {
  const ParticleStore& store = c.system.store();
  double rmax = 0.0;
  if (store.size() > 0) {
    const double* r = store.scalar(Attr::Radius);
    for (std::size_t i = 0; i < store.size(); ++i) rmax = std::max(rmax, r[i]);
  }
  for (const EmitterDesc& e : c.scene.emitters) rmax = std::max(rmax, e.radius_particle);
  if (c.scene.radius) rmax = std::max(rmax, *c.scene.radius);
  if (!(rmax > 0.0)) throw SceneError("granular: particles need radii > 0 (set [particles] radius)");
  for (std::size_t i = 0; i < store.size(); ++i)
    if (!(store.scalar(Attr::Radius)[i] > 0.0))
      throw SceneError("granular: particle " + std::to_string(store.ids()[i]) + " has radius " +
                       format_number(store.scalar(Attr::Radius)[i]) + "; contacts need radii > 0");
  // Both particles of a pair must see each other in every stage, which a
  // structure built at the step's start guarantees only with a skin.
  if (!(c.system.desc().neighbors.skin > 0.0))
    throw SceneError(
        "simulation.neighbor_skin: granular contacts need a neighbour skin > 0 (about 0.1 of the "
        "smallest radius), so that both grains of a pair see each other through a step");
  auto k = std::make_unique<Granular>(*this, rmax);
  // The step must resolve the shortest contact: refuse above t_c / 5, warn
  // above t_c / 20 (a contact then takes fewer than 20 steps).
  const double tc = k->contact_time(store);
  const double dt = c.scene.system.dt;
  if (std::isfinite(tc)) {
    const std::string numbers = "dt = " + format_number(dt) +
                                " and the shortest contact lasts t_c = " + format_number(tc) + " (dt = t_c / " +
                                format_number(tc / dt) + ")";
    if (dt > tc / 5.0)
      throw SceneError("simulation.dt: too large for the granular contacts: " + numbers +
                       "; expected dt <= t_c / 5 (better t_c / 20 or less)");
    if (dt > tc / 20.0)
      c.system.add_warning("granular contacts are resolved coarsely: " + numbers +
                           "; restitution and overlaps are accurate with dt <= t_c / 20");
  }
  return k;
}

}  // namespace partix

PARTIX_PLUGIN(kernel_granular) {
  using namespace partix;
  registry.kernels.add(
      {.doc =
           {.name = "granular",
            .summary = "DEM contacts of spheres: Hooke or Hertz-Mindlin, restitution, Coulomb friction, rolling "
                       "resistance, spins, walls",
            .keys = {{"model", "\"hooke\"", "", "\"hooke\" (linear spring-dashpot) or \"hertz\" (Hertz-Mindlin)"},
                     {"stiffness", "", "force/length (Hooke), force/length^2 (Hertz)",
                      "k_n; Hertz: F = k_n sqrt(R*) delta^1.5; Hertz may give youngs_modulus instead, > 0"},
                     {"youngs_modulus", "", "force/length^2",
                      "Hertz: E, with poisson_ratio (LAMMPS hertz/material), > 0"},
                     {"poisson_ratio", "0.3", "", "Hertz: nu, in [0, 0.5)"},
                     {"tangential_stiffness", "2/7 k_n; Hertz material: Mindlin 8 G*", "as stiffness",
                      "k_t of the tangential spring (Hertz: times sqrt(R* delta)), >= 0"},
                     {"restitution", "0.5", "", "coefficient of restitution e, in [0.01, 1], delivered exactly"},
                     {"normal_damping", "from restitution", "",
                      "dimensionless c of the dashpot c sqrt(m* k) (Hertz: times delta^1/4), >= 0"},
                     {"tangential_damping", "0.5", "",
                      "tangential and rolling dashpots as a fraction of the normal one, >= 0"},
                     {"friction", "0.5", "", "Coulomb friction mu, >= 0"},
                     {"rolling_friction", "0", "", "rolling resistance mu_r (torque cap mu_r R* F_n), >= 0"},
                     {"limit_damping", "true", "", "never attractive: the normal force is clamped at 0"},
                     {"characteristic_velocity", "1", "length/time",
                      "Hertz: impact speed of the contact-time estimate of the dt guard, > 0"},
                     {"periodic", "\"\"", "", "periodic axes, a subset of \"xyz\", with box_min and box_max"},
                     {"box_min", "", "length", "periodic box: lower corner"},
                     {"box_max", "", "length", "periodic box: upper corner"},
                     {"walls", "[]", "",
                      "walls as contact partners: array of tables (type plane, box, sphere, cylinder; see README)"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         GranularDesc d;
         d.model =
             r.choice("model", "hooke", {"hooke", "hertz"}) == "hooke" ? GranularModel::Hooke : GranularModel::Hertz;
         if (d.model == GranularModel::Hertz) {
           if (r.has("stiffness") && r.has("youngs_modulus"))
             r.fail("stiffness", "expected one of stiffness and youngs_modulus for model \"hertz\", not both");
           if (r.has("stiffness"))
             d.stiffness = r.require_number("stiffness", kPositive);
           else
             d.youngs_modulus = r.require_number("youngs_modulus", kPositive);
           d.poisson_ratio = r.number("poisson_ratio", d.poisson_ratio, Range{0.0, 0.5, false, true});
         } else {
           if (r.has("youngs_modulus"))
             r.fail("youngs_modulus", "expected only with model = \"hertz\" (Hooke takes stiffness)");
           if (r.has("poisson_ratio")) r.fail("poisson_ratio", "expected only with model = \"hertz\"");
           d.stiffness = r.require_number("stiffness", kPositive);
         }
         d.tangential_stiffness = r.number("tangential_stiffness", -1.0, kNonNegative);
         d.restitution = r.number("restitution", d.restitution, Range{0.01, 1.0, false, false});
         if (r.has("normal_damping") && r.has("restitution"))
           r.fail("normal_damping", "expected either normal_damping or restitution, not both");
         d.normal_damping = r.number("normal_damping", -1.0, kNonNegative);
         d.tangential_damping = r.number("tangential_damping", d.tangential_damping, kNonNegative);
         d.friction = r.number("friction", d.friction, kNonNegative);
         d.rolling_friction = r.number("rolling_friction", d.rolling_friction, kNonNegative);
         d.limit_damping = r.boolean("limit_damping", d.limit_damping);
         d.characteristic_velocity = r.number("characteristic_velocity", 1.0, kPositive);
         const std::string axes = r.string("periodic", "");
         for (char ch : axes)
           if (ch < 'x' || ch > 'z') r.fail("periodic", "expected a subset of \"xyz\", such as \"xy\"");
         if (!axes.empty()) {
           d.periodic.lo = r.require_vec3("box_min");
           d.periodic.hi = r.require_vec3("box_max");
           r.require_ordered("box_max", d.periodic.lo, d.periodic.hi);
           for (char ch : axes) d.periodic.wrap[static_cast<std::size_t>(ch - 'x')] = true;
         }
         for (auto& w : r.tables("walls")) d.walls.push_back(read_wall(*w));
         return d;
       }});
}

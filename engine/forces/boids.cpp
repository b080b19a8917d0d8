#include "partix/forces/boids.hpp"

#include "boids_rules.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/core/rng.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix {
namespace {

// ~30 neighbours an agent at ~5 ns each: 256 agents per task is ~40 us,
// well above TBB's cost and still thousands of tasks at N = 1e6.
constexpr std::size_t kBoidGrain = 256;

}  // namespace

PeriodicBox Boids::box() const {
  PeriodicBox b{d_.box_min, d_.box_max, {false, false, false}};
  if (d_.boundary == FlockBoundary::Periodic)
    for (int c = 0; c < d_.dimensions; ++c) b.wrap[static_cast<std::size_t>(c)] = true;
  return b;
}

KernelNeeds Boids::needs() const {
  KernelNeeds k;
  k.spatial = d_.topological > 0 ? Spatial::KdTree : Spatial::Grid;
  k.neighbors.radius = d_.topological > 0 ? 0.0 : d_.radius;
  k.neighbors.k = d_.topological;
  k.neighbors.box = box();
  return k;
}

Boids::Boids(const BoidsDesc& d) : d_(d) {
  // The zones move at one speed (a C++ host may not have set the bounds).
  if (d_.rules == FlockRules::Zones) d_.min_speed = d_.max_speed = d_.speed;
}

std::string Boids::describe() const {
  char buf[256];
  if (d_.rules == FlockRules::Zones) {
    std::snprintf(buf, sizeof buf,
                  "boids (Couzin zones): %dD, repulsion r %g, orientation r %g, attraction r %g, fov cos %g, turn rate "
                  "%g rad/time over tau %g, speed %g, direction noise sd %g rad, %s",
                  d_.dimensions, d_.repulsion_radius, d_.orientation_radius, d_.radius, d_.fov_cos, d_.turn_rate,
                  d_.tau, d_.speed, d_.direction_noise,
                  d_.boundary == FlockBoundary::Periodic ? "periodic box"
                  : d_.boundary == FlockBoundary::Walls  ? "soft walls"
                                                         : "open space");
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "boids: %dD, %s neighbours, weights separation %g (r %g) alignment %g cohesion %g, fov cos %g, "
                "max force %g, speed [%g, %g], noise %g, %s",
                d_.dimensions,
                d_.topological > 0 ? (std::to_string(d_.topological) + " nearest").c_str()
                                   : ("r = " + std::to_string(d_.radius)).c_str(),
                d_.separation, d_.separation_radius, d_.alignment, d_.cohesion, d_.fov_cos, d_.max_force, d_.min_speed,
                d_.max_speed, d_.noise,
                d_.boundary == FlockBoundary::Periodic ? "periodic box"
                : d_.boundary == FlockBoundary::Walls  ? "soft walls"
                                                       : "open space");
  return buf;
}

void Boids::accumulate(const ForceState& s, double* a) const {
  const Neighbors* nb = s.neighbors;
  if (!nb || s.n() == 0) return;
  if (d_.rules == FlockRules::Zones) return detail::zones_accumulate(d_, s, a);
  if (detail::boids_by_cells(d_, s, a)) return;  // metric neighbours on a dense grid
  const PointsView pts = s.points();
  const std::size_t st = s.stride();
  const double* v = s.v;
  const detail::RuleParams rp = detail::rule_params(d_);
  parallel_for(s.n(), kBoidGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double xi[3] = {pts(i, 0), pts(i, 1), pts(i, 2)};
      const double vi[3] = {v[i], v[st + i], v[2 * st + i]};
      const double speed2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
      const double c2v2 = rp.c2 * speed2;
      const bool use_fov = rp.fov && speed2 > 0.0;
      detail::RuleSums m;
      auto visit = [&](std::uint32_t j, double dx, double dy, double dz, double d2) {
        if (use_fov && !detail::seen(rp, c2v2, vi[0] * dx + vi[1] * dy + vi[2] * dz, d2)) return;
        detail::add_neighbour(rp, m, dx, dy, dz, d2, v[j], v[st + j], v[2 * st + j]);
      };
      if (d_.topological > 0)
        nb->for_each_nearest(pts, i, d_.topological, visit);
      else
        nb->for_each(pts, i, d_.radius, visit);
      double steer[3];
      detail::finish_steering(d_, xi, vi, m, steer);
      for (int c = 0; c < 3; ++c) a[c * st + i] += steer[c];
    }
  });
}

bool Boids::constrain(ParticleStore& store, std::int64_t step, double /*dt*/) const {
  const std::size_t st = store.stride();
  double* v = store.vec(Attr::Velocity);
  const std::uint64_t* ids = store.ids();
  const double turn = d_.noise * std::numbers::pi;
  const double cos_turn = std::cos(turn);
  parallel_for(store.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double u[3] = {v[i], v[st + i], d_.dimensions == 2 ? 0.0 : v[2 * st + i]};
      double speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      Rng rng(d_.seed, rng_stream(RngDomain::Noise, static_cast<std::uint64_t>(step)), ids[i]);
      if (speed == 0.0) {
        if (d_.min_speed <= 0.0) continue;  // resting is allowed: nothing to do
        // A stopped agent that must move has no heading: give it a seeded one.
        const double phi = 2.0 * std::numbers::pi * rng.uniform();
        const double cz = d_.dimensions == 2 ? 0.0 : rng.uniform(-1.0, 1.0), sz = std::sqrt(1.0 - cz * cz);
        u[0] = sz * std::cos(phi), u[1] = sz * std::sin(phi), u[2] = cz, speed = 1.0;
      }
      if (d_.rules == FlockRules::Zones) {
        // Couzin's constant speed (the heading's error was drawn with the
        // turn, in the kernel).
        for (int c = 0; c < 3; ++c) v[c * st + i] = u[c] * (d_.speed / speed);
        continue;
      }
      if (d_.noise > 0.0) {
        // Vicsek noise: the heading turns by a random angle of at most
        // noise * pi (uniform over the cap in 3D); at noise 1 the new
        // heading is uniform, whatever the old.
        double h[3] = {u[0] / speed, u[1] / speed, u[2] / speed};
        if (d_.dimensions == 2) {
          const double ang = turn * rng.uniform(-1.0, 1.0), c = std::cos(ang), sn = std::sin(ang);
          const double hx = c * h[0] - sn * h[1], hy = sn * h[0] + c * h[1];
          h[0] = hx, h[1] = hy;
        } else {
          // cos(angle) uniform in [cos(turn), 1] is uniform over the cap;
          // the azimuth's direction is a point of the unit disk drawn by
          // rejection (no sine or cosine: this loop is the step's second
          // largest cost after the rules).
          const double ct = 1.0 - rng.uniform() * (1.0 - cos_turn), stt = std::sqrt(std::max(0.0, 1.0 - ct * ct));
          double da = 0.0, db = 0.0, r2 = 0.0;
          do {
            da = rng.uniform(-1.0, 1.0), db = rng.uniform(-1.0, 1.0), r2 = da * da + db * db;
          } while (r2 > 1.0 || r2 == 0.0);
          const double k = stt / std::sqrt(r2);
          const Vec3 n{h[0], h[1], h[2]};
          Vec3 p, q;
          detail::tangent_basis(n, p, q);
          const Vec3 r = n * ct + p * (k * da) + q * (k * db);
          h[0] = r.x, h[1] = r.y, h[2] = r.z;
        }
        for (int c = 0; c < 3; ++c) u[c] = h[c] * speed;
      }
      const double clamped = std::clamp(speed, d_.min_speed, d_.max_speed);
      for (int c = 0; c < 3; ++c) v[c * st + i] = u[c] * (clamped / speed);
    }
  });
  return true;
}

void Boids::measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const {
  const FlockMeasures m = measure_flock(s.store, box(), d_.radius);
  out.emplace_back("polarisation", m.polarisation);
  out.emplace_back("milling", m.milling);
  out.emplace_back("gyration_radius", m.gyration_radius);
  out.emplace_back("mean_nn_distance", m.mean_nn_distance);
  out.emplace_back("clusters", m.clusters);
}

}  // namespace partix

namespace partix {

namespace {

// The zones' turn is one step of the paper's discrete update: new heading
// from the state at t, then x += v dt, which is semi-implicit Euler.
std::string zones_integrator_problem(const BoidsDesc& d, const std::string& integrator) {
  if (d.rules != FlockRules::Zones || integrator == "semi-implicit-euler") return "";
  return "rules = \"zones\" turns each heading once per step and then moves (Couzin et al.'s update, with the "
         "step as their tau): simulation.integrator is '" +
         integrator + "', expected \"semi-implicit-euler\"";
}

}  // namespace

void BoidsDesc::check(const SceneDesc& s, Keys& k) const {
  if (const std::string e = zones_integrator_problem(*this, s.system.integrator); !e.empty()) k.fail("rules", e);
}

std::unique_ptr<ForceKernel> BoidsDesc::build(BuildContext& c) const {
  // A C++ host reaches this without the loader's check().
  if (const std::string e = zones_integrator_problem(*this, c.scene.system.integrator); !e.empty()) throw SceneError(e);
  BoidsDesc d = *this;
  d.seed = c.scene.system.seed;
  d.tau = c.scene.system.dt;
  return std::make_unique<Boids>(d);
}

}  // namespace partix

PARTIX_PLUGIN(kernel_boids) {
  using namespace partix;
  registry.kernels.add(
      {.doc =
           {.name = "boids",
            .summary = "Reynolds' boids: separation, alignment, cohesion, field of view, speed bounds, Vicsek noise",
            .keys =
                {{"radius", "1", "length", "interaction radius of alignment and cohesion, > 0"},
                 {"separation_radius", "min(0.3, radius)", "length", "separation acts within this, <= radius"},
                 {"separation", "1.5", "length^2/time^2", "weight of separation (sum of -d/|d|^2), >= 0"},
                 {"alignment", "1", "1/time", "weight of alignment (mean neighbour velocity - own), >= 0"},
                 {"cohesion", "1", "1/time^2", "weight of cohesion (offset to the neighbours' centre), >= 0"},
                 {"fov_angle", "180", "degrees", "half-angle of view, in [0, 180] (180: all around)"},
                 {"max_force", "10", "length/time^2", "steering acceleration limit, > 0"},
                 {"min_speed", "0.5", "length/time", "speeds are kept in [min_speed, max_speed]"},
                 {"max_speed", "2", "length/time", "> 0 and >= min_speed"},
                 {"topological", "0", "", "> 0: the k nearest (k-d tree) instead of the radius, <= 1000"},
                 {"noise", "0", "", "Vicsek noise: heading turned by up to noise * pi each step, in [0, 1]"},
                 {"dimensions", "3", "", "2: motion in the z = const plane"},
                 {"boundary", "\"periodic\"", "", "\"periodic\", \"walls\" (soft) or \"open\""},
                 {"box_min", "[0, 0, 0]", "length", "periodic box or walls: lower corner"},
                 {"box_max", "[10, 10, 10]", "length", "upper corner; periodic: at least 2 radius per axis"},
                 {"wall_margin", "1", "length", "soft walls push back within this distance, >= 0"},
                 {"wall_strength", "20", "1/time^2", "push per unit depth, >= 0"},
                 {"rules", "\"reynolds\"", "",
                  "\"reynolds\" (separation, alignment, cohesion) or \"zones\" (Couzin et al. 2002)"},
                 {"repulsion_radius", "1", "length", "zones: turn away from neighbours within this, > 0"},
                 {"orientation_radius", "3", "length",
                  "zones: align with neighbours within this, in [repulsion_radius, radius]; beyond, up to "
                  "radius, attraction"},
                 {"turn_rate", "40", "degrees/time", "zones: the most a heading turns per time, > 0"},
                 {"speed", "3", "length/time", "zones: the constant speed, > 0"},
                 {"direction_noise", "0.05", "radians",
                  "zones: sd of the Gaussian error of the desired direction each step (per tangent axis), in [0, 1]"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         BoidsDesc d;
         d.radius = r.number("radius", d.radius, kPositive);
         d.separation_radius =
             r.number("separation_radius", std::min(d.separation_radius, d.radius), Range{0.0, d.radius, false, false});
         d.separation = r.number("separation", d.separation, kNonNegative);
         d.alignment = r.number("alignment", d.alignment, kNonNegative);
         d.cohesion = r.number("cohesion", d.cohesion, kNonNegative);
         const double fov = r.number("fov_angle", 180.0, Range{0.0, 180.0, true, false});
         d.fov_cos = fov >= 180.0 ? -1.0 : std::cos(fov * std::numbers::pi / 180.0);
         d.max_force = r.number("max_force", d.max_force, kPositive);
         d.min_speed = r.number("min_speed", d.min_speed, kNonNegative);
         d.max_speed = r.number("max_speed", d.max_speed, Range{d.min_speed, 1e308, false, false});
         if (d.max_speed <= 0.0) r.fail("max_speed", "expected a number > 0");
         d.topological = static_cast<int>(r.integer("topological", d.topological, 0, 1000));
         d.noise = r.number("noise", d.noise, kUnit);
         d.dimensions = static_cast<int>(r.integer("dimensions", d.dimensions, 2, 3));
         const std::string b = r.choice("boundary", "periodic", {"periodic", "walls", "open"});
         d.boundary = b == "periodic" ? FlockBoundary::Periodic
                      : b == "walls"  ? FlockBoundary::Walls
                                      : FlockBoundary::Open;
         d.box_min = r.vec3("box_min", d.box_min);
         d.box_max = r.vec3("box_max", d.box_max);
         if (d.boundary != FlockBoundary::Open)
           for (int c = 0; c < d.dimensions; ++c)
             if (!(d.box_min[c] < d.box_max[c])) r.fail("box_max", "expected every component of box_min below box_max");
         if (d.boundary == FlockBoundary::Periodic)
           for (int c = 0; c < d.dimensions; ++c)
             if (d.box_max[c] - d.box_min[c] < 2.0 * d.radius)
               r.fail("box_max", "a periodic box must be at least twice the interaction radius along every axis");
         d.wall_margin = r.number("wall_margin", d.wall_margin, kNonNegative);
         d.wall_strength = r.number("wall_strength", d.wall_strength, kNonNegative);
         const bool zones = r.choice("rules", "reynolds", {"reynolds", "zones"}) == "zones";
         // Each rule set's own keys are refused under the other, so that
         // none is silently ignored.
         static const std::vector<const char*> reynolds_only{"separation_radius", "separation", "alignment", "cohesion",
                                                             "max_force",         "min_speed",  "max_speed", "noise"};
         static const std::vector<const char*> zones_only{"repulsion_radius", "orientation_radius", "turn_rate",
                                                          "speed", "direction_noise"};
         for (const char* key : zones ? reynolds_only : zones_only)
           if (r.kind(key) != KeyKind::Absent)
             r.fail(key, zones ? "applies to rules = \"reynolds\"; rules = \"zones\" moves at `speed` and turns at "
                                 "`turn_rate`"
                               : "applies to rules = \"zones\"");
         if (zones) {
           if (d.topological > 0) r.fail("topological", "rules = \"zones\" takes neighbours within radius only");
           d.rules = FlockRules::Zones;
           d.repulsion_radius =
               r.number("repulsion_radius", std::min(d.repulsion_radius, d.radius), Range{0.0, d.radius, true, false});
           d.orientation_radius =
               r.number("orientation_radius", std::clamp(d.orientation_radius, d.repulsion_radius, d.radius),
                        Range{d.repulsion_radius, d.radius, false, false});
           d.turn_rate = r.number("turn_rate", 40.0, kPositive) * std::numbers::pi / 180.0;
           d.speed = r.number("speed", d.speed, kPositive);
           d.direction_noise = r.number("direction_noise", d.direction_noise, kUnit);
         }
         return d;
       }});
}

#include "partix/scene/crowd.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "partix/core/error.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/core/rng.hpp"
#include "partix/forces/social_force.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {
namespace {

const SocialForceDesc* plan_of(const SceneDesc& s) {
  for (const ForceDesc& f : s.forces)
    if (const SocialForceDesc* d = f.get_if<SocialForceDesc>()) return d;
  return nullptr;
}

}  // namespace

std::size_t CrowdDesc::particles() const {
  if (count > 0) return static_cast<std::size_t>(count);
  return static_cast<std::size_t>(std::llround(density * (region[2] - region[0]) * (region[3] - region[1])));
}

AttrSet CrowdDesc::attributes() const {
  AttrSet a{Attr::Radius, Attr::Mass, desired_speed_attribute()};
  if (!exit.empty()) a.insert(exit_target_attribute());
  if (direction) a.insert(desired_direction_attribute());
  return a;
}

void CrowdDesc::masses(const SceneDesc&, std::vector<double>& out) const { out.push_back(mass); }

void CrowdDesc::check(const SceneDesc& s, Keys& k) const {
  const SocialForceDesc* sf = plan_of(s);
  if (!sf) k.fail("type", "crowd places agents for a social_force kernel; the scene has none");
  if (!exit.empty()) {
    std::string names;
    bool found = false;
    for (const Exit& e : sf->plan.exits) {
      found = found || e.name == exit;
      names += (names.empty() ? "\"" : ", \"") + e.name + "\"";
    }
    if (!found)
      k.fail("exit", "the plan has no exit '" + exit + "'; expected one of " + (names.empty() ? "(none)" : names));
    for (std::size_t e = 0; e < sf->plan.exits.size(); ++e)
      if (sf->plan.exits[e].name == exit && e >= 255)
        k.fail("exit",
               "'" + exit + "' is the plan's exit " + std::to_string(e + 1) + "; agents can target the first 255");
  }
  // Discs packed at random jam near 0.55 of the area (random sequential
  // adsorption); beyond that the placement could not finish.
  const double r = 0.5 * (radius_min + radius_max);
  const double fill =
      static_cast<double>(particles()) * std::numbers::pi * r * r / ((region[2] - region[0]) * (region[3] - region[1]));
  if (fill > 0.5)
    k.fail(count > 0 ? "count" : "density",
           "the agents would cover " + format_number(100.0 * fill) +
               "% of the region; expected at most 50% (random placement without overlap jams near 55%)");
}

void CrowdDesc::place(PlaceContext& c) const {
  const SocialForceDesc* sf = plan_of(c.scene);
  if (!sf) throw SceneError("crowd: the scene has no social_force kernel");
  const WallIndex walls(sf->plan.walls, std::max(radius_max, 0.5));
  const std::size_t n = particles();
  const Attr speed_attr = desired_speed_attribute();
  std::uint8_t target = 0;
  for (std::size_t k = 0; k < sf->plan.exits.size() && !exit.empty(); ++k)
    if (sf->plan.exits[k].name == exit) target = static_cast<std::uint8_t>(k + 1);
  if (!exit.empty() && target == 0) throw SceneError("crowd: the plan has no exit '" + exit + "'");
  double heading_x = 0.0, heading_y = 0.0;
  if (direction) {
    const double len = std::hypot(direction->x, direction->y);
    heading_x = direction->x / len;
    heading_y = direction->y / len;
  }
  Rng rng(c.seed, c.stream, 0);
  // Agents already placed, hashed by cells of one contact distance (the
  // largest earlier radius plus this crowd's largest).
  double earlier = radius_max;
  if (c.store.has(Attr::Radius))
    for (std::size_t i = 0; i < c.store.size(); ++i) earlier = std::max(earlier, c.store.scalar(Attr::Radius)[i]);
  const double cell = radius_max + earlier;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> bins;
  auto key = [&](double x, double y) {
    const std::int64_t i = static_cast<std::int64_t>(std::floor((x - region[0]) / cell));
    const std::int64_t j = static_cast<std::int64_t>(std::floor((y - region[1]) / cell));
    return j * 1000003 + i;
  };
  std::vector<double> px, py, pr;
  px.reserve(n);
  py.reserve(n);
  pr.reserve(n);
  // Agents placed before (other crowds, bodies) are in the way too.
  {
    const ParticleStore& st = c.store;
    const double* x = st.vec(Attr::Position);
    const double* rad = st.has(Attr::Radius) ? st.scalar(Attr::Radius) : nullptr;
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double r = rad ? rad[i] : c.uniform_radius;
      const double xi = x[i], yi = x[st.stride() + i];
      if (xi < region[0] - cell || xi > region[2] + cell || yi < region[1] - cell || yi > region[3] + cell) continue;
      bins[key(xi, yi)].push_back(px.size());
      px.push_back(xi);
      py.push_back(yi);
      pr.push_back(r);
    }
  }
  for (std::size_t a = 0; a < n; ++a) {
    const double r = rng.uniform(radius_min, radius_max);
    double v0 = speed;
    if (speed_sd > 0.0) {
      const double z = std::clamp(rng.normal(), -3.0, 3.0);
      v0 = std::max(0.1, speed + speed_sd * z);
    }
    bool placed = false;
    for (int tries = 0; tries < 2000 && !placed; ++tries) {
      const double x = rng.uniform(region[0] + r, region[2] - r), y = rng.uniform(region[1] + r, region[3] - r);
      if (!walls.empty() && walls.nearest_d2(x, y, INFINITY) < r * r) continue;
      bool clear = true;
      const std::int64_t i0 = static_cast<std::int64_t>(std::floor((x - region[0]) / cell));
      const std::int64_t j0 = static_cast<std::int64_t>(std::floor((y - region[1]) / cell));
      for (std::int64_t j = j0 - 1; j <= j0 + 1 && clear; ++j)
        for (std::int64_t i = i0 - 1; i <= i0 + 1 && clear; ++i) {
          const auto it = bins.find(j * 1000003 + i);
          if (it == bins.end()) continue;
          for (std::size_t q : it->second) {
            const double dx = x - px[q], dy = y - py[q], rr = r + pr[q];
            if (dx * dx + dy * dy < rr * rr) {
              clear = false;
              break;
            }
          }
        }
      if (!clear) continue;
      bins[key(x, y)].push_back(px.size());
      px.push_back(x);
      py.push_back(y);
      pr.push_back(r);
      const std::size_t idx = c.place({x, y, 0.0}, {}, mass, r);
      c.store.scalar(speed_attr)[idx] = v0;
      if (target > 0) c.store.flags(exit_target_attribute())[idx] = target;
      if (direction) {
        c.store.component(desired_direction_attribute(), 0)[idx] = heading_x;
        c.store.component(desired_direction_attribute(), 1)[idx] = heading_y;
      }
      placed = true;
    }
    if (!placed)
      throw SceneError("crowd: placed " + std::to_string(a) + " of " + std::to_string(n) +
                       " agents in the region before 2000 tries failed to find room for the next (walls or agents "
                       "fill it); expected fewer agents or a larger region");
  }
}

}  // namespace partix

PARTIX_PLUGIN(generator_crowd) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "crowd",
               .summary = "agents for social_force at random without overlap in a rectangle of the plan",
               .keys = {{"region", "required", "m", "[xmin, ymin, xmax, ymax]"},
                        {"count", "unset", "", "number of agents, >= 1 (or density)"},
                        {"density", "unset", "1/m^2", "agents per square metre of the region, > 0 (or count)"},
                        {"radius_min", "0.25", "m", "smallest radius, > 0"},
                        {"radius_max", "0.35", "m", "largest radius, >= radius_min"},
                        {"speed", "1.34", "m/s", "mean desired speed, > 0"},
                        {"speed_sd", "0", "m/s", "standard deviation of the desired speed, >= 0"},
                        {"mass", "80", "kg", "mass of each agent, > 0"},
                        {"exit", "the nearest", "", "name of the exit these agents walk to"},
                        {"direction", "unset", "", "[x, y, z]: their own fixed walking direction instead"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         CrowdDesc d;
         const std::optional<std::vector<double>> reg = r.maybe_numbers("region");
         if (!reg) r.fail("region", "missing required key (expected [xmin, ymin, xmax, ymax] in metres)");
         if (reg->size() != 4) r.fail("region", "expected [xmin, ymin, xmax, ymax], 4 numbers");
         for (int k = 0; k < 4; ++k) d.region[k] = (*reg)[static_cast<std::size_t>(k)];
         if (!(d.region[2] > d.region[0] && d.region[3] > d.region[1]))
           r.fail("region", "expected xmax > xmin and ymax > ymin");
         const bool has_count = r.has("count"), has_density = r.has("density");
         if (has_count == has_density)
           r.fail(has_count ? "density" : "count", "expected exactly one of count and density");
         if (has_count) d.count = r.integer("count", 0, 1, 100000000);
         if (has_density) d.density = r.number("density", 0.0, kPositive);
         d.radius_min = r.number("radius_min", d.radius_min, kPositive);
         d.radius_max = r.number("radius_max", d.radius_max, kPositive);
         if (d.radius_max < d.radius_min)
           r.fail("radius_max", "expected at least radius_min (" + format_number(d.radius_min) + ")");
         if (2.0 * d.radius_max >= std::min(d.region[2] - d.region[0], d.region[3] - d.region[1]))
           r.fail("region", "expected a region wider than an agent");
         d.speed = r.number("speed", d.speed, kPositive);
         d.speed_sd = r.number("speed_sd", d.speed_sd, kNonNegative);
         d.mass = r.number("mass", d.mass, kPositive);
         d.exit = r.string("exit", "");
         if (auto dir = r.maybe_vec3("direction")) {
           if (!(std::hypot(dir->x, dir->y) > 0.0)) r.fail("direction", "expected a direction with x or y nonzero");
           d.direction = *dir;
         }
         if (!d.exit.empty() && d.direction) r.fail("direction", "expected an exit or a direction, not both");
         if (d.particles() == 0) r.fail("density", "the region holds no agent at this density");
         return d;
       }});
}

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

AttrSet CrowdDesc::attributes() const { return {Attr::Radius, Attr::Mass, desired_speed_attribute()}; }

void CrowdDesc::masses(const SceneDesc&, std::vector<double>& out) const { out.push_back(mass); }

void CrowdDesc::check(const SceneDesc& s, Keys& k) const {
  if (!plan_of(s)) k.fail("type", "crowd places agents for a social_force kernel; the scene has none");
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
  Rng rng(c.seed, c.stream, 0);
  // Agents already placed, hashed by cells of one diameter.
  const double cell = 2.0 * radius_max;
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
                        {"mass", "80", "kg", "mass of each agent, > 0"}}},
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
         if (d.particles() == 0) r.fail("density", "the region holds no agent at this density");
         return d;
       }});
}

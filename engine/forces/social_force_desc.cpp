// The social force kernel's whole-scene checks and its build, with the
// checks only placed agents allow: none inside a wall, none where no exit
// can be reached.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "partix/core/error.hpp"
#include "partix/forces/social_force.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/scene/crowd.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

std::string where(std::uint64_t id, double x, double y) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "agent %llu at (%.3f, %.3f)", static_cast<unsigned long long>(id), x, y);
  return buf;
}

}  // namespace

void SocialForceDesc::check(const SceneDesc& s, Keys& k) const {
  if (plan.exits.empty() && !direction)
    k.fail("exits", "expected exits (agents walk to the nearest) or a fixed direction: agents need somewhere to go");
  for (const ForceDesc& f : s.forces)
    if (f.get_if<SocialForceDesc>() && f.get_if<SocialForceDesc>() != this)
      k.fail("type", "the scene has two social_force kernels; expected one (it holds the building plan)");
}

std::unique_ptr<ForceKernel> SocialForceDesc::build(BuildContext& c) const {
  const ParticleStore& store = c.system.store();
  const std::size_t n = store.size(), st = store.stride();
  double r_max = 0.0, r_min = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = store.scalar(Attr::Radius)[i];
    if (!(r > 0.0))
      throw SceneError(
          "social_force: " + where(store.ids()[i], store.vec(Attr::Position)[i], store.vec(Attr::Position)[st + i]) +
          " has radius 0; expected [particles] radius or a crowd generator's radii");
    r_max = std::max(r_max, r);
    r_min = std::min(r_min, r);
  }
  // Agents emitted later: the crowd generators' largest radius at least.
  for (const GeneratorDesc& g : c.scene.generators)
    if (const CrowdDesc* cd = g.get_if<CrowdDesc>()) r_max = std::max(r_max, cd->radius_max);
  if (!(r_max > 0.0)) r_max = 0.35;
  if (n > 0 && !plan.exits.empty() && field.resolution > 1.4 * wall_guard * r_min && wall_guard > 0.0) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "social_force.field_resolution: %g m is too coarse for agents of radius %g m; expected at most %.3g "
                  "(1.4 wall_guard r_min: the centre of an agent's cell, within 0.71 cells of it, is never across a "
                  "wall from it)",
                  field.resolution, r_min, 1.4 * wall_guard * r_min);
    throw SceneError(buf);
  }
  // The floor field covers the agents and the crowds' regions too (a plan
  // of exits only has no walls to bound it).
  std::vector<double> where_agents{INFINITY, INFINITY, -INFINITY, -INFINITY};
  auto grow = [&](double x0, double y0, double x1, double y1) {
    where_agents = {std::min(where_agents[0], x0), std::min(where_agents[1], y0), std::max(where_agents[2], x1),
                    std::max(where_agents[3], y1)};
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double x = store.vec(Attr::Position)[i], y = store.vec(Attr::Position)[st + i];
    grow(x, y, x, y);
  }
  for (const GeneratorDesc& g : c.scene.generators)
    if (const CrowdDesc* cd = g.get_if<CrowdDesc>()) grow(cd->region[0], cd->region[1], cd->region[2], cd->region[3]);
  if (!std::isfinite(where_agents[0])) where_agents.clear();
  std::vector<int> targets;
  for (const GeneratorDesc& g : c.scene.generators)
    if (const CrowdDesc* cd = g.get_if<CrowdDesc>(); cd && !cd->exit.empty())
      for (std::size_t k = 0; k < plan.exits.size(); ++k)
        if (plan.exits[k].name == cd->exit) targets.push_back(static_cast<int>(k));
  SocialForceDesc d = *this;
  if (!(d.step > 0.0)) d.step = c.scene.system.dt;
  auto kernel = std::make_unique<SocialForce>(d, r_max, where_agents, targets);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = store.vec(Attr::Position)[i], y = store.vec(Attr::Position)[st + i];
    const double r = store.scalar(Attr::Radius)[i];
    if (!kernel->walls().empty() && kernel->walls().nearest_d2(x, y, INFINITY) < 0.25 * r * r)
      throw SceneError("social_force: " + where(store.ids()[i], x, y) +
                       " is inside a wall (its centre is less than half its radius from one); expected agents "
                       "placed on the floor");
    const std::uint8_t target = store.has(exit_target_attribute()) ? store.flags(exit_target_attribute())[i] : 0;
    const FloorField& own = target > 0 ? kernel->exit_field(target - 1u) : kernel->field();
    if (!own.empty() && !std::isfinite(own.cost(x, y)))
      throw SceneError("social_force: " + where(store.ids()[i], x, y) +
                       " cannot reach any exit: walls enclose it (or it is off the plan); expected a door from "
                       "every room that holds agents");
  }
  return kernel;
}

}  // namespace partix

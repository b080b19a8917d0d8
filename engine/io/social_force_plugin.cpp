// The social force kernel's scene keys: the plan's walls and exits, and a
// plan drawn in SVG (read here, in the scene library, with pugixml: the
// engine library does no file I/O).
#include <cctype>
#include <cmath>
#include <exception>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "partix/forces/social_force.hpp"
#include "partix/io/svg_plan.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace {

using namespace partix;

std::vector<double> points(Keys& t, std::string_view key, std::size_t exactly) {
  std::optional<std::vector<double>> xy = t.maybe_numbers(key);
  if (!xy) t.fail(key, "required: x0, y0, x1, y1, ... in metres");
  if (exactly > 0 && xy->size() != exactly)
    t.fail(key, "expected " + std::to_string(exactly / 2) + " points (" + std::to_string(exactly) + " numbers), not " +
                    std::to_string(xy->size()) + " numbers");
  if (xy->size() % 2 != 0 || xy->size() < 4)
    t.fail(key, "expected an even number of coordinates, at least two points, not " + std::to_string(xy->size()));
  return *xy;
}

}  // namespace

PARTIX_PLUGIN(kernel_social_force) {
  using namespace partix;
  registry.kernels.add(
      {.doc =
           {.name = "social_force",
            .summary = "pedestrians by the social force model (Helbing, Farkas & Vicsek 2000) in a building "
                       "plan, walking to exits down a fast-marching floor field",
            .keys = {{"strength", "2000", "N", "A of the exponential repulsion between agents, >= 0"},
                     {"range", "0.08", "m", "B of the exponential repulsion, > 0"},
                     {"body", "1.2e5", "kg/s^2", "k of the body compression on contact, >= 0"},
                     {"friction", "2.4e5", "kg/(m s)", "kappa of the sliding friction on contact, >= 0"},
                     {"relaxation_time", "0.5", "s", "tau of the driving term, > 0"},
                     {"desired_speed", "1.34", "m/s", "v0 of agents without a desired_speed of their own, >= 0"},
                     {"wall_strength", "strength", "N", "A_W of the walls' exponential repulsion, >= 0"},
                     {"wall_range", "range", "m", "B_W of the walls' repulsion, > 0"},
                     {"anisotropy", "1", "", "lambda in [0, 1]: weight of what is behind (1: isotropic)"},
                     {"cutoff", "0.6", "m", "clearance between discs beyond which repulsion is dropped, >= 0"},
                     {"wall_guard", "0.5", "radius", "centres are kept this fraction of the radius off walls, [0, 1)"},
                     {"limit_friction", "true", "",
                      "cap friction's damping at the reduced mass / dt (stable in a jam)"},
                     {"direction", "unset", "", "walking direction [x, y, z] when the plan has no exits"},
                     {"walls", "none", "", "array of tables: points = [x0, y0, x1, y1, ...] (m), closed = false"},
                     {"exits", "none", "", "array of tables: name, points = [x0, y0, x1, y1] (m)"},
                     {"doors", "none", "", "array of tables: name, points = [x0, y0, x1, y1] (m): crossings counted"},
                     {"svg", "unset", "", "a plan drawn in SVG (walls and exits; see README), relative to the scene"},
                     {"svg_scale", "1", "m/unit", "metres per SVG user unit, > 0"},
                     {"field_resolution", "0.1", "m", "cell size of the floor field, > 0"},
                     {"field_wall_distance", "0.5", "m", "distance over which walls slow the floor field, >= 0"},
                     {"field_wall_penalty", "2", "", "extra cost per metre of the floor field at a wall, >= 0"},
                     {"field_margin", "2", "m", "floor around the plan's bounds the field covers, >= 0"},
                     {"density_cell", "1", "m", "side of the density map's cells, >= 0 (0: no map)"},
                     {"density_threshold", "4", "1/m^2", "a cell this dense is a bottleneck, > 0"},
                     {"flow_interval", "1", "s", "bins of exit_flow.csv, > 0"},
                     {"periodic", "\"\"", "", "periodic axes, \"x\", \"y\" or \"xy\", with box_min and box_max"},
                     {"box_min", "", "m", "periodic box: lower corner [x, y, z]"},
                     {"box_max", "", "m", "periodic box: upper corner [x, y, z]"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         SocialForceDesc d;
         d.strength = r.number("strength", d.strength, kNonNegative);
         d.range = r.number("range", d.range, kPositive);
         d.body = r.number("body", d.body, kNonNegative);
         d.friction = r.number("friction", d.friction, kNonNegative);
         d.relaxation_time = r.number("relaxation_time", d.relaxation_time, kPositive);
         d.desired_speed = r.number("desired_speed", d.desired_speed, kNonNegative);
         d.wall_strength = r.number("wall_strength", d.strength, kNonNegative);
         d.wall_range = r.number("wall_range", d.range, kPositive);
         d.anisotropy = r.number("anisotropy", d.anisotropy, Range{0.0, 1.0, false, false});
         d.cutoff = r.number("cutoff", d.cutoff, kNonNegative);
         d.wall_guard = r.number("wall_guard", d.wall_guard, Range{0.0, 1.0, false, true});
         d.limit_friction = r.boolean("limit_friction", d.limit_friction);
         if (auto dir = r.maybe_vec3("direction")) {
           if (!(std::hypot(dir->x, dir->y) > 0.0)) r.fail("direction", "expected a direction with x or y nonzero");
           d.direction = *dir;
         }
         d.field.resolution = r.number("field_resolution", d.field.resolution, kPositive);
         d.field.wall_distance = r.number("field_wall_distance", d.field.wall_distance, kNonNegative);
         d.field.wall_penalty = r.number("field_wall_penalty", d.field.wall_penalty, kNonNegative);
         d.field.margin = r.number("field_margin", d.field.margin, kNonNegative);
         d.density_cell = r.number("density_cell", d.density_cell, kNonNegative);
         d.density_threshold = r.number("density_threshold", d.density_threshold, kPositive);
         d.flow_interval = r.number("flow_interval", d.flow_interval, kPositive);
         const std::string axes = r.string("periodic", "");
         if (axes != "" && axes != "x" && axes != "y" && axes != "xy")
           r.fail("periodic", "expected \"x\", \"y\" or \"xy\" (agents walk in the plane), not \"" + axes + "\"");
         if (!axes.empty()) {
           d.periodic.lo = r.require_vec3("box_min");
           d.periodic.hi = r.require_vec3("box_max");
           r.require_ordered("box_max", d.periodic.lo, d.periodic.hi, 2);
           for (char ch : axes) d.periodic.wrap[static_cast<std::size_t>(ch - 'x')] = true;
         }
         const double scale = r.number("svg_scale", 1.0, kPositive);
         if (auto svg = r.maybe_string("svg")) {
           try {
             d.plan = load_svg_plan(r.resolve_path(*svg), scale);
           } catch (const std::exception& e) {
             r.fail("svg", e.what());
           }
           // The drawing's ids become diagnostics columns: each once, in
           // the characters a column takes.
           for (const std::vector<Exit>* kind : {&d.plan.exits, &d.plan.doors}) {
             std::set<std::string> seen;
             for (const Exit& e : *kind) {
               for (char ch : e.name)
                 if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
                   r.fail("svg", *svg + ": the id '" + e.name +
                                     "' names an exit or door; expected letters, digits, '_' or '-'");
               if (!seen.insert(e.name).second)
                 r.fail("svg", *svg + ": the id '" + e.name +
                                   "' names two exits or doors (a path of several segments?); expected one each");
             }
           }
         }
         for (auto& w : r.tables("walls")) {
           const std::vector<double> xy = points(*w, "points", 0);
           d.plan.add_polyline(xy, w->boolean("closed", false));
           w->finish();
         }
         // Exits and doors: named segments, each name once per kind.
         auto named = [&](const char* key, const char* what, std::vector<Exit>& into) {
           std::set<std::string> names;
           for (const Exit& e : into) names.insert(e.name);
           for (auto& e : r.tables(key)) {
             const std::string name = e->maybe_string("name").value_or("");
             if (name.empty())
               e->fail("name", std::string("required: the ") + what + "'s name (a column of diagnostics.csv)");
             for (char ch : name)
               if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
                 e->fail("name", "expected letters, digits, '_' or '-', not '" + name + "'");
             if (!names.insert(name).second) e->fail("name", std::string(what) + " '" + name + "' is named twice");
             const std::vector<double> xy = points(*e, "points", 4);
             const Segment s{xy[0], xy[1], xy[2], xy[3]};
             if (!(s.length() > 0.0)) e->fail("points", std::string("expected a ") + what + " of length > 0");
             into.push_back({name, s});
             e->finish();
           }
         };
         named("exits", "exit", d.plan.exits);
         named("doors", "door", d.plan.doors);
         for (const Segment& s : d.plan.walls)
           if (!(s.length() > 0.0)) r.fail("walls", "a wall segment has length 0 (two equal points in a row)");
         if (d.plan.exits.size() > 32000) r.fail("exits", "expected at most 32000 exits");
         return d;
       }});
}

#include "partix/scene/loader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "partix/core/error.hpp"
#include "partix/integrate/integrator.hpp"
#include "toml_reader.hpp"

namespace partix {
namespace {

using detail::kAny;
using detail::kNonNegative;
using detail::kPositive;
using detail::kUnit;
using detail::Range;
using detail::TableReader;

constexpr Range kUnitOpen{0.0, 1.0, false, true};
constexpr std::int64_t kMaxCount = 2'000'000'000;

void read_adaptive(TableReader r, AdaptiveDesc& d) {
  d.rtol = r.number("rtol", d.rtol, Range{0.0, 1.0, true, true});
  d.atol = r.number("atol", d.atol, kNonNegative);
  d.controller =
      r.choice("controller", "pi", {"pi", "integral"}) == "pi" ? StepController::PI : StepController::Integral;
  d.safety = r.number("safety", d.safety, Range{0.0, 1.0, true, false});
  d.factor_min = r.number("factor_min", d.factor_min, Range{0.0, 1.0, true, true});
  d.factor_max = r.number("factor_max", d.factor_max, Range{1.0, 1e308, true, false});
  d.dt_max = r.number("dt_max", d.dt_max, kNonNegative);
  d.max_rejections = static_cast<int>(r.integer("max_rejections", d.max_rejections, 1, 100000));
  std::vector<std::string_view> fixed;
  for (std::string_view n : integrator_names())
    if (!is_adaptive_integrator(n)) fixed.push_back(n);
  d.base = r.choice("base", d.base, fixed);
  d.richardson = r.boolean("richardson", d.richardson);
  r.finish();
}

void read_implicit(TableReader r, ImplicitDesc& d) {
  d.newton =
      r.choice("newton", "linearised", {"linearised", "full"}) == "full" ? NewtonMode::Full : NewtonMode::Linearised;
  d.newton_tol = r.number("newton_tol", d.newton_tol, Range{0.0, 1.0, true, true});
  d.newton_max_iterations = static_cast<int>(r.integer("newton_max_iterations", d.newton_max_iterations, 1, 10000));
  d.cg_tol = r.number("cg_tol", d.cg_tol, Range{0.0, 1.0, true, true});
  d.cg_max_iterations = static_cast<int>(r.integer("cg_max_iterations", d.cg_max_iterations, 0, 1'000'000'000));
  r.finish();
}

// Neighbour-search keys of [simulation] (issue 3): the structure, how often
// the store is put in cell order, the skin and the cached list.
void read_neighbor_keys(TableReader& r, SceneDesc& s) {
  NeighborDesc& n = s.system.neighbors;
  const std::string m = r.choice("neighbors", std::string(method_name(n.method)), {"grid", "kdtree", "auto"});
  n.method = m == "grid" ? NeighborMethod::Grid : m == "kdtree" ? NeighborMethod::KdTree : NeighborMethod::Auto;
  n.reorder_every = r.integer("reorder_every", n.reorder_every, 0, INT64_MAX);
  n.skin = r.number("neighbor_skin", n.skin, kNonNegative);
  n.verlet_list = r.boolean("verlet_list", n.verlet_list);
  if (n.verlet_list && !(n.skin > 0.0)) r.fail("verlet_list", "a Verlet list needs neighbor_skin > 0");
}

void read_simulation(TableReader r, SceneDesc& s) {
  std::vector<std::string_view> names(integrator_names().begin(), integrator_names().end());
  s.system.dt = r.number("dt", s.system.dt, kPositive);
  s.steps = r.integer("steps", s.steps, 0, INT64_MAX);
  s.system.integrator = r.choice("integrator", s.system.integrator, names);
  s.system.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, INT64_MAX));
  s.system.threads = static_cast<int>(r.integer("threads", 0, 0, 4096));
  if (auto t = r.table("adaptive")) read_adaptive(*t, s.system.integrator_options.adaptive);
  if (auto t = r.table("implicit")) read_implicit(*t, s.system.integrator_options.implicit);
  read_neighbor_keys(r, s);
  r.finish();
}

void read_particles(TableReader r, SceneDesc& s) {
  s.system.uniform_mass = r.number("mass", s.system.uniform_mass, kPositive);
  s.radius = r.maybe_number("radius", kPositive);
  r.finish();
}

void read_output(TableReader r, SceneDesc& s) {
  s.output.diagnostics_every = r.integer("diagnostics_every", s.output.diagnostics_every, 0, INT64_MAX);
  s.output.snapshot_every = r.integer("snapshot_every", s.output.snapshot_every, 0, INT64_MAX);
  s.output.dir = r.string("dir", s.output.dir);
  r.finish();
}

void require_ordered(TableReader& r, std::string_view key, const Vec3& lo, const Vec3& hi) {
  for (int c = 0; c < 3; ++c)
    if (!(lo[c] < hi[c])) r.fail(key, "expected every component of the minimum below the maximum");
}

void read_cull(TableReader r, SceneDesc& s) {
  s.system.cull.bounds_min = r.maybe_vec3("bounds_min");
  s.system.cull.bounds_max = r.maybe_vec3("bounds_max");
  if (s.system.cull.bounds_min.has_value() != s.system.cull.bounds_max.has_value())
    r.fail("bounds_max", "bounds_min and bounds_max must be given together");
  if (s.system.cull.bounds_min) require_ordered(r, "bounds_max", *s.system.cull.bounds_min, *s.system.cull.bounds_max);
  r.finish();
}

BodyDesc read_body(TableReader r) {
  BodyDesc b;
  const auto position = r.maybe_vec3("position");
  if (!position) r.fail("position", "missing required key (expected an array of 3 numbers)");
  b.position = *position;
  b.velocity = r.vec3("velocity", {});
  b.mass = r.maybe_number("mass", kPositive);
  b.radius = r.maybe_number("radius", kPositive);
  b.pinned = r.boolean("pinned", false);
  r.finish();
  return b;
}

SpheroidDesc read_spheroid(TableReader& r, const std::string& prefix, SpheroidDesc d) {
  d.count = r.integer(prefix + "_count", d.count, 0, kMaxCount);
  d.mass = r.number(prefix + "_mass", d.mass, kNonNegative);
  d.scale_radius = r.number(prefix + "_scale", d.scale_radius, kPositive);
  d.truncation = r.number(prefix + "_truncation", d.truncation, kNonNegative);
  d.profile = r.choice(prefix + "_profile", "hernquist", {"hernquist", "plummer"}) == "plummer"
                  ? SpheroidProfile::Plummer
                  : SpheroidProfile::Hernquist;
  if ((d.count > 0) != (d.mass > 0))
    r.fail(prefix + "_mass", "a component needs both a count > 0 and a mass > 0 (or neither)");
  if (d.truncation > 0 && d.truncation <= d.scale_radius)
    r.fail(prefix + "_truncation", "expected 0 (none) or a radius beyond the scale radius");
  return d;
}

DiskGalaxyDesc read_disk_galaxy(TableReader& r) {
  DiskGalaxyDesc d;
  d.disk_count = r.integer("disk_count", d.disk_count, 0, kMaxCount);
  d.disk_mass = r.number("disk_mass", d.disk_mass, kPositive);
  d.scale_length = r.number("scale_length", d.scale_length, kPositive);
  d.scale_height = r.number("scale_height", d.scale_height, kPositive);
  d.dispersion = r.number("dispersion", d.dispersion, kUnitOpen);
  d.disk_truncation = r.number("disk_truncation", d.disk_truncation, Range{1.0, 1e308, false, false});
  d.bulge = read_spheroid(r, "bulge", d.bulge);
  d.halo = read_spheroid(r, "halo", d.halo);
  d.center = r.vec3("center", d.center);
  d.velocity = r.vec3("velocity", d.velocity);
  d.spin = r.vec3("spin", d.spin);
  if (norm(d.spin) == 0.0) r.fail("spin", "expected a non-zero axis");
  if (d.disk_count == 0) r.fail("disk_count", "expected a disk of at least one particle");
  return d;
}

ClothDesc read_cloth(TableReader& r) {
  ClothDesc d;
  d.count = static_cast<int>(r.integer("count", d.count, 2, 40'000));
  d.size = r.number("size", d.size, kPositive);
  d.origin = r.vec3("origin", d.origin);
  d.mass = r.maybe_number("mass", kPositive);
  d.stiffness = r.number("stiffness", d.stiffness, kPositive);
  d.shear_stiffness = r.number("shear_stiffness", d.shear_stiffness, kNonNegative);
  d.bend_stiffness = r.number("bend_stiffness", d.bend_stiffness, kNonNegative);
  d.damping = r.number("damping", d.damping, kNonNegative);
  d.pin_corners = r.boolean("pin_corners", d.pin_corners);
  r.finish();
  return d;
}

GeneratorDesc read_uniform_box(TableReader& r) {
  UniformBoxDesc d;
  d.count = r.integer("count", d.count, 1, kMaxCount);
  d.min = r.vec3("min", d.min);
  d.max = r.vec3("max", d.max);
  d.dimensions = static_cast<int>(r.integer("dimensions", d.dimensions, 2, 3));
  for (int c = 0; c < d.dimensions; ++c)
    if (!(d.min[c] < d.max[c])) r.fail("max", "expected every component of the minimum below the maximum");
  d.speed = r.number("speed", d.speed, kNonNegative);
  d.velocity = r.vec3("velocity", d.velocity);
  r.finish();
  return d;
}

GeneratorDesc read_generator(TableReader r, const SceneDesc& s) {
  const std::string type =
      r.require_choice("type", {"rope", "orbit", "cloth", "plummer", "disk_galaxy", "galaxy_pair", "uniform_box"});
  if (type == "cloth") return read_cloth(r);
  if (type == "uniform_box") return read_uniform_box(r);
  if (type == "plummer") {
    PlummerDesc d;
    d.count = r.integer("count", d.count, 1, kMaxCount);
    d.mass = r.number("mass", d.mass, kPositive);
    d.scale_radius = r.number("scale_radius", d.scale_radius, kPositive);
    d.truncation = r.number("truncation", d.truncation, kNonNegative);
    if (d.truncation > 0 && d.truncation <= 0.1 * d.scale_radius)
      r.fail("truncation", "expected 0 (none) or a radius beyond 0.1 scale radii");
    d.center = r.vec3("center", d.center);
    d.velocity = r.vec3("velocity", d.velocity);
    r.finish();
    return d;
  }
  if (type == "disk_galaxy") {
    DiskGalaxyDesc d = read_disk_galaxy(r);
    r.finish();
    return d;
  }
  if (type == "galaxy_pair") {
    GalaxyPairDesc d;
    d.galaxy = read_disk_galaxy(r);
    d.mass_ratio = r.number("mass_ratio", d.mass_ratio, kPositive);
    d.pericenter = r.number("pericenter", d.pericenter, kPositive);
    d.separation = r.number("separation", d.separation, Range{d.pericenter, 1e308, false, false});
    d.spin2 = r.vec3("spin2", d.spin2);
    if (norm(d.spin2) == 0.0) r.fail("spin2", "expected a non-zero axis");
    r.finish();
    return d;
  }
  if (type == "rope") {
    RopeDesc d;
    d.count = static_cast<int>(r.integer("count", d.count, 2, kMaxCount));
    d.start = r.vec3("start", d.start);
    d.end = r.vec3("end", d.end);
    if (d.start == d.end) r.fail("end", "expected an end point different from start");
    d.mass = r.maybe_number("mass", kPositive);
    d.stiffness = r.number("stiffness", d.stiffness, kPositive);
    d.damping = r.number("damping", d.damping, kNonNegative);
    d.pin_start = r.boolean("pin_start", d.pin_start);
    d.pin_end = r.boolean("pin_end", d.pin_end);
    r.finish();
    return d;
  }
  OrbitDesc d;
  // The orbit follows the scene's attractor unless told otherwise.
  for (const ForceDesc& f : s.forces)
    if (const auto* c = std::get_if<CentralAttractorDesc>(&f)) {
      d.gm = c->gm;
      d.center = c->center;
      break;
    }
  d.semi_major_axis = r.number("semi_major_axis", d.semi_major_axis, kPositive);
  d.eccentricity = r.number("eccentricity", d.eccentricity, kUnitOpen);
  d.gm = r.number("gm", d.gm, kPositive);
  d.center = r.vec3("center", d.center);
  d.mass = r.maybe_number("mass", kPositive);
  r.finish();
  return d;
}

BoidsDesc read_boids(TableReader& r) {
  BoidsDesc d;
  d.radius = r.number("radius", d.radius, kPositive);
  d.separation_radius =
      r.number("separation_radius", std::min(d.separation_radius, d.radius), Range{0.0, d.radius, false, false});
  d.separation = r.number("separation", d.separation, kNonNegative);
  d.alignment = r.number("alignment", d.alignment, kNonNegative);
  d.cohesion = r.number("cohesion", d.cohesion, kNonNegative);
  const double fov = r.number("fov_angle", 180.0, Range{0.0, 180.0, true, false});
  d.fov_cos = fov >= 180.0 ? -1.0 : std::cos(fov * 3.141592653589793 / 180.0);
  d.max_force = r.number("max_force", d.max_force, kPositive);
  d.min_speed = r.number("min_speed", d.min_speed, kNonNegative);
  d.max_speed = r.number("max_speed", d.max_speed, Range{d.min_speed, 1e308, false, false});
  if (d.max_speed <= 0.0) r.fail("max_speed", "expected a number > 0");
  d.topological = static_cast<int>(r.integer("topological", d.topological, 0, 1000));
  d.noise = r.number("noise", d.noise, kUnit);
  d.dimensions = static_cast<int>(r.integer("dimensions", d.dimensions, 2, 3));
  const std::string b = r.choice("boundary", "periodic", {"periodic", "walls", "open"});
  d.boundary = b == "periodic" ? FlockBoundary::Periodic : b == "walls" ? FlockBoundary::Walls : FlockBoundary::Open;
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
  return d;
}

ForceDesc read_force(TableReader r) {
  const std::string type = r.require_choice("type", {"uniform", "drag", "springs", "central", "gravity", "boids"});
  ForceDesc out;
  if (type == "boids") {
    out = read_boids(r);
  } else if (type == "gravity") {
    GravityDesc d;
    d.solver = r.choice("solver", "barnes-hut", {"barnes-hut", "direct"}) == "direct" ? GravitySolver::Direct
                                                                                      : GravitySolver::BarnesHut;
    d.G = r.number("G", d.G, kPositive);
    d.softening = r.number("softening", d.softening, kNonNegative);
    // Above ~1.15 an accepted cell could contain its target (l/theta + delta
    // must exceed the cell's reach sqrt(3)/2 l + delta).
    d.theta = r.number("theta", d.theta, Range{0.0, 1.15, false, false});
    d.leaf_size = static_cast<int>(r.integer("leaf_size", d.leaf_size, 1, 1024));
    d.group_size = static_cast<int>(r.integer("group_size", d.group_size, 1, 4096));
    d.quadrupole = r.boolean("quadrupole", d.quadrupole);
    d.precision = r.choice("precision", "double", {"double", "mixed"}) == "mixed" ? GravityPrecision::Mixed
                                                                                  : GravityPrecision::Double;
    out = d;
  } else if (type == "uniform") {
    UniformFieldDesc d;
    d.g = r.vec3("g", d.g);
    out = d;
  } else if (type == "drag") {
    DragDesc d;
    d.linear = r.number("linear", d.linear, kNonNegative);
    d.quadratic = r.number("quadratic", d.quadratic, kNonNegative);
    out = d;
  } else if (type == "springs") {
    SpringsDesc d;
    d.stiffness = r.require_number("stiffness", kPositive);
    d.damping = r.number("damping", d.damping, kNonNegative);
    d.rest_length = r.maybe_number("rest_length", kNonNegative);
    d.pairs = r.index_pairs("pairs");
    if (d.pairs.empty()) r.fail("pairs", "missing required key (expected a non-empty array of [i, j] index pairs)");
    out = d;
  } else {
    CentralAttractorDesc d;
    d.gm = r.require_number("gm", kPositive);
    d.center = r.vec3("center", d.center);
    d.softening = r.number("softening", d.softening, kNonNegative);
    out = d;
  }
  r.finish();
  return out;
}

ColliderDesc read_collider(TableReader r) {
  const std::string type = r.require_choice("type", {"plane", "box"});
  ColliderDesc out;
  if (type == "plane") {
    PlaneDesc d;
    d.point = r.vec3("point", d.point);
    d.normal = r.vec3("normal", d.normal);
    if (norm(d.normal) == 0.0) r.fail("normal", "expected a non-zero normal");
    d.restitution = r.number("restitution", d.restitution, kUnit);
    d.friction = r.number("friction", d.friction, kNonNegative);
    out = d;
  } else {
    BoxDesc d;
    d.min = r.vec3("min", d.min);
    d.max = r.vec3("max", d.max);
    require_ordered(r, "max", d.min, d.max);
    d.inside = r.boolean("inside", d.inside);
    d.restitution = r.number("restitution", d.restitution, kUnit);
    d.friction = r.number("friction", d.friction, kNonNegative);
    out = d;
  }
  r.finish();
  return out;
}

EmitterDesc read_emitter(TableReader r) {
  EmitterDesc d;
  d.rate = r.require_number("rate", kPositive);
  d.start = r.number("start", d.start, kNonNegative);
  d.stop = r.number("stop", d.stop, Range{d.start, 1e308, true, false});
  const std::string shape = r.choice("shape", "point", {"point", "sphere", "box", "disk"});
  d.shape = shape == "point"    ? EmitShape::Point
            : shape == "sphere" ? EmitShape::Sphere
            : shape == "box"    ? EmitShape::Box
                                : EmitShape::Disk;
  d.center = r.vec3("center", d.center);
  d.radius = r.number("radius", d.radius, kNonNegative);
  d.box_min = r.vec3("box_min", d.box_min);
  d.box_max = r.vec3("box_max", d.box_max);
  if (d.shape == EmitShape::Box) require_ordered(r, "box_max", d.box_min, d.box_max);
  d.direction = r.vec3("direction", d.direction);
  if (norm(d.direction) == 0.0) r.fail("direction", "expected a non-zero direction");
  d.speed = r.number("speed", d.speed, kNonNegative);
  d.speed_spread = r.number("speed_spread", d.speed_spread, Range{0.0, d.speed, false, false});
  d.cone_angle = r.number("cone_angle", d.cone_angle, Range{0.0, 180.0, false, false});
  d.lifetime = r.number("lifetime", d.lifetime, kPositive);
  d.lifetime_spread = r.number("lifetime_spread", d.lifetime_spread, Range{0.0, d.lifetime, false, true});
  d.mass = r.number("mass", d.mass, kNonNegative);
  d.radius_particle = r.number("particle_radius", d.radius_particle, kNonNegative);
  r.finish();
  return d;
}

std::size_t galaxy_count(const DiskGalaxyDesc& d) {
  return static_cast<std::size_t>(d.disk_count + d.bulge.count + d.halo.count);
}

std::size_t generator_count(const GeneratorDesc& g) {
  if (const auto* rope = std::get_if<RopeDesc>(&g)) return static_cast<std::size_t>(rope->count);
  if (const auto* p = std::get_if<PlummerDesc>(&g)) return static_cast<std::size_t>(p->count);
  if (const auto* d = std::get_if<DiskGalaxyDesc>(&g)) return galaxy_count(*d);
  if (const auto* pr = std::get_if<GalaxyPairDesc>(&g)) return 2 * galaxy_count(pr->galaxy);
  if (const auto* cloth = std::get_if<ClothDesc>(&g)) return static_cast<std::size_t>(cloth->count) * cloth->count;
  if (const auto* box = std::get_if<UniformBoxDesc>(&g)) return static_cast<std::size_t>(box->count);
  return 1;
}

void check_spring_pairs(TableReader& root, const SceneDesc& s) {
  std::size_t n = s.bodies.size();
  for (const auto& g : s.generators) n += generator_count(g);
  auto forces = root.tables("forces");
  for (std::size_t k = 0; k < s.forces.size(); ++k) {
    const auto* sp = std::get_if<SpringsDesc>(&s.forces[k]);
    if (!sp) continue;
    for (const auto& p : sp->pairs)
      if (p[0] >= n || p[1] >= n || p[0] == p[1])
        forces[k].fail("pairs", "pair [" + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                                    "] must name two different particles of the " + std::to_string(n) +
                                    " the scene places (indices 0.." + std::to_string(n ? n - 1 : 0) + ")");
  }
}

SceneDesc read_document(const toml::table& doc, const std::string& file) {
  SceneDesc s;
  TableReader root(doc, "", file);
  s.name = root.string("name", s.name);
  if (auto t = root.table("simulation")) read_simulation(*t, s);
  if (auto t = root.table("particles")) read_particles(*t, s);
  if (auto t = root.table("output")) read_output(*t, s);
  if (auto t = root.table("cull")) read_cull(*t, s);
  for (auto& t : root.tables("forces")) s.forces.push_back(read_force(t));
  for (auto& t : root.tables("bodies")) s.bodies.push_back(read_body(t));
  for (auto& t : root.tables("generators")) s.generators.push_back(read_generator(t, s));
  for (auto& t : root.tables("colliders")) s.colliders.push_back(read_collider(t));
  for (auto& t : root.tables("emitters")) s.emitters.push_back(read_emitter(t));
  check_spring_pairs(root, s);
  root.finish();
  return s;
}

toml::table parse_text(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw SceneError(source + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace

SceneDesc parse_scene(std::string_view text, const std::string& source, std::span<const std::string> overrides) {
  toml::table doc = parse_text(text, source);
  for (const std::string& o : overrides) detail::apply_override(doc, o);
  return read_document(doc, source);
}

SceneDesc load_scene(const std::string& path, std::span<const std::string> overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path, overrides);
}

}  // namespace partix

#include "partix/emit/shapes.hpp"

#include <cmath>
#include <numbers>

#include "partix/plugin/registry.hpp"

namespace partix {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

void perpendicular_basis(const Vec3& n, Vec3& u, Vec3& w) {
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  const Vec3 c = cross(n, helper);
  u = c * (1.0 / norm(c));
  w = cross(n, u);
}

Vec3 PointShape::sample(Rng&, const Vec3&) const { return center; }

Vec3 SphereShape::sample(Rng& rng, const Vec3&) const {
  // Direction uniform on the sphere, r ~ u^(1/3).
  const double cz = rng.uniform(-1.0, 1.0), phi = kTwoPi * rng.uniform();
  const double s = std::sqrt(1.0 - cz * cz), r = radius * std::cbrt(rng.uniform());
  return center + Vec3{s * std::cos(phi), s * std::sin(phi), cz} * r;
}

Vec3 BoxShape::sample(Rng& rng, const Vec3&) const {
  return {rng.uniform(min.x, max.x), rng.uniform(min.y, max.y), rng.uniform(min.z, max.z)};
}

Vec3 DiskShape::sample(Rng& rng, const Vec3& axis) const {
  Vec3 u, w;
  perpendicular_basis(axis, u, w);
  const double r = radius * std::sqrt(rng.uniform()), phi = kTwoPi * rng.uniform();
  return center + u * (r * std::cos(phi)) + w * (r * std::sin(phi));
}

}  // namespace partix

// The shapes read their keys from the emitter's own table.
PARTIX_PLUGIN(emit_shapes) {
  using namespace partix;
  const KeyDoc center{"center", "[0, 0, 0]", "length", "point, sphere or disk centre"};
  const KeyDoc radius{"radius", "0", "length", "sphere or disk radius, >= 0"};
  registry.emit_shapes.add(
      {.doc = {.name = "point", .summary = "every particle at `center`", .keys = {center}},
       .read = [](Keys& r) -> EmitShapeDesc { return PointShape{.center = r.vec3("center", {})}; }});
  registry.emit_shapes.add(
      {.doc = {.name = "sphere", .summary = "uniform in the ball of `radius` about `center`", .keys = {center, radius}},
       .read = [](Keys& r) -> EmitShapeDesc {
         return SphereShape{.center = r.vec3("center", {}), .radius = r.number("radius", 0.0, kNonNegative)};
       }});
  registry.emit_shapes.add(
      {.doc = {.name = "box",
               .summary = "uniform in the box from `box_min` to `box_max`",
               .keys = {{"box_min", "[0, 0, 0]", "length", "lower corner"},
                        {"box_max", "[0, 0, 0]", "length", "upper corner, above box_min on every axis"}}},
       .read = [](Keys& r) -> EmitShapeDesc {
         BoxShape d{.min = r.vec3("box_min", {}), .max = r.vec3("box_max", {})};
         r.require_ordered("box_max", d.min, d.max);
         return d;
       }});
  registry.emit_shapes.add({.doc = {.name = "disk",
                                    .summary = "uniform on the disk of `radius` about `center`, normal to `direction`",
                                    .keys = {center, radius}},
                            .read = [](Keys& r) -> EmitShapeDesc {
                              return DiskShape{.center = r.vec3("center", {}),
                                               .radius = r.number("radius", 0.0, kNonNegative)};
                            }});
}

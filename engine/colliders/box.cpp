#include "partix/colliders/box.hpp"

#include <algorithm>

#include "partix/plugin/registry.hpp"

namespace partix {
namespace {

class Box final : public Collider {
 public:
  explicit Box(const BoxDesc& d) : d_(d) {}
  std::string_view name() const override { return BoxDesc::kType; }
  std::string describe() const override {
    return std::string("box ") + (d_.inside ? "container " : "obstacle ") + format_vec3(d_.min) + " to " +
           format_vec3(d_.max) + ", restitution " + format_number(d_.restitution) + ", friction " +
           format_number(d_.friction);
  }
  bool resolve(ColliderParticle& p) const override { return d_.inside ? keep_inside(p) : push_out(p); }

 private:
  // Each face is a plane; a corner contact is two or three face contacts.
  bool keep_inside(ColliderParticle& p) const {
    const double lo[3] = {d_.min.x, d_.min.y, d_.min.z};
    const double hi[3] = {d_.max.x, d_.max.y, d_.max.z};
    bool hit = false;
    for (int c = 0; c < 3; ++c) {
      double n[3] = {0.0, 0.0, 0.0};
      if (p.x[c] < lo[c] + p.r) {
        p.x[c] = lo[c] + p.r;
        n[c] = 1.0;
      } else if (p.x[c] > hi[c] - p.r) {
        p.x[c] = hi[c] - p.r;
        n[c] = -1.0;
      } else {
        continue;
      }
      respond(p, n, d_.restitution, d_.friction);
      hit = true;
    }
    return hit;
  }
  bool push_out(ColliderParticle& p) const {
    const double lo[3] = {d_.min.x, d_.min.y, d_.min.z};
    const double hi[3] = {d_.max.x, d_.max.y, d_.max.z};
    int best = -1;
    double best_depth = 0.0, best_sign = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double below = p.x[c] - (lo[c] - p.r);
      const double above = (hi[c] + p.r) - p.x[c];
      if (below <= 0.0 || above <= 0.0) return false;
      const double depth = std::min(below, above);
      if (best < 0 || depth < best_depth) {
        best = c;
        best_depth = depth;
        best_sign = below < above ? -1.0 : 1.0;
      }
    }
    double n[3] = {0.0, 0.0, 0.0};
    n[best] = best_sign;
    p.x[best] += best_sign * best_depth;
    respond(p, n, d_.restitution, d_.friction);
    return true;
  }

  BoxDesc d_;
};

}  // namespace

std::unique_ptr<Collider> BoxDesc::build() const { return std::make_unique<Box>(*this); }

}  // namespace partix

PARTIX_PLUGIN(collider_box) {
  using namespace partix;
  registry.colliders.add({.doc = {.name = "box",
                                  .summary = "an axis-aligned box: a container (inside = true) or an obstacle",
                                  .keys = {{"min", "[-1, -1, -1]", "length", "lower corner"},
                                           {"max", "[1, 1, 1]", "length", "upper corner, above min on every axis"},
                                           {"inside", "true", "", "true: particles kept inside; false: kept out"},
                                           {"restitution", "0.5", "", "in [0, 1]"},
                                           {"friction", "0", "", "Coulomb coefficient, >= 0"}}},
                          .read = [](Keys& r) -> ColliderDesc {
                            BoxDesc d;
                            d.min = r.vec3("min", d.min);
                            d.max = r.vec3("max", d.max);
                            r.require_ordered("max", d.min, d.max);
                            d.inside = r.boolean("inside", d.inside);
                            d.restitution = r.number("restitution", d.restitution, kUnit);
                            d.friction = r.number("friction", d.friction, kNonNegative);
                            return d;
                          }});
}

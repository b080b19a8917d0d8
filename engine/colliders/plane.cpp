#include "partix/colliders/plane.hpp"

#include "partix/plugin/registry.hpp"

namespace partix {
namespace {

class Plane final : public Collider {
 public:
  explicit Plane(const PlaneDesc& d) : d_(d) {
    const double len = norm(d.normal);
    for (int c = 0; c < 3; ++c) n_[c] = d.normal[c] / len;
  }
  std::string_view name() const override { return PlaneDesc::kType; }
  std::string describe() const override {
    return std::string("plane through ") + format_vec3(d_.point) + ", normal " + format_vec3({n_[0], n_[1], n_[2]}) +
           ", restitution " + format_number(d_.restitution) + ", friction " + format_number(d_.friction);
  }
  bool resolve(ColliderParticle& p) const override {
    const double dist =
        (p.x[0] - d_.point.x) * n_[0] + (p.x[1] - d_.point.y) * n_[1] + (p.x[2] - d_.point.z) * n_[2] - p.r;
    if (dist >= 0.0) return false;
    for (int c = 0; c < 3; ++c) p.x[c] -= dist * n_[c];
    respond(p, n_, d_.restitution, d_.friction);
    return true;
  }

 private:
  PlaneDesc d_;
  double n_[3];
};

}  // namespace

std::unique_ptr<Collider> PlaneDesc::build() const { return std::make_unique<Plane>(*this); }

}  // namespace partix

PARTIX_PLUGIN(collider_plane) {
  using namespace partix;
  registry.colliders.add({.doc = {.name = "plane",
                                  .summary = "an infinite plane; particles stay on the side its normal points to",
                                  .keys = {{"point", "[0, 0, 0]", "length", "a point on the plane"},
                                           {"normal", "[0, 0, 1]", "", "side particles are kept on, non-zero"},
                                           {"restitution", "0.5", "", "normal velocity kept after impact, in [0, 1]"},
                                           {"friction", "0", "", "Coulomb coefficient, >= 0"}}},
                          .read = [](Keys& r) -> ColliderDesc {
                            PlaneDesc d;
                            d.point = r.vec3("point", d.point);
                            d.normal = r.vec3("normal", d.normal);
                            if (norm(d.normal) == 0.0) r.fail("normal", "expected a non-zero normal");
                            d.restitution = r.number("restitution", d.restitution, kUnit);
                            d.friction = r.number("friction", d.friction, kNonNegative);
                            return d;
                          }});
}

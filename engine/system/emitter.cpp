#include "partix/system/emitter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "partix/core/parallel.hpp"
#include "partix/core/rng.hpp"

namespace partix {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec3 sample_velocity(const EmitterDesc& d, const Vec3& axis, Rng& rng) {
  // Uniform over the spherical cap of half-angle cone_angle around axis.
  Vec3 u, w;
  perpendicular_basis(axis, u, w);
  const double cos_max = std::cos(d.cone_angle * std::numbers::pi / 180.0);
  const double ct = 1.0 - rng.uniform() * (1.0 - cos_max);
  const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct)), phi = kTwoPi * rng.uniform();
  const Vec3 dir = axis * ct + u * (st * std::cos(phi)) + w * (st * std::sin(phi));
  const double speed = d.speed + d.speed_spread * rng.uniform(-1.0, 1.0);
  return dir * speed;
}

}  // namespace

std::size_t Emitter::emit(ParticleStore& store, double t, double dt) {
  const double active = std::max(0.0, std::min(t + dt, d_.stop) - std::max(t, d_.start));
  carry_ += d_.rate * active;
  const auto count = static_cast<std::size_t>(std::floor(carry_));
  carry_ -= static_cast<double>(count);
  if (count == 0) return 0;
  const std::size_t first = store.add(count);
  const std::size_t st = store.stride();
  const Vec3 axis = d_.direction * (1.0 / norm(d_.direction));
  double* x = store.vec(Attr::Position);
  double* v = store.vec(Attr::Velocity);
  double* life = store.has(Attr::Lifetime) ? store.scalar(Attr::Lifetime) : nullptr;
  double* mass = store.has(Attr::Mass) ? store.scalar(Attr::Mass) : nullptr;
  double* radius = store.has(Attr::Radius) ? store.scalar(Attr::Radius) : nullptr;
  const std::uint64_t* ids = store.ids();
  parallel_for(count, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::size_t i = first + k;
      Rng rng(seed_, stream_, ids[i]);
      const Vec3 p = d_.shape.sample(rng, axis);
      const Vec3 u = sample_velocity(d_, axis, rng);
      for (int c = 0; c < 3; ++c) {
        x[c * st + i] = p[c];
        v[c * st + i] = u[c];
      }
      if (life) life[i] = d_.lifetime + d_.lifetime_spread * rng.uniform(-1.0, 1.0);
      if (mass) mass[i] = d_.mass > 0.0 ? d_.mass : store.uniform_mass();
      if (radius) radius[i] = d_.radius_particle;
    }
  });
  // Each fill draws from its own stream, keyed by particle id.
  for (std::size_t k = 0; k < d_.set.size(); ++k) {
    const AttributeFill& f = d_.set[k];
    double* out = store.scalar(f.attr);
    const std::uint64_t s = rng_stream(RngDomain::Fill, (stream_ << 8) + k);
    parallel_for(count, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t j = b; j < e; ++j) out[first + j] = f.value(seed_, s, ids[first + j]);
    });
  }
  return count;
}

}  // namespace partix

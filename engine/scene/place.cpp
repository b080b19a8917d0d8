#include <algorithm>

#include "partix/core/particle_store.hpp"
#include "partix/plugin/descs.hpp"
#include "partix/scene/initial_conditions.hpp"

namespace partix {

std::size_t PlaceContext::place(const Vec3& x, const Vec3& v, std::optional<double> mass, std::optional<double> radius,
                                bool pinned) {
  const std::size_t i = store.add(1);
  for (int c = 0; c < 3; ++c) {
    store.component(Attr::Position, c)[i] = x[c];
    store.component(Attr::Velocity, c)[i] = v[c];
  }
  if (store.has(Attr::Mass)) store.scalar(Attr::Mass)[i] = mass.value_or(store.uniform_mass());
  if (store.has(Attr::Radius)) store.scalar(Attr::Radius)[i] = radius.value_or(uniform_radius);
  if (store.has(Attr::Pinned)) store.flags(Attr::Pinned)[i] = pinned ? 1 : 0;
  return i;
}

void place_set(const ParticleSet& set, PlaceContext& c) {
  ParticleStore& st = c.store;
  const std::size_t first = st.add(set.size());
  const std::vector<double>* src[6] = {&set.x, &set.y, &set.z, &set.vx, &set.vy, &set.vz};
  for (int k = 0; k < 3; ++k) {
    std::copy(src[k]->begin(), src[k]->end(), st.component(Attr::Position, k) + first);
    std::copy(src[3 + k]->begin(), src[3 + k]->end(), st.component(Attr::Velocity, k) + first);
  }
  if (st.has(Attr::Mass)) std::copy(set.m.begin(), set.m.end(), st.scalar(Attr::Mass) + first);
  if (st.has(Attr::Radius)) std::fill_n(st.scalar(Attr::Radius) + first, set.size(), c.uniform_radius);
}

}  // namespace partix

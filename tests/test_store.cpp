#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "partix/core/particle_store.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

// Fills every allocated attribute with a value derived from the id, so any
// attribute that loses its particle is detected.
void fill_from_ids(ParticleStore& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double id = static_cast<double>(s.ids()[i]);
    for (Attr a : {Attr::Position, Attr::Velocity, Attr::Acceleration})
      for (int c = 0; c < 3; ++c) s.component(a, c)[i] = id * 10 + c + static_cast<int>(a) * 1000;
    s.scalar(Attr::Mass)[i] = id + 0.5;
    s.scalar(Attr::Radius)[i] = id + 0.25;
    s.flags(Attr::Pinned)[i] = static_cast<std::uint8_t>(s.ids()[i] % 7);
  }
}

void expect_consistent(const ParticleStore& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double id = static_cast<double>(s.ids()[i]);
    for (Attr a : {Attr::Position, Attr::Velocity, Attr::Acceleration})
      for (int c = 0; c < 3; ++c) ASSERT_EQ(s.component(a, c)[i], id * 10 + c + static_cast<int>(a) * 1000);
    ASSERT_EQ(s.scalar(Attr::Mass)[i], id + 0.5);
    ASSERT_EQ(s.scalar(Attr::Radius)[i], id + 0.25);
    ASSERT_EQ(s.flags(Attr::Pinned)[i], s.ids()[i] % 7);
  }
}

ParticleStore make_store(std::size_t n) {
  ParticleStore s;
  s.allocate({Attr::Mass, Attr::Radius, Attr::Pinned});
  s.add(n);
  fill_from_ids(s);
  return s;
}

TEST(Store, AllocatesOnlyWhatIsAsked) {
  ParticleStore s;
  EXPECT_TRUE(s.has(Attr::Position));
  EXPECT_FALSE(s.has(Attr::Mass));
  EXPECT_FALSE(s.has(Attr::Radius));
  EXPECT_EQ(s.bytes_per_particle(), 3u * 24u + 8u);
  s.set_uniform_mass(2.5);
  s.add(3);
  EXPECT_EQ(s.mass(2), 2.5);
  s.allocate(Attr::Radius);
  EXPECT_EQ(s.bytes_per_particle(), 3u * 24u + 16u);
}

TEST(Store, AddGivesFreshIncreasingIdsAndGrowsKeepingData) {
  ParticleStore s = make_store(5);
  for (int round = 0; round < 6; ++round) {
    const std::size_t first = s.add(1000);
    for (std::size_t i = first; i < s.size(); ++i) EXPECT_EQ(s.ids()[i], i);
    fill_from_ids(s);
  }
  expect_consistent(s);
  EXPECT_EQ(s.stride() % 8, 0u);
}

TEST(Store, CompactKeepsOrderAndAttributes) {
  for (std::size_t n : {0u, 1u, 7u, 5000u, 100000u}) {
    ParticleStore s = make_store(n);
    std::vector<std::uint8_t> keep(n);
    std::mt19937 rng(42);
    for (auto& k : keep) k = rng() % 3 != 0;
    const std::size_t kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
    EXPECT_EQ(s.compact(keep), n - kept);
    ASSERT_EQ(s.size(), kept);
    for (std::size_t i = 1; i < s.size(); ++i) ASSERT_LT(s.ids()[i - 1], s.ids()[i]);
    expect_consistent(s);
    // Slots past the end are zero, so new particles start clean.
    for (std::size_t i = s.size(); i < s.stride(); ++i) ASSERT_EQ(s.component(Attr::Position, 2)[i], 0.0);
    const std::size_t first = s.add(3);
    EXPECT_EQ(s.ids()[first], n);
    EXPECT_EQ(s.scalar(Attr::Mass)[first], 0.0);
  }
}

TEST(Store, PermuteMovesEveryAttributeWithItsId) {
  ParticleStore s = make_store(20000);
  std::vector<std::uint32_t> perm(s.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  s.permute(perm);
  for (std::size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s.ids()[i], perm[i]);
  expect_consistent(s);
  EXPECT_EQ(s.find(perm[17]), 17u);
  EXPECT_EQ(s.find(999999), s.size());
}

}  // namespace
}  // namespace partix

namespace partix {
namespace {

TEST(Store, AppendFromArraysAndViews) {
  ParticleStore s;
  s.allocate(Attr::Mass);
  const std::vector<double> x{1, 2, 3}, y{4, 5, 6}, z{7, 8, 9}, vx{0.5, 0, 0}, m{1, 2, 3};
  const std::size_t first = s.append({.x = x, .y = y, .z = z, .vx = vx, .mass = m});
  EXPECT_EQ(first, 0u);
  ASSERT_EQ(s.size(), 3u);
  const AttrView<double> p = s.positions();
  EXPECT_EQ(p(2, 1), 6.0);
  EXPECT_EQ(p.component(2)[0], 7.0);
  EXPECT_EQ(s.velocities()(0, 0), 0.5);
  EXPECT_EQ(s.velocities()(0, 1), 0.0);  // not given: zero
  EXPECT_EQ(s.view<double>(Attr::Mass)(1), 2.0);
  EXPECT_EQ(s.view<std::uint64_t>(Attr::Id)(2), 2u);
  // Writes through a view land in the store.
  s.positions()(0, 0) = -1.0;
  EXPECT_EQ(s.component(Attr::Position, 0)[0], -1.0);
  // A stale view is detectable.
  const std::uint64_t v = p.version();
  s.add(1);
  EXPECT_NE(s.layout_version(), v);
}

TEST(Store, AppendRefusesBadArraysAndChangesNothing) {
  ParticleStore s;
  const std::vector<double> a{1, 2}, b{1}, bad{1, std::nan("")};
  EXPECT_THROW(s.append({.x = a, .y = a, .z = b}), std::invalid_argument);
  EXPECT_THROW(s.append({.x = a, .y = a, .z = bad}), std::invalid_argument);
  EXPECT_THROW(s.append({.x = a, .y = a, .z = a, .mass = a}), std::invalid_argument);  // no mass array
  EXPECT_THROW(s.view<double>(Attr::Radius), std::invalid_argument);
  EXPECT_THROW(s.view<double>(Attr::Id), std::invalid_argument);
  EXPECT_EQ(s.size(), 0u);
  EXPECT_EQ(s.next_id(), 0u);
}

TEST(Store, SystemAddParticlesRunsThem) {
  SystemDesc d;
  d.integrator = "leapfrog";
  d.dt = 0.1;
  System sys(d);
  const std::vector<double> x{0, 1}, zero{0, 0}, vx{1, -1};
  sys.add_particles({.x = x, .y = zero, .z = zero, .vx = vx});
  sys.step();
  EXPECT_DOUBLE_EQ(sys.store().positions()(0, 0), 0.1);
  EXPECT_DOUBLE_EQ(sys.store().positions()(1, 0), 0.9);
}

TEST(Store, ShareKeepsABlockAliveAfterTheStoreLetsItGo) {
  // What a host's zero-copy view holds: growth reallocates every block and
  // a committed step swaps position blocks, yet the shared bytes stay
  // allocated and unchanged, and the layout version tells they are stale.
  ParticleStore s = make_store(10);
  const std::shared_ptr<const void> held = s.share(Attr::Position);
  const auto* old = static_cast<const double*>(held.get());
  ASSERT_EQ(old, s.vec(Attr::Position));
  const std::vector<double> before(old, old + 3 * s.stride());
  const std::uint64_t version = s.layout_version();
  s.add(1000);
  EXPECT_NE(s.vec(Attr::Position), old);
  EXPECT_NE(s.layout_version(), version);
  EXPECT_EQ(std::vector<double>(old, old + before.size()), before);
  EXPECT_EQ(held.use_count(), 1);  // the store holds it no more
  EXPECT_EQ(ParticleStore().share(Attr::Position), nullptr);
}

TEST(Store, StateChangedMakesTheNextStepReevaluate) {
  // A host moves the particles in place between steps. Without
  // state_changed() leapfrog would kick with the accelerations cached from
  // the old positions; with it, the run equals one built from the moved state.
  auto make = [] {
    SystemDesc d;
    d.dt = 0.01;
    return std::make_unique<System>(d);
  };
  struct Spring final : ForceKernel {
    std::string_view name() const override { return "spring"; }
    void accumulate(const ForceState& st, double* a) const override {
      for (int c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < st.n(); ++i) a[c * st.stride() + i] -= st.x[c * st.stride() + i];
    }
  };
  auto moved = make();
  moved->add_kernel(std::make_unique<Spring>());
  const std::vector<double> x{1, 2}, y{0, 1}, z{0, 0};
  moved->add_particles({.x = x, .y = y, .z = z});
  moved->step();
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < 2; ++i) moved->store().component(Attr::Position, c)[i] *= 3.0;
  moved->state_changed();
  const ParticleStore& m = moved->store();
  std::vector<double> mx(m.component(Attr::Position, 0), m.component(Attr::Position, 0) + 2),
      my(m.component(Attr::Position, 1), m.component(Attr::Position, 1) + 2), mz(2, 0.0),
      vx(m.component(Attr::Velocity, 0), m.component(Attr::Velocity, 0) + 2),
      vy(m.component(Attr::Velocity, 1), m.component(Attr::Velocity, 1) + 2);
  auto fresh = make();
  fresh->add_kernel(std::make_unique<Spring>());
  fresh->add_particles({.x = mx, .y = my, .z = mz, .vx = vx, .vy = vy, .vz = mz});
  for (int k = 0; k < 3; ++k) {
    moved->step();
    fresh->step();
  }
  for (int c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(moved->store().component(Attr::Position, c)[i], fresh->store().component(Attr::Position, c)[i]);
      EXPECT_EQ(moved->store().component(Attr::Velocity, c)[i], fresh->store().component(Attr::Velocity, c)[i]);
    }
}

}  // namespace
}  // namespace partix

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

}  // namespace
}  // namespace partix

#pragma once
/// \file
/// Initial-condition generators for self-gravitating systems. Each particle
/// draws from its own counter-based stream (seed, stream, index), so the
/// sample is the same for any thread count. G is the scene's gravity
/// kernel's (1 without one).
#include <cstdint>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// Sampled particles, before they enter a store.
struct ParticleSet {
  std::vector<double> x, y, z, vx, vy, vz, m;
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  void append(const ParticleSet& o);
};

enum class SpheroidProfile : std::uint8_t { Plummer, Hernquist };

/// Plummer sphere, sampled as Aarseth, Henon & Wielen (1974): radii from the
/// cumulative mass, speeds by rejection from the distribution function.
/// Defaults are N-body units (G = M = 1, E = -1/4, virial radius 1).
struct PlummerDesc {
  static constexpr std::string_view kType = "plummer";
  std::int64_t count = 100000;
  double mass = 1.0;                         ///< total mass
  double scale_radius = 0.5890486225480862;  ///< a = 3 pi / 16
  double truncation = 0.0;                   ///< outer radius (0: none)
  Vec3 center{};
  Vec3 velocity{};
  std::size_t particles() const { return static_cast<std::size_t>(count); }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

struct SpheroidDesc {
  std::int64_t count = 0;
  double mass = 0.0;
  double scale_radius = 1.0;
  double truncation = 0.0;  ///< 0: 30 scale radii
  SpheroidProfile profile = SpheroidProfile::Hernquist;
};

/// Exponential disk (sech^2 vertical profile) with an optional bulge and halo
/// as particles. Velocities: disk on circular orbits from the enclosed mass
/// with a Gaussian dispersion; spheroids isotropic from the Jeans equation in
/// the total enclosed mass. Close to equilibrium, not exact.
struct DiskGalaxyDesc {
  static constexpr std::string_view kType = "disk_galaxy";
  std::int64_t disk_count = 100000;
  double disk_mass = 1.0;
  double scale_length = 1.0;      ///< R_d
  double scale_height = 0.1;      ///< z_0 of sech^2(z / z_0)
  double dispersion = 0.1;        ///< radial velocity dispersion / circular speed
  double disk_truncation = 10.0;  ///< outer radius in scale lengths
  SpheroidDesc bulge{
      .count = 0, .mass = 0.0, .scale_radius = 0.2, .truncation = 0.0, .profile = SpheroidProfile::Hernquist};
  SpheroidDesc halo{
      .count = 0, .mass = 0.0, .scale_radius = 3.0, .truncation = 0.0, .profile = SpheroidProfile::Hernquist};
  Vec3 center{};
  Vec3 velocity{};
  Vec3 spin{0.0, 0.0, 1.0};  ///< disk angular momentum direction
  std::size_t particles() const { return static_cast<std::size_t>(disk_count + bulge.count + halo.count); }
  /// The type of each particle (disk, bulge, halo) when it has a disk or a bulge.
  AttrSet attributes() const;
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

/// Two disk galaxies on a parabolic orbit (Toomre & Toomre 1972).
struct GalaxyPairDesc {
  static constexpr std::string_view kType = "galaxy_pair";
  DiskGalaxyDesc galaxy{};    ///< the first; the second is the same scaled by mass_ratio
  double mass_ratio = 1.0;    ///< second / first, masses only
  double pericenter = 1.0;    ///< closest approach of the centres
  double separation = 8.0;    ///< initial distance of the centres
  Vec3 spin2{0.0, 0.0, 1.0};  ///< disk axis of the second galaxy
  std::size_t particles() const { return 2 * galaxy.particles(); }
  AttrSet attributes() const { return galaxy.attributes(); }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

ParticleSet sample_plummer(const PlummerDesc& d, double G, std::uint64_t seed, std::uint64_t stream);
ParticleSet sample_disk_galaxy(const DiskGalaxyDesc& d, double G, std::uint64_t seed, std::uint64_t stream);
ParticleSet sample_galaxy_pair(const GalaxyPairDesc& d, double G, std::uint64_t seed, std::uint64_t stream);

/// Per-particle masses of each generator without sampling (for the mass plan).
std::vector<double> distinct_masses(const DiskGalaxyDesc& d);

/// Appends a sampled set to the store (masses where it has a mass array,
/// the uniform radius where it has radii).
void place_set(const ParticleSet& set, PlaceContext& c);
/// G of the scene's gravity kernel, 1 without one.
double gravity_constant(const SceneDesc& s);

}  // namespace partix

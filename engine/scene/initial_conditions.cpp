#include "partix/scene/initial_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "partix/core/parallel.hpp"
#include "partix/core/rng.hpp"

namespace partix {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec3 isotropic(CounterRng& rng, double r) {
  const double cz = rng.uniform(-1.0, 1.0), phi = kTwoPi * rng.uniform();
  const double s = std::sqrt(1.0 - cz * cz);
  return {r * s * std::cos(phi), r * s * std::sin(phi), r * cz};
}

void set(ParticleSet& p, std::size_t i, const Vec3& x, const Vec3& v, double m) {
  p.x[i] = x.x, p.y[i] = x.y, p.z[i] = x.z;
  p.vx[i] = v.x, p.vy[i] = v.y, p.vz[i] = v.z;
  p.m[i] = m;
}

// Moves the set to its centre-of-mass frame, then to (center, velocity).
// Deterministic sums (fixed blocks), so the shift is thread-independent.
void recentre(ParticleSet& p, const Vec3& center, const Vec3& velocity) {
  const auto s = deterministic_sum<7>(p.size(), [&](std::size_t i, std::array<double, 7>& a) {
    a[0] += p.m[i];
    a[1] += p.m[i] * p.x[i], a[2] += p.m[i] * p.y[i], a[3] += p.m[i] * p.z[i];
    a[4] += p.m[i] * p.vx[i], a[5] += p.m[i] * p.vy[i], a[6] += p.m[i] * p.vz[i];
  });
  if (s[0] <= 0.0) return;
  const Vec3 dx = center - Vec3{s[1], s[2], s[3]} * (1.0 / s[0]);
  const Vec3 dv = velocity - Vec3{s[4], s[5], s[6]} * (1.0 / s[0]);
  parallel_for(p.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      p.x[i] += dx.x, p.y[i] += dx.y, p.z[i] += dx.z;
      p.vx[i] += dv.x, p.vy[i] += dv.y, p.vz[i] += dv.z;
    }
  });
}

// Spheroid profiles with unit mass and scale: enclosed mass fraction,
// its inverse, and density.
double spheroid_mass(SpheroidProfile p, double r) {
  return p == SpheroidProfile::Plummer ? r * r * r / std::pow(1.0 + r * r, 1.5) : r * r / ((1.0 + r) * (1.0 + r));
}
double spheroid_radius(SpheroidProfile p, double u) {
  if (p == SpheroidProfile::Plummer) return 1.0 / std::sqrt(std::pow(u, -2.0 / 3.0) - 1.0);
  const double s = std::sqrt(u);
  return s / (1.0 - s);
}
double spheroid_density(SpheroidProfile p, double r) {
  if (p == SpheroidProfile::Plummer) return 3.0 / (4.0 * std::numbers::pi) * std::pow(1.0 + r * r, -2.5);
  return 1.0 / (2.0 * std::numbers::pi * r * std::pow(1.0 + r, 3));
}

// Total enclosed mass of a particle set as a function of radius about its
// centre (spherical average), from sorted radii.
class EnclosedMass {
 public:
  explicit EnclosedMass(const ParticleSet& p) {
    std::vector<std::pair<double, double>> rm(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      rm[i] = {std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]), p.m[i]};
    std::sort(rm.begin(), rm.end());
    r_.reserve(rm.size()), cum_.reserve(rm.size());
    double c = 0.0;
    for (const auto& [r, m] : rm) r_.push_back(r), cum_.push_back(c += m);
  }
  double operator()(double r) const {
    const auto it = std::upper_bound(r_.begin(), r_.end(), r);
    return it == r_.begin() ? 0.0 : cum_[static_cast<std::size_t>(it - r_.begin()) - 1];
  }

 private:
  std::vector<double> r_, cum_;
};

// Isotropic Jeans dispersion sigma_r(r) of a spheroid in the total mass
// M(r): sigma^2 = (1 / rho) int_r^rmax rho G M(r') / r'^2 dr', tabulated on a
// log grid and integrated inward with the trapezoid rule.
class JeansTable {
 public:
  JeansTable(const SpheroidDesc& s, const EnclosedMass& M, double G, double rmax) {
    const int n = 400;
    const double lo = std::log(1e-4 * s.scale_radius), hi = std::log(rmax);
    lr_.resize(n), s2_.resize(n);
    std::vector<double> f(n);
    for (int k = 0; k < n; ++k) {
      lr_[k] = lo + (hi - lo) * k / (n - 1);
      const double r = std::exp(lr_[k]);
      f[k] = spheroid_density(s.profile, r / s.scale_radius) * G * M(r) / (r * r) * r;  // dr = r dln r
    }
    double acc = 0.0;
    s2_[n - 1] = 0.0;
    for (int k = n - 2; k >= 0; --k) {
      acc += 0.5 * (f[k] + f[k + 1]) * (lr_[k + 1] - lr_[k]);
      s2_[k] = acc / spheroid_density(s.profile, std::exp(lr_[k]) / s.scale_radius);
    }
  }
  double sigma(double r) const {
    const double l = std::log(std::max(r, std::exp(lr_.front())));
    if (l >= lr_.back()) return 0.0;
    const auto k = static_cast<std::size_t>((l - lr_.front()) / (lr_[1] - lr_[0]));
    const double t = (l - lr_[k]) / (lr_[k + 1] - lr_[k]);
    return std::sqrt(std::max(0.0, s2_[k] + t * (s2_[k + 1] - s2_[k])));
  }

 private:
  std::vector<double> lr_, s2_;
};

double spheroid_rmax(const SpheroidDesc& s) { return s.truncation > 0 ? s.truncation : 30.0 * s.scale_radius; }

void place_spheroid(const SpheroidDesc& s, ParticleSet& p, std::size_t first, std::uint64_t seed,
                    std::uint64_t stream) {
  const double fmax = spheroid_mass(s.profile, spheroid_rmax(s) / s.scale_radius);
  const double m = s.mass / static_cast<double>(s.count);
  parallel_for(static_cast<std::size_t>(s.count), 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      CounterRng rng(seed, stream, k);
      const double r = s.scale_radius * spheroid_radius(s.profile, fmax * (1.0 - rng.uniform()) + 1e-300);
      set(p, first + k, isotropic(rng, r), {}, m);
    }
  });
}

// Rotates a vector given in the frame whose z axis is `axis` to world axes.
Vec3 from_axis(const Vec3& v, const Vec3& axis) {
  const Vec3 n = axis * (1.0 / norm(axis));
  const Vec3 helper = std::abs(n.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  Vec3 u = cross(helper, n);
  u = u * (1.0 / norm(u));
  const Vec3 w = cross(n, u);
  if (std::abs(n.z - 1.0) < 1e-15) return v;  // identity for the default axis
  return u * v.x + w * v.y + n * v.z;
}

}  // namespace

void ParticleSet::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &m}) v->resize(n);
}

void ParticleSet::append(const ParticleSet& o) {
  auto cat = [](std::vector<double>& a, const std::vector<double>& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(x, o.x), cat(y, o.y), cat(z, o.z), cat(vx, o.vx), cat(vy, o.vy), cat(vz, o.vz), cat(m, o.m);
}

ParticleSet sample_plummer(const PlummerDesc& d, double G, std::uint64_t seed, std::uint64_t stream) {
  ParticleSet p;
  const auto n = static_cast<std::size_t>(d.count);
  p.resize(n);
  const double a = d.scale_radius, vscale = std::sqrt(G * d.mass / a), m = d.mass / static_cast<double>(n);
  // Truncation: the cumulative-mass variate is drawn below M(r_t) / M.
  const double rt = d.truncation > 0 ? d.truncation / a : 0.0;
  const double umax = rt > 0 ? spheroid_mass(SpheroidProfile::Plummer, rt) : 1.0;
  parallel_for(n, 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      CounterRng rng(seed, stream, i);
      double u;
      do u = umax * rng.uniform();
      while (u <= 0.0);
      const double r = 1.0 / std::sqrt(std::pow(u, -2.0 / 3.0) - 1.0);
      // Speed q v_esc with q from g(q) = q^2 (1 - q^2)^(7/2) (max < 0.1).
      double q, g;
      do {
        q = rng.uniform();
        g = q * q * std::pow(1.0 - q * q, 3.5);
      } while (0.1 * rng.uniform() > g);
      const double vesc = std::sqrt(2.0) * std::pow(1.0 + r * r, -0.25);
      // Position first, then velocity: two draws in one call's arguments
      // would come in an order the compiler picks (GCC and Clang differ).
      const Vec3 x = isotropic(rng, a * r);
      const Vec3 v = isotropic(rng, vscale * q * vesc);
      set(p, i, x, v, m);
    }
  });
  recentre(p, d.center, d.velocity);
  return p;
}

ParticleSet sample_disk_galaxy(const DiskGalaxyDesc& d, double G, std::uint64_t seed, std::uint64_t stream) {
  const auto nd = static_cast<std::size_t>(d.disk_count), nb = static_cast<std::size_t>(d.bulge.count),
             nh = static_cast<std::size_t>(d.halo.count);
  ParticleSet p;
  p.resize(nd + nb + nh);
  const double md = d.disk_mass / static_cast<double>(std::max<std::size_t>(nd, 1));
  parallel_for(nd, 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      CounterRng rng(seed, stream, k);
      // Sigma(R) R dR is a Gamma(2) density: the sum of two exponentials.
      double R;
      do R = -d.scale_length * std::log((1.0 - rng.uniform()) * (1.0 - rng.uniform()));
      while (R > d.disk_truncation * d.scale_length);
      const double phi = kTwoPi * rng.uniform();
      const double z = d.scale_height * std::atanh(rng.uniform(-1.0, 1.0) * (1.0 - 1e-12));
      set(p, k, {R * std::cos(phi), R * std::sin(phi), z}, {}, md);
    }
  });
  if (nb) place_spheroid(d.bulge, p, nd, seed, stream + 1);
  if (nh) place_spheroid(d.halo, p, nd + nb, seed, stream + 2);

  const EnclosedMass M(p);
  parallel_for(nd, 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      CounterRng rng(seed, stream + 3, k);
      const double R = std::hypot(p.x[k], p.y[k]);
      const double r = std::sqrt(R * R + p.z[k] * p.z[k]);
      const double vc = r > 0 ? std::sqrt(G * M(r) / r) : 0.0;
      // Epicyclic ratios of a flat rotation curve: sigma_phi = sigma_R / sqrt 2,
      // and a thin disk's sigma_z about half of sigma_R.
      const double sR = d.dispersion * vc;
      const double vphi = std::sqrt(std::max(0.0, vc * vc - sR * sR)) + sR / std::sqrt(2.0) * rng.normal();
      const double vR = sR * rng.normal(), vz = 0.5 * sR * rng.normal();
      const double c = R > 0 ? p.x[k] / R : 1.0, s = R > 0 ? p.y[k] / R : 0.0;
      p.vx[k] = vR * c - vphi * s, p.vy[k] = vR * s + vphi * c, p.vz[k] = vz;
    }
  });
  for (int comp = 0; comp < 2; ++comp) {
    const SpheroidDesc& sd = comp == 0 ? d.bulge : d.halo;
    const std::size_t first = comp == 0 ? nd : nd + nb, count = comp == 0 ? nb : nh;
    if (!count) continue;
    const JeansTable jeans(sd, M, G, spheroid_rmax(sd));
    parallel_for(count, 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const std::size_t i = first + k;
        CounterRng rng(seed, stream + 4 + comp, k);
        const double sig = jeans.sigma(std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]));
        p.vx[i] = sig * rng.normal(), p.vy[i] = sig * rng.normal(), p.vz[i] = sig * rng.normal();
      }
    });
  }
  // Orient the disk along its spin axis.
  parallel_for(p.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Vec3 x = from_axis({p.x[i], p.y[i], p.z[i]}, d.spin), v = from_axis({p.vx[i], p.vy[i], p.vz[i]}, d.spin);
      p.x[i] = x.x, p.y[i] = x.y, p.z[i] = x.z, p.vx[i] = v.x, p.vy[i] = v.y, p.vz[i] = v.z;
    }
  });
  recentre(p, d.center, d.velocity);
  return p;
}

ParticleSet sample_galaxy_pair(const GalaxyPairDesc& d, double G, std::uint64_t seed, std::uint64_t stream) {
  DiskGalaxyDesc g1 = d.galaxy, g2 = d.galaxy;
  g2.disk_mass *= d.mass_ratio, g2.bulge.mass *= d.mass_ratio, g2.halo.mass *= d.mass_ratio;
  g2.spin = d.spin2;
  const double m1 = g1.disk_mass + g1.bulge.mass + g1.halo.mass, m2 = m1 * d.mass_ratio;
  // Parabolic relative orbit in the x-y plane, pericentre on +x: with
  // p = 2q, r = p / (1 + cos f) and v = sqrt(mu / p) (-sin f, 1 + cos f).
  const double q = d.pericenter, mu = G * (m1 + m2);
  const double f = -std::acos(std::clamp(2.0 * q / d.separation - 1.0, -1.0, 1.0));
  const double r = 2.0 * q / (1.0 + std::cos(f));
  const Vec3 rel{r * std::cos(f), r * std::sin(f), 0.0};
  const Vec3 vrel = Vec3{-std::sin(f), 1.0 + std::cos(f), 0.0} * std::sqrt(mu / (2.0 * q));
  const double w1 = m2 / (m1 + m2), w2 = m1 / (m1 + m2);
  g1.center = d.galaxy.center - rel * w1, g1.velocity = d.galaxy.velocity - vrel * w1;
  g2.center = d.galaxy.center + rel * w2, g2.velocity = d.galaxy.velocity + vrel * w2;
  ParticleSet p = sample_disk_galaxy(g1, G, seed, stream);
  p.append(sample_disk_galaxy(g2, G, seed, stream + 16));
  return p;
}

std::vector<double> distinct_masses(const DiskGalaxyDesc& d) {
  std::vector<double> out;
  if (d.disk_count) out.push_back(d.disk_mass / static_cast<double>(d.disk_count));
  if (d.bulge.count) out.push_back(d.bulge.mass / static_cast<double>(d.bulge.count));
  if (d.halo.count) out.push_back(d.halo.mass / static_cast<double>(d.halo.count));
  return out;
}

}  // namespace partix

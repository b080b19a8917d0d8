#include "partix/forces/pbf.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "partix/core/parallel.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/spatial/neighbors.hpp"
#include "partix/spatial/uniform_grid.hpp"
#include "partix/system/collider.hpp"
#include "partix/system/profile.hpp"

namespace partix {
namespace {

constexpr double kPi = std::numbers::pi;

// Masses as one lookup: the store's per-particle array or its uniform mass.
struct Masses {
  const double* m;
  double uniform;
  explicit Masses(const ParticleStore& s)
      : m(s.has(Attr::Mass) ? s.scalar(Attr::Mass) : nullptr), uniform(s.uniform_mass()) {}
  double operator[](std::size_t i) const { return m ? m[i] : uniform; }
};

}  // namespace

Pbf::Pbf(const PbfDesc& d, double spacing) : d_(d) {
  const double h = d.smoothing_length;
  if (!(h > 0.0) || !std::isfinite(h)) throw std::invalid_argument("pbf: smoothing_length must be > 0");
  if (!(d.rest_density > 0.0)) throw std::invalid_argument("pbf: rest_density must be > 0");
  if (d.iterations < 1) throw std::invalid_argument("pbf: iterations must be >= 1");
  if (!(d.relaxation > 0.0)) throw std::invalid_argument("pbf: relaxation must be > 0");
  if (!(d.artificial_pressure_radius > 0.0 && d.artificial_pressure_radius < 1.0))
    throw std::invalid_argument("pbf: artificial_pressure_radius must be in (0, 1)");
  rho_target_ = d.rest_density * (spacing > 0.0 ? lattice_factor(spacing, h) : 1.0);
  h2_ = h * h;
  const double dq = d.artificial_pressure_radius * h;
  w_dq_ = poly6(dq * dq, h);
  const double stiffness = lattice_gradient_norm(spacing > 0.0 ? spacing : 0.5 * h, h);
  epsilon_ = d.relaxation * stiffness;
  // lambda = -C / (stiffness + epsilon) for a compression C.
  s_corr_scale_ = d.artificial_pressure / (stiffness + epsilon_);
}

double Pbf::poly6(double r2, double h) {
  const double h2 = h * h;
  if (r2 >= h2) return 0.0;
  const double u = h2 - r2;
  return 315.0 / (64.0 * kPi * std::pow(h, 9)) * u * u * u;
}

double Pbf::spiky_gradient_factor(double r, double h) {
  if (r >= h || r <= 0.0) return 0.0;
  const double u = h - r;
  return -45.0 / (kPi * std::pow(h, 6)) * u * u / r;
}

double Pbf::lattice_factor(double spacing, double h) {
  const int reach = static_cast<int>(std::ceil(h / spacing));
  double sum = 0.0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -reach; k <= reach; ++k) {
        const double r2 = spacing * spacing * static_cast<double>(i * i + j * j + k * k);
        sum += poly6(r2, h);
      }
  return sum * spacing * spacing * spacing;
}

double Pbf::lattice_gradient_norm(double spacing, double h) {
  const int reach = static_cast<int>(std::ceil(h / spacing));
  const double volume = spacing * spacing * spacing / lattice_factor(spacing, h);
  double sum = 0.0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -reach; k <= reach; ++k) {
        const double r = spacing * std::sqrt(static_cast<double>(i * i + j * j + k * k));
        const double g = volume * spiky_gradient_factor(r, h) * r;
        sum += g * g;
      }
  return sum;
}

KernelNeeds Pbf::needs() const {
  KernelNeeds n;
  n.spatial = Spatial::Grid;
  n.neighbors.radius = d_.smoothing_length;
  return n;
}

std::string Pbf::describe() const {
  char buf[320];
  std::snprintf(
      buf, sizeof buf,
      "pbf: Position Based Fluids, h %g, rest density %g (SPH target %g), %d Jacobi iterations, relaxation %g, "
      "%s, s_corr k %g at %g h (n %d), XSPH c %g, vorticity %g",
      d_.smoothing_length, d_.rest_density, rho_target_, d_.iterations, d_.relaxation,
      d_.unilateral ? "compression only" : "two-sided", d_.artificial_pressure, d_.artificial_pressure_radius,
      d_.artificial_pressure_exponent, d_.xsph_viscosity, d_.vorticity);
  return buf;
}

void Pbf::densities(const ParticleStore& store, const PointsView& p, const UniformGrid& grid,
                    std::vector<double>& rho) const {
  const std::size_t n = p.n;
  const Masses m(store);
  const double h = d_.smoothing_length, h2 = h2_, c_poly = poly6(0.0, h) / (h2 * h2 * h2);
  rho.assign(n, 0.0);
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double r = m[i] * c_poly * h2 * h2 * h2;
      grid.for_each_neighbor(p, i, h, [&](std::size_t j, double, double, double, double d2) {
        if (d2 >= h2) return;
        const double u = h2 - d2;
        r += m[j] * c_poly * u * u * u;
      });
      rho[i] = r;
    }
  });
}

std::size_t Pbf::bytes() const {
  return 4 * (start_.capacity() + list_.capacity()) +
         8 * (lambda_.capacity() + dx_.capacity() + x_star_.capacity() + omega_.capacity() + dv_.capacity());
}

void Pbf::project(const ProjectionState& s) const {
  ParticleStore& store = s.store;
  const std::size_t n = store.size(), st = store.stride();
  if (n == 0 || !s.neighbors || !(s.dt > 0.0)) return;
  double* x = store.vec(Attr::Position);
  double* v = store.vec(Attr::Velocity);
  const Masses m(store);
  const std::uint8_t* pinned = store.has(Attr::Pinned) ? store.flags(Attr::Pinned) : nullptr;
  const double* radius = store.has(Attr::Radius) ? store.scalar(Attr::Radius) : nullptr;
  const double h = d_.smoothing_length, h2 = h2_, inv_rho0 = 1.0 / rho_target_;
  const double c_poly = 315.0 / (64.0 * kPi * std::pow(h, 9)), c_spiky = -45.0 / (kPi * std::pow(h, 6));
  const double w0 = c_poly * h2 * h2 * h2;
  const double s_corr_scale = s_corr_scale_;

  // Neighbours of x*, once per step, as index lists (CSR): the iterations
  // then walk a list instead of the grid's 27 cells.
  Profile quiet;
  Profile& prof = s.profile ? *s.profile : quiet;
  std::optional<ScopedTimer> phase(std::in_place, prof, "pbf_neighbours");
  const PointsView p{x, st, n};
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<std::vector<std::uint32_t>> parts(blocks);
  start_.assign(n + 1, 0);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::vector<std::uint32_t>& out = parts[b];
      const std::size_t i1 = std::min(n, (b + 1) * kReduceBlock);
      for (std::size_t i = b * kReduceBlock; i < i1; ++i) {
        const std::size_t before = out.size();
        s.neighbors->for_each(p, i, h, [&](std::size_t j, double, double, double, double) {
          out.push_back(static_cast<std::uint32_t>(j));
        });
        start_[i + 1] = static_cast<std::uint32_t>(out.size() - before);
      }
    }
  });
  std::uint64_t pairs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    pairs += start_[i + 1];
    if (pairs > UINT32_MAX)
      throw std::length_error("pbf: more than 2^32 neighbour pairs (" + std::to_string(n) +
                              " particles): too many for the kernel's 32-bit lists");
    start_[i + 1] = static_cast<std::uint32_t>(pairs);
  }
  list_.resize(start_[n]);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
      std::copy(parts[b].begin(), parts[b].end(), list_.begin() + start_[b * kReduceBlock]);
  });

  phase.emplace(prof, "pbf_constraint");
  x_star_.resize(3 * n);
  lambda_.resize(n);
  dx_.resize(3 * n);
  for (int c = 0; c < 3; ++c) std::copy(x + c * st, x + c * st + n, x_star_.begin() + c * n);
  auto pos = [&](std::size_t i) { return Vec3{x[i], x[st + i], x[2 * st + i]}; };
  // Coincident particles (two generators overlapping, a point emitter)
  // have no direction between them, and the gradient would leave them
  // stacked: they part along x, the lower id toward -x, as a pair a
  // hair apart would (the gradient's limit at r -> 0 has a finite length).
  const std::uint64_t* ids = store.ids();
  const double hair = 1e-9 * h;
  auto apart = [&](std::size_t i, std::size_t j, double& dx, double& dy, double& dz, double& r2) {
    dx = ids[i] < ids[j] ? -hair : hair;
    dy = dz = 0.0;
    r2 = hair * hair;
  };

  for (int it = 0; it < d_.iterations; ++it) {
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const Vec3 xi = pos(i);
        double rho = m[i] * w0, gx = 0.0, gy = 0.0, gz = 0.0, sum2 = 0.0;
        for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
          const std::size_t j = list_[k];
          double dx = xi.x - x[j], dy = xi.y - x[st + j], dz = xi.z - x[2 * st + j];
          double r2 = (dx * dx + dy * dy) + dz * dz;
          if (r2 >= h2) continue;
          const double u = h2 - r2;
          rho += m[j] * c_poly * u * u * u;
          if (r2 <= 0.0) apart(i, j, dx, dy, dz, r2);
          const double r = std::sqrt(r2), w = h - r;
          const double g = m[j] * inv_rho0 * c_spiky * w * w / r;
          gx += g * dx;
          gy += g * dy;
          gz += g * dz;
          if (!(pinned && pinned[j])) sum2 += g * g * r2;  // a pinned neighbour does not move
        }
        double c = rho * inv_rho0 - 1.0;
        if (d_.unilateral) c = std::max(c, 0.0);
        lambda_[i] = -c / (sum2 + (gx * gx + gy * gy + gz * gz) + epsilon_);
      }
    });
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const Vec3 xi = pos(i);
        const double li = lambda_[i];
        double ax = 0.0, ay = 0.0, az = 0.0;
        for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
          const std::size_t j = list_[k];
          double dx = xi.x - x[j], dy = xi.y - x[st + j], dz = xi.z - x[2 * st + j];
          double r2 = (dx * dx + dy * dy) + dz * dz;
          if (r2 >= h2) continue;
          if (r2 <= 0.0) apart(i, j, dx, dy, dz, r2);
          double corr = 0.0;
          if (d_.artificial_pressure > 0.0) {
            const double u = h2 - r2;
            const double ratio = c_poly * u * u * u / w_dq_;
            double pw = 1.0;
            for (int q = 0; q < d_.artificial_pressure_exponent; ++q) pw *= ratio;
            corr = -s_corr_scale * pw;
          }
          const double r = std::sqrt(r2), w = h - r;
          const double f = m[j] * (li + lambda_[j] + corr) * c_spiky * w * w / r;
          ax += f * dx;
          ay += f * dy;
          az += f * dz;
        }
        dx_[i] = ax * inv_rho0;
        dx_[n + i] = ay * inv_rho0;
        dx_[2 * n + i] = az * inv_rho0;
      }
    });
    // Jacobi: every correction is computed from the same positions, then
    // all are applied, with the colliders' push-out (their velocity
    // response waits for the collide phase, after the velocity update).
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        if (pinned && pinned[i]) continue;
        ColliderParticle cp{{x[i] + dx_[i], x[st + i] + dx_[n + i], x[2 * st + i] + dx_[2 * n + i]},
                            {v[i], v[st + i], v[2 * st + i]},
                            radius ? radius[i] : 0.0};
        for (const auto& col : s.colliders) col->resolve(cp);
        for (int c = 0; c < 3; ++c) x[c * st + i] = cp.x[c];
      }
    });
  }

  // v = (x - x_0) / dt, with x* - x_0 = dt v* already in v*. A step
  // shortened to land on an output time would turn the last step's
  // residual compression into a velocity of order 1/dt: the correction is
  // spread over the nominal step instead.
  const double inv_dt = 1.0 / std::max(s.dt, s.dt_nominal);
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = b; i < e; ++i) v[c * st + i] += (x[c * st + i] - x_star_[c * n + i]) * inv_dt;
  });

  if (d_.xsph_viscosity <= 0.0 && d_.vorticity <= 0.0) return;
  phase.emplace(prof, "pbf_viscosity");
  const bool vort = d_.vorticity > 0.0;
  dv_.assign(3 * n, 0.0);
  if (vort) omega_.resize(3 * n);
  // Both read the velocities of the step (Jacobi): XSPH's average of the
  // neighbours' relative velocities, and the vorticity
  // omega_i = sum_j V_j (v_j - v_i) x grad_j W_ij (grad_j W_ij = -grad W(x_i - x_j)).
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Vec3 xi = pos(i);
      const double vix = v[i], viy = v[st + i], viz = v[2 * st + i];
      double sx = 0.0, sy = 0.0, sz = 0.0, ox = 0.0, oy = 0.0, oz = 0.0;
      for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
        const std::size_t j = list_[k];
        const double dx = xi.x - x[j], dy = xi.y - x[st + j], dz = xi.z - x[2 * st + j];
        const double r2 = (dx * dx + dy * dy) + dz * dz;
        if (r2 >= h2) continue;
        const double vol = m[j] * inv_rho0;
        const double ux = v[j] - vix, uy = v[st + j] - viy, uz = v[2 * st + j] - viz;
        const double u = h2 - r2, w = vol * c_poly * u * u * u;
        sx += w * ux;
        sy += w * uy;
        sz += w * uz;
        if (!vort || r2 <= 0.0) continue;
        const double r = std::sqrt(r2), q = h - r;
        const double g = -vol * c_spiky * q * q / r;  // grad_j W = g d
        const double gx = g * dx, gy = g * dy, gz = g * dz;
        ox += uy * gz - uz * gy;
        oy += uz * gx - ux * gz;
        oz += ux * gy - uy * gx;
      }
      dv_[i] = d_.xsph_viscosity * sx;
      dv_[n + i] = d_.xsph_viscosity * sy;
      dv_[2 * n + i] = d_.xsph_viscosity * sz;
      if (vort) {
        omega_[i] = ox;
        omega_[n + i] = oy;
        omega_[2 * n + i] = oz;
      }
    }
  });
  if (vort) {
    // Confinement pushes toward higher |omega|: N = eta / |eta| with
    // eta = grad |omega| (the difference form, zero in a uniform field),
    // f = epsilon (N x omega).
    auto mag = [&](std::size_t j) {
      return std::sqrt(omega_[j] * omega_[j] + omega_[n + j] * omega_[n + j] + omega_[2 * n + j] * omega_[2 * n + j]);
    };
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const Vec3 xi = pos(i);
        const double wi = mag(i);
        double ex = 0.0, ey = 0.0, ez = 0.0;
        for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
          const std::size_t j = list_[k];
          const double dx = xi.x - x[j], dy = xi.y - x[st + j], dz = xi.z - x[2 * st + j];
          const double r2 = (dx * dx + dy * dy) + dz * dz;
          if (r2 >= h2 || r2 <= 0.0) continue;
          const double r = std::sqrt(r2), q = h - r;
          const double g = m[j] * inv_rho0 * (mag(j) - wi) * c_spiky * q * q / r;
          ex += g * dx;
          ey += g * dy;
          ez += g * dz;
        }
        const double len = std::sqrt(ex * ex + ey * ey + ez * ez);
        if (!(len > 0.0)) continue;
        const double nx = ex / len, ny = ey / len, nz = ez / len;
        const double wx = omega_[i], wy = omega_[n + i], wz = omega_[2 * n + i];
        const double k = d_.vorticity * s.dt;
        dv_[i] += k * (ny * wz - nz * wy);
        dv_[n + i] += k * (nz * wx - nx * wz);
        dv_[2 * n + i] += k * (nx * wy - ny * wx);
      }
    });
  }
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = b; i < e; ++i)
        if (!(pinned && pinned[i])) v[c * st + i] += dv_[c * n + i];
  });
}

void Pbf::measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const {
  double mean = 0.0, worst = 0.0;
  if (s.n() > 0) {
    // A grid of these positions: the system's was built for the predicted
    // ones, and the projection moved particles since.
    UniformGrid grid;
    grid.build(s.points(), d_.smoothing_length);
    std::vector<double> rho;
    densities(s.store, s.points(), grid, rho);
    const double inv = 1.0 / rho_target_;
    mean = deterministic_sum(s.n(), [&](std::size_t i) { return std::max(rho[i] * inv - 1.0, 0.0); }) /
           static_cast<double>(s.n());
    for (double r : rho) worst = std::max(worst, r * inv - 1.0);
  }
  out.emplace_back("density_error_mean", mean);
  out.emplace_back("density_error_max", worst);
  out.emplace_back("pbf_iterations", d_.iterations);
}

}  // namespace partix

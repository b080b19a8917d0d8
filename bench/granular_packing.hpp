#pragma once
// The benchmark packing, shared by bench_granular and the LAMMPS input
// (bench/lammps/): monodisperse spheres of diameter 1 on a body-centred
// cubic lattice in a periodic cube, nearest neighbours at 0.995 diameters
// and each centre moved at random by up to 0.01, so that about seven of the
// eight nearest neighbours overlap (packing fraction about 0.7), with small
// random velocities so that contacts keep changing. Hooke contacts with
// history, friction 0.5, restitution 0.5 (LAMMPS gran/hooke/history, fix
// nve/sphere).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "partix/core/rng.hpp"
#include "partix/partix_scene.hpp"

namespace partix::bench {

struct Packing {
  long cells = 0;  // BCC cells per side (2 cells^3 spheres)
  double a = 0.0;  // lattice constant
  std::vector<double> x, y, z, vx, vy, vz;
  double box() const { return a * static_cast<double>(cells); }
};

inline constexpr double kPackingStiffness = 2e5;  // k_n, with m = 1, d = 1
inline constexpr double kPackingDt = 1e-4;        // t_c = pi sqrt(m* / k) = 5e-3: 50 steps a contact

inline Packing bcc_packing(long n_target) {
  Packing p;
  p.cells = std::max(2L, static_cast<long>(std::lround(std::cbrt(static_cast<double>(n_target) / 2.0))));
  p.a = 0.995 * 2.0 / std::sqrt(3.0);
  CounterRng rng(7, 0, 0);
  for (long k = 0; k < p.cells; ++k)
    for (long j = 0; j < p.cells; ++j)
      for (long i = 0; i < p.cells; ++i)
        for (int b = 0; b < 2; ++b) {
          const double o = b ? 0.5 * p.a : 0.0;
          p.x.push_back(static_cast<double>(i) * p.a + o + rng.uniform(-0.005, 0.005));
          p.y.push_back(static_cast<double>(j) * p.a + o + rng.uniform(-0.005, 0.005));
          p.z.push_back(static_cast<double>(k) * p.a + o + rng.uniform(-0.005, 0.005));
          p.vx.push_back(rng.uniform(-0.01, 0.01));
          p.vy.push_back(rng.uniform(-0.01, 0.01));
          p.vz.push_back(rng.uniform(-0.01, 0.01));
        }
  return p;
}

inline std::unique_ptr<System> packing_system(const Packing& p, int threads) {
  SystemDesc d;
  d.dt = kPackingDt;
  d.integrator = "leapfrog";
  d.attributes = {Attr::Radius};
  d.neighbors.skin = 0.1;
  d.neighbors.verlet_list = true;
  d.rollback = false;
  d.threads = threads;
  auto sys = std::make_unique<System>(d);
  std::vector<double> r(p.x.size(), 0.5);
  sys->add_particles({.x = p.x, .y = p.y, .z = p.z, .vx = p.vx, .vy = p.vy, .vz = p.vz, .radius = r});
  GranularDesc g{.stiffness = kPackingStiffness, .restitution = 0.5, .friction = 0.5};
  g.periodic = {{0, 0, 0}, {p.box(), p.box(), p.box()}, {true, true, true}};
  sys->add_kernel(std::make_unique<Granular>(g, 0.5));
  return sys;
}

// The same packing as a LAMMPS data file (atom_style sphere: id type
// diameter density x y z; velocities after).
inline void write_lammps_data(const Packing& p, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  const double density = 6.0 / 3.141592653589793;  // mass 1 for diameter 1
  std::fprintf(f, "partix benchmark packing\n\n%zu atoms\n1 atom types\n\n", p.x.size());
  std::fprintf(f, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n\nAtoms # sphere\n\n", p.box(), p.box(), p.box());
  for (std::size_t i = 0; i < p.x.size(); ++i)
    std::fprintf(f, "%zu 1 1 %.17g %.17g %.17g %.17g\n", i + 1, density, p.x[i], p.y[i], p.z[i]);
  std::fprintf(f, "\nVelocities\n\n");
  for (std::size_t i = 0; i < p.x.size(); ++i)
    std::fprintf(f, "%zu %.17g %.17g %.17g 0 0 0\n", i + 1, p.vx[i], p.vy[i], p.vz[i]);
  std::fclose(f);
}

}  // namespace partix::bench

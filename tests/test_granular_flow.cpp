// Granular flow against the classic experiments: Beverloo's law for the
// discharge of a silo through an orifice (fitted from six widths), and the
// angle of repose of a pile rising with friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "partix/forces/granular.hpp"
#include "partix/partix_scene.hpp"
#include "partix/scene/grain_lattice.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

constexpr double kMm = 1e-3;
constexpr double kG = 9.81;
constexpr double kD = 1e-3;  // the mean diameter: radii uniform in [0.45, 0.55] mm

// Beverloo: W = C rho_b sqrt(g) (D - k d)^(5/2) for a circular orifice of
// diameter D, C about 0.58 and k about 1.4 (Beverloo, Leniger and van de
// Velde 1961; Nedderman 1992). A square orifice of side D has the same
// hydraulic diameter and 4/pi times the area: C here is the square's
// coefficient times pi/4.
constexpr double kBeverlooC = 0.58, kBeverlooK = 1.4;
double beverloo(double D, double d, double bulk, double C, double k) {
  return C * 4 / std::numbers::pi * bulk * std::sqrt(kG) * std::pow(D - k * d, 2.5);
}
// The mean grain's mass: radii uniform in [0.45, 0.55] mm, 2500 kg/m^3,
// <r^3> = (0.55^4 - 0.45^4) / (4 * 0.1) mm^3.
constexpr double kGrainMass = 2500.0 * 4.0 / 3.0 * std::numbers::pi * 0.12625e-9;

// scenes/silo.toml's geometry for an orifice of side D: a periodic cell
// D + 10 mm wide, the floor's four plates around the orifice, and the gate
// under it, which slides along x at gate_speed and clears the orifice's first
// edge at t_open.
struct SiloGeometry {
  double D, cell, t_open, gate_speed = 0.5;
};

constexpr double kOpen = 0.06;  // the tests' gate opens sooner than the scene's

std::vector<GranularWall> silo_walls(const SiloGeometry& g) {
  const double a = (g.cell - g.D) / 2, b = (g.cell + g.D) / 2, lo = -kMm, hi = g.cell + kMm;
  auto plate = [](Vec3 min, Vec3 max) {
    return GranularWall{.kind = GranularWall::Kind::Box, .min = min, .max = max, .inside = false};
  };
  std::vector<GranularWall> w{plate({lo, lo, -2 * kMm}, {a, hi, 0.0}), plate({b, lo, -2 * kMm}, {hi, hi, 0.0}),
                              plate({a, lo, -2 * kMm}, {b, a, 0.0}), plate({a, b, -2 * kMm}, {b, hi, 0.0})};
  GranularWall gate = plate({a - g.gate_speed * g.t_open, a - kMm, -2 * kMm}, {b + kMm / 2, b + kMm, -0.2 * kMm});
  gate.velocity = {g.gate_speed, 0.0, 0.0};
  w.push_back(gate);
  return w;
}

bool same(const Vec3& p, const Vec3& q) {
  return std::abs(p.x - q.x) + std::abs(p.y - q.y) + std::abs(p.z - q.z) < 1e-12;
}

// The size of a run: the orifice, the cell's margin around it, the grains
// timed through it, and the height (1.5 D + 3 mm in full) that the packing
// keeps after they have left (Beverloo's rate does not depend on the height
// above about one width).
struct SiloRun {
  double D;
  double margin = 10 * kMm;
  std::int64_t grains_to_pass = 800;
  double height_per_width = 1.5, height_extra = 3 * kMm;
};

// The shipped scene, reshaped for an orifice of side D. The scene's own
// walls are checked against silo_walls first, so the test and the file
// describe the same silo.
SceneDesc silo_scene(const SiloRun& run) {
  const double D = run.D;
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/silo.toml");
  auto& gran = *s.forces.at(1).get_if<GranularDesc>();
  const auto shipped = silo_walls({.D = 8 * kMm, .cell = 18 * kMm, .t_open = 0.08});
  EXPECT_EQ(gran.walls.size(), shipped.size());
  for (std::size_t k = 0; k < std::min(shipped.size(), gran.walls.size()); ++k) {
    EXPECT_TRUE(same(gran.walls[k].min, shipped[k].min) && same(gran.walls[k].max, shipped[k].max) &&
                same(gran.walls[k].velocity, shipped[k].velocity))
        << "wall " << k;
  }
  const SiloGeometry g{.D = D, .cell = D + run.margin, .t_open = kOpen};
  gran.walls = silo_walls(g);
  gran.periodic.hi.x = gran.periodic.hi.y = g.cell;
  auto& lattice = *s.generators.at(0).get_if<GrainLatticeDesc>();
  const auto n = static_cast<std::int64_t>(g.cell / (1.12 * kMm));
  lattice.spacing = g.cell / static_cast<double>(n);
  lattice.min.x = lattice.min.y = lattice.spacing / 2;
  // Enough grains for the height after grains_to_pass and those of the
  // start (the gate's sweep and 20 ms, at the textbook rate, an overestimate
  // by about 15%) have left; 0.88 mm^3 a settled grain.
  const double settled = g.cell * g.cell * (run.height_per_width * D + run.height_extra) / (0.88 * kMm * kMm * kMm);
  const double start = beverloo(D, kD, 1600.0, kBeverlooC, kBeverlooK) / kGrainMass * (D / g.gate_speed + 0.02);
  const double grains = settled + static_cast<double>(run.grains_to_pass) + start + 100;
  lattice.counts = {n, n, static_cast<std::int64_t>(std::ceil(grains / static_cast<double>(n * n)))};
  s.system.threads = 2;
  return s;
}

struct Line {
  double slope, intercept, residual;
};
Line fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) sx += x[k], sy += y[k], sxx += x[k] * x[k], sxy += x[k] * y[k];
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), intercept = (sy - slope * sx) / n;
  double r = 0;
  for (std::size_t k = 0; k < x.size(); ++k) r += std::pow(y[k] - slope * x[k] - intercept, 2);
  return {slope, intercept, r};
}

struct Discharge {
  double rate;          // kg/s
  double bulk_density;  // kg/m^3 of the settled packing
  double grain_mass;    // mean, kg
};

// Runs the silo until grains_to_pass grains have crossed z = -1 mm (below
// the floor) after the flow has started, and fits the mass that crossed
// against time.
Discharge discharge(const SiloRun& run) {
  auto sys = build_system(silo_scene(run));
  for (const std::string& w : sys->warnings()) ADD_FAILURE() << w;  // the dt guard among them
  const double D = run.D;
  const double t_open = kOpen, t_start = t_open + D / SiloGeometry{}.gate_speed + 0.02;
  const ParticleStore& st = sys->store();
  double total_mass = 0;
  for (std::size_t i = 0; i < st.size(); ++i) total_mass += st.mass(i);
  const double grain_mass = total_mass / static_cast<double>(st.size());
  while (sys->time() < t_open) sys->step();
  std::vector<double> t, out;
  auto passed = [&] {
    double m = total_mass;  // the mass still above z = -1 mm, subtracted
    for (std::size_t i = 0; i < st.size(); ++i)
      if (test::position(*sys, i).z > -kMm) m -= st.mass(i);
    return m;
  };
  while (sys->time() < t_start) sys->step();
  const double m0 = passed();
  for (;;) {
    for (int k = 0; k < 20; ++k) sys->step();
    t.push_back(sys->time());
    out.push_back(passed());
    if (out.back() - m0 >= static_cast<double>(run.grains_to_pass) * grain_mass || sys->time() > t_start + 2.0) break;
  }
  // The bulk density as experiments take it, of the poured packing at low
  // stress: at the end, the slab 3 to 8 mm under the free surface (the 95th
  // percentile of the grains' heights), whose load is the same for every
  // width and which has settled (at the gate's opening the tall columns'
  // tops are still falling). Deeper down the soft column is compressed by
  // its whole weight (no side walls carry it), more where it stands
  // higher, which is not the flowing packing's density at the orifice.
  std::vector<double> heights;
  for (std::size_t i = 0; i < st.size(); ++i) heights.push_back(test::position(*sys, i).z);
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(heights.size() * 95 / 100),
                   heights.end());
  const double surface = heights[heights.size() * 95 / 100];
  double slab = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double z = test::position(*sys, i).z;
    if (z > surface - 8 * kMm && z < surface - 3 * kMm) slab += st.mass(i);
  }
  const double cell = D + run.margin;
  const double bulk = slab / (cell * cell * 5 * kMm);
  return {fit_line(t, out).slope, bulk, grain_mass};
}

// Six widths, 5 to 12 grain diameters: each rate within 25% of the
// textbook law; C and k fitted with the 5/2 exponent; the exponent fitted
// with k free (ln Q against ln(D - k d), the k whose line fits best) within
// 0.3 of 5/2, and that law within 5% rms of the rates. Q = W / rho_b, each
// width's rate over its own bulk density (Beverloo's W is proportional to
// it). Sanitizer builds time one width in a narrower cell.
TEST(GranularFlow, SiloDischargeFollowsBeverloosLaw) {
  std::vector<SiloRun> runs;
  if (kReduced)
    runs.push_back(
        {.D = 6 * kMm, .margin = 6 * kMm, .grains_to_pass = 150, .height_per_width = 1.0, .height_extra = 2 * kMm});
  else
    for (double w : {5.0, 6.0, 7.0, 8.0, 10.0, 12.0}) runs.push_back({.D = w * kMm});

  std::vector<double> D, Q;
  double bulk = 0;
  for (const SiloRun& run : runs) {
    const Discharge r = discharge(run);
    const double textbook = beverloo(run.D, kD, r.bulk_density, kBeverlooC, kBeverlooK);
    std::printf("orifice %4.1f mm: %7.3f g/s (%6.0f grains/s), %.2f of Beverloo's, bulk density %6.1f kg/m^3\n",
                run.D / kMm, r.rate * 1e3, r.rate / r.grain_mass, r.rate / textbook, r.bulk_density);
    EXPECT_NEAR(r.rate / textbook, 1.0, 0.25) << "orifice " << run.D / kMm << " mm";
    D.push_back(run.D), Q.push_back(r.rate / r.bulk_density);
    bulk += r.bulk_density / static_cast<double>(runs.size());
  }
  if (kReduced) return;  // one width fits nothing
  const double d = kD;
  // The 5/2 law: Q^(2/5) is linear in D, zero at D = k d.
  std::vector<double> q25;
  for (double q : Q) q25.push_back(std::pow(q, 0.4));
  const Line l = fit_line(D, q25);
  const double k = -l.intercept / l.slope / d;
  const double C = std::pow(l.slope, 2.5) / std::sqrt(kG) * std::numbers::pi / 4;
  std::printf("Beverloo, exponent 5/2: C = %.3f, k = %.2f (mean rho_b %.0f kg/m^3)\n", C, k, bulk);
  EXPECT_GT(k, 1.0);
  EXPECT_LT(k, 2.0);
  EXPECT_GT(C, 0.45);
  EXPECT_LT(C, 0.70);
  double best_k = 0, best_n = 0, best_r = 1e300;
  for (double kk = 0.0; kk < 4.0; kk += 0.005) {
    std::vector<double> x, y;
    for (std::size_t j = 0; j < D.size(); ++j) x.push_back(std::log(D[j] - kk * d)), y.push_back(std::log(Q[j]));
    const Line f = fit_line(x, y);
    if (f.residual < best_r) best_r = f.residual, best_k = kk, best_n = f.slope;
  }
  std::printf("Beverloo, exponent free: %.3f, k = %.2f, rms %.2f%%\n", best_n, best_k,
              100 * std::sqrt(best_r / static_cast<double>(D.size())));
  EXPECT_NEAR(best_n, 2.5, 0.3);
  EXPECT_LT(std::sqrt(best_r / static_cast<double>(D.size())), 0.05);  // the law fits, not just its exponent
}

// scenes/repose.toml, smaller: 1,764 grains settle in a cylinder of radius
// 15 mm, which starts rising at 0.1 m/s at t = 0.1 s (its lower edge starts
// below the floor), and spread into a cone on the rough floor. Contacts are
// softer than the scene's (k = 50 N/m, overlaps at most 5% of a radius in
// the piles) for a step twice as long.
SceneDesc repose_scene(double friction, std::int64_t side, std::int64_t layers, double r) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/repose.toml");
  auto& gran = *s.forces.at(1).get_if<GranularDesc>();
  gran.friction = friction;
  gran.stiffness = 50.0;
  s.system.dt = 3.9e-5;  // t_c / 20 of the lightest pair at k = 50 N/m
  EXPECT_EQ(gran.walls.size(), 2u);
  GranularWall& cyl = gran.walls.at(1);
  EXPECT_EQ(cyl.kind, GranularWall::Kind::Cylinder);
  const double lift = 0.1, delay = 0.1;
  cyl.radius = r;
  cyl.point = {0.0, 0.0, -lift * delay};
  cyl.height = 0.2;
  cyl.velocity = {0.0, 0.0, lift};
  auto& lattice = *s.generators.at(0).get_if<GrainLatticeDesc>();
  lattice.counts = {side, side, layers};
  const double half = 0.5 * static_cast<double>(side - 1) * lattice.spacing;
  lattice.min = {-half, -half, 1.3 * kMm};
  s.system.threads = 2;
  return s;
}

// The slope of the pile's surface: the top of the highest grain in rings
// one mean diameter (2.2 mm) wide around the pile's axis, fitted by a line
// over the rings between the apex's and the foot's (where the surface is
// below two diameters).
struct Pile {
  double angle_deg, height, radius;
};
Pile measure_pile(const System& sys) {
  const ParticleStore& st = sys.store();
  const double ring = 2.2 * kMm;
  std::vector<double> top(64, 0.0);
  for (std::size_t i = 0; i < st.size(); ++i) {
    const Vec3 p = test::position(sys, i);
    const auto b = static_cast<std::size_t>(std::hypot(p.x, p.y) / ring);
    if (b < top.size()) top[b] = std::max(top[b], p.z + st.scalar(Attr::Radius)[i]);
  }
  std::vector<double> x, y;
  double foot = 0;
  for (std::size_t b = 1; b < top.size(); ++b) {
    if (top[b] < 2 * 2.2 * kMm) break;
    x.push_back((static_cast<double>(b) + 0.5) * ring), y.push_back(top[b]);
    foot = x.back();
  }
  if (x.size() < 2) return {0.0, top[0], foot};
  const Line l = fit_line(x, y);
  return {std::atan(-l.slope) * 180 / std::numbers::pi, top[0], foot};
}

Pile repose(double friction) {
  auto sys = build_system(repose_scene(friction, 7, 36, 15 * kMm));
  for (const std::string& w : sys->warnings()) ADD_FAILURE() << w;  // the dt guard among them
  // Until the cylinder has cleared the pile (0.1 s + 0.2 s) and the grains
  // are at rest: no grain faster than 1 mm/s.
  while (sys->time() < 0.45) sys->step();
  for (int k = 0; k < 400; ++k) {
    double vmax = 0;
    for (std::size_t i = 0; i < sys->store().size(); ++i) vmax = std::max(vmax, norm(test::velocity(*sys, i)));
    if (vmax < 1e-3) break;
    for (int j = 0; j < 50; ++j) sys->step();
  }
  return measure_pile(*sys);
}

// The angle of repose rises with sliding friction, rolling resistance held
// at the scene's 0.3, as Zhou et al. (Powder Technol. 125, 2002) find in
// experiment and simulation; it levels off above mu of about 0.5, so the
// three values are below that.
TEST(GranularFlow, AngleOfReposeRisesWithFriction) {
  if (kReduced)
    GTEST_SKIP() << "a pile takes 1,764 grains for about 13,000 steps a friction: the Release builds run it";
  const std::vector<double> mus{0.15, 0.25, 0.5};
  std::vector<double> angles;
  for (double mu : mus) {
    const Pile p = repose(mu);
    std::printf("friction %.2f: angle of repose %.1f degrees (pile %.1f mm high, %.1f mm in radius)\n", mu, p.angle_deg,
                p.height / kMm, p.radius / kMm);
    angles.push_back(p.angle_deg);
  }
  for (std::size_t k = 1; k < angles.size(); ++k) EXPECT_GT(angles[k], angles[k - 1] + 2.0) << "mu " << mus[k];
  EXPECT_GT(angles.front(), 2.0);  // a pile, not a monolayer
  EXPECT_LT(angles.back(), 45.0);
}

}  // namespace
}  // namespace partix

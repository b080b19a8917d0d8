// The accuracy guard and the close-encounter report: a head-on fall at
// zero softening (the free-fall time pi/4, a singular passage no step
// resolves) is stopped or flagged with the particles that gained the
// energy; kepler.toml is not; the per-particle energies add up to the
// total; the pair search agrees with brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cli_util.hpp"
#include "partix/forces/boids.hpp"
#include "partix/forces/central_attractor.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/forces/uniform_field.hpp"
#include "partix/scene/loader.hpp"
#include "partix/system/close_encounters.hpp"
#include "partix/system/energy_guard.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::read_file;
using test::run_cli;
using test::scratch;
using test::shipped_scene;
using test::write_scene;
namespace fs = std::filesystem;

// Two unit masses 1 apart, at rest, G = 1, softening 0: they meet at the
// free-fall time t = (pi / 2) sqrt(r0^3 / (2 G M)) = pi / 4, where
// leapfrog steps through the singularity and E goes from -1 to +45.
const char* kHeadOn = R"(name = "head_on"
[simulation]
dt = 1e-3
steps = 3000
integrator = "leapfrog"
[output]
diagnostics_every = 10
[[forces]]
type = "gravity"
solver = "direct"
softening = 0.0
[[bodies]]
position = [-0.5, 0.0, 0.0]
[[bodies]]
position = [0.5, 0.0, 0.0]
)";

std::vector<std::vector<double>> csv_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(AccuracyGuard, StopsTheHeadOnPassageWithItsStepAndBodies) {
  const std::string scene = write_scene("head_on.toml", kHeadOn);
  const fs::path out = scratch("head_on_stop");
  const auto r = run_cli("run " + scene + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 5) << r.output;
  // The first diagnostics row after the passage (t_ff = 0.785).
  EXPECT_HAS(r.output, "exceeds simulation.max_energy_error = 0.01 at step 780 (t = 0.78");
  EXPECT_HAS(r.output, "particle id 0 dE = ");
  EXPECT_HAS(r.output, "particle id 1 dE = ");
  // The rows up to the failing one are kept, and the state it stopped in.
  const auto rows = csv_rows(out / "diagnostics.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back()[0], 780.0);
  EXPECT_TRUE(fs::exists(out / "snapshot_000780.hdf5")) << r.output;
}

TEST(AccuracyGuard, WarnsAndReportsTheUnresolvedEncounter) {
  const std::string scene = write_scene("head_on.toml", kHeadOn);
  const fs::path out = scratch("head_on_warn");
  const auto r = run_cli("run " + scene +
                         " --set simulation.on_energy_error='\"warn\"' --set simulation.close_encounter=0.05 --out " +
                         out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_HAS(r.output, "warning: energy error");
  const auto enc = csv_rows(out / "encounters.csv");
  ASSERT_GE(enc.size(), 1u) << read_file(out / "encounters.csv");
  const auto& e = enc[0];  // id_a, id_b, first, closest, last, time, distance, speed, step/distance
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[1], 1.0);
  EXPECT_NEAR(e[5], std::numbers::pi / 4.0, 2e-3);  // closest near the free-fall time
  EXPECT_LT(e[6], 0.05);
  EXPECT_GT(e[8], 1.0);  // the step jumped further than the pair was apart: unresolved
}

TEST(AccuracyGuard, CoincidentBodiesAtZeroSofteningAreNamed) {
  // Their pull on each other is undefined and left out: said at load, with
  // both particles and the point; nothing said where softening defines it.
  auto scene = [](double softening) {
    SceneDesc s;
    s.bodies.push_back({.position = {1, 2, 3}});
    s.bodies.push_back({.position = {0, 0, 0}});
    s.bodies.push_back({.position = {1, 2, 3}});
    s.forces.push_back(GravityDesc{.solver = GravitySolver::Direct, .softening = softening});
    return s;
  };
  auto sys = build_system(scene(0.0));
  ASSERT_EQ(sys->warnings().size(), 1u);
  EXPECT_HAS(sys->warnings()[0], "particles 0 and 2 at (1, 2, 3)");
  EXPECT_TRUE(build_system(scene(0.01))->warnings().empty());
}

TEST(AccuracyGuard, SilentOnKepler) {
  const fs::path out = scratch("kepler_guard");
  const auto r = run_cli("run " + shipped_scene("kepler") + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("energy error"), std::string::npos) << r.output;
}

TEST(AccuracyGuard, InfoSaysWhetherTheGuardIsOn) {
  const auto kepler = run_cli("info " + shipped_scene("kepler"));
  EXPECT_HAS(kepler.output, "accuracy    the run stops when |E - E0| / |E0| > 0.01");
  const auto granular = run_cli("info " + shipped_scene("repose"));
  EXPECT_HAS(granular.output, "accuracy    no energy check (the scene does not conserve energy");
  const auto chain = run_cli("info " + shipped_scene("stiff_chain"));
  EXPECT_HAS(chain.output, "the implicit method damps by design");
}

TEST(AccuracyGuard, ResumedRunMeasuresFromTheStart) {
  // Forward Euler multiplies the oscillator's energy by 1 + (h w)^2 a step:
  // 1e-6 at h = 1e-3, so 0.5% by step 5,000 and 1.2% by 12,000. Resumed
  // at 5,000, the guard still compares with the start and fires; measured
  // from the resume it would see 0.7% and stay silent.
  const fs::path out = scratch("resume_guard");
  const std::string sets = " --set simulation.integrator=euler --dt 1e-3 --quiet";
  ASSERT_EQ(run_cli("run " + shipped_scene("oscillator") + sets + " --steps 5000 --checkpoint-every 5000 --out " +
                    out.string())
                .code,
            0);
  const auto r = run_cli("resume " + out.string() + " --steps 12000 --quiet");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_HAS(r.output, "energy error 0.01");
}

TEST(AccuracyGuard, SceneKeysAreChecked) {
  auto error_of = [](const std::string& text) {
    try {
      parse_scene(text, "s.toml");
      return std::string();
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_HAS(error_of("[simulation]\nmax_energy_error = -1\n"),
             "'simulation.max_energy_error': expected a number >= 0");
  EXPECT_HAS(error_of("[simulation]\non_energy_error = \"ignore\"\n"), "'simulation.on_energy_error'");
  EXPECT_HAS(error_of("[simulation]\nmax_energy_error = 1e-3\n[output]\ndiagnostics_every = 0\n"),
             "leaves simulation.max_energy_error unchecked");
  EXPECT_HAS(error_of("[simulation]\nclose_encounter = -0.1\n"), "'simulation.close_encounter'");
}

TEST(AccuracyGuard, ParticleEnergiesAddUpToTheTotal) {
  // Gravity (direct and tree), a central mass and a uniform field, with
  // unequal masses: the shares sum to diagnostics().energy().
  for (auto solver : {GravitySolver::Direct, GravitySolver::BarnesHut}) {
    SystemDesc d;
    d.attributes = {Attr::Mass};
    System sys(d);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> x, y, z, vx, vy, vz, m;
    for (int i = 0; i < 300; ++i) {
      x.push_back(u(rng)), y.push_back(u(rng)), z.push_back(u(rng));
      vx.push_back(u(rng)), vy.push_back(u(rng)), vz.push_back(u(rng));
      m.push_back(1.0 + u(rng) * 0.5);
    }
    sys.add_particles({.x = x, .y = y, .z = z, .vx = vx, .vy = vy, .vz = vz, .mass = m});
    sys.add_kernel(make_gravity({.solver = solver, .softening = 0.01}));
    sys.add_kernel(std::make_unique<CentralAttractor>(CentralAttractorDesc{.gm = 3.0, .center = {0.1, 0.2, 0.3}}));
    sys.add_kernel(std::make_unique<UniformField>(UniformFieldDesc{.g = {0, 0, -9.81}}));
    sys.ensure_accelerations();
    std::vector<double> e;
    ASSERT_TRUE(sys.particle_energies(e));
    double sum = 0.0;
    for (double v : e) sum += v;
    const Diagnostics diag = sys.diagnostics();
    EXPECT_NEAR(sum / diag.energy(), 1.0, 1e-12);
    EXPECT_TRUE(sys.conserves_energy());
  }
}

TEST(AccuracyGuard, GuardNamesTheParticleThatGainedEnergy) {
  auto sys = build_system(test::oscillator_scene("leapfrog", 0.01));
  const EnergyGuard guard(*sys, 1e-3);
  EXPECT_FALSE(guard.check(*sys, sys->diagnostics()));
  // Kick particle 1 (id 1) by hand: E goes from 0.5 to 0.5 + 0.5 * 0.1^2.
  sys->store().component(Attr::Velocity, 1)[1] = 0.1;
  const auto r = guard.check(*sys, sys->diagnostics());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->relative_error, 0.01, 1e-12);
  ASSERT_GE(r->contributors.size(), 1u);
  EXPECT_EQ(r->contributors[0].id, 1u);
  EXPECT_NEAR(r->contributors[0].change, 0.005, 1e-12);
}

TEST(AccuracyGuard, DissipativeScenesAreNotCheckedByDefault) {
  for (const char* name : {"granular", "flock", "cloth", "fountain", "paul_trap"}) {
    SceneDesc s = load_scene(shipped_scene(name));
    auto sys = build_system(s);
    EXPECT_FALSE(sys->conserves_energy()) << name;
  }
  for (const char* name : {"kepler", "oscillator", "penning", "stiff_chain"}) {
    auto sys = build_system(load_scene(shipped_scene(name)));
    EXPECT_TRUE(sys->conserves_energy()) << name;
  }
}

TEST(CloseEncounters, PairSearchAgreesWithBruteForce) {
  SystemDesc d;
  System sys(d);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<double> x, y, z;
  for (int i = 0; i < 3000; ++i) x.push_back(u(rng)), y.push_back(u(rng)), z.push_back(u(rng));
  sys.add_particles({.x = x, .y = y, .z = z});
  const double dmin = 0.15;
  CloseEncounters ce(dmin);
  EXPECT_TRUE(ce.observe(sys).empty());  // open, none ended yet
  const std::vector<Encounter> all = ce.finish();
  std::size_t brute = 0;
  double closest = INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double r = std::hypot(x[i] - x[j], y[i] - y[j], z[i] - z[j]);
      if (r < dmin) ++brute;
      closest = std::min(closest, r);
    }
  EXPECT_GT(brute, 10u);
  EXPECT_EQ(all.size(), brute);
  EXPECT_EQ(ce.count(), brute);
  ASSERT_TRUE(ce.closest());
  EXPECT_DOUBLE_EQ(ce.closest()->distance, closest);
  for (const Encounter& e : all) EXPECT_LT(e.a, e.b);
}

}  // namespace
}  // namespace partix

// Runs to a time: steps that land exactly on a limit (System::step_until),
// from the C++ API and from scene files (simulation.t_end, output.times,
// output.interval, --t-end, resume to a later time).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::read_file;
using test::run_cli;
using test::scratch;
using test::shipped_scene;
namespace fs = std::filesystem;

TEST(TimeControl, AFixedStepLandsExactlyAndKeepsItsSize) {
  auto sys = build_system(test::oscillator_scene("leapfrog", 0.3));
  int steps = 0;
  while (sys->time() < 1.0) {
    sys->step_until(1.0);
    ++steps;
  }
  EXPECT_EQ(steps, 4);
  EXPECT_EQ(sys->time(), 1.0);
  EXPECT_EQ(sys->dt(), 0.3);  // the shortened step does not become the step
  // The same as three steps of 0.3 and one of 1 - 0.9 taken by hand.
  auto ref = build_system(test::oscillator_scene("leapfrog", 0.3));
  for (int k = 0; k < 3; ++k) ref->step();
  ref->set_dt(1.0 - ref->time());
  ref->step();
  EXPECT_EQ(test::state_hash(sys->store()), test::state_hash(ref->store()));
}

TEST(TimeControl, NoSliverStepIsLeftBeforeTheLimit) {
  // Ten steps of 0.1 add up to 1 - 1.1e-16 in floating point: the tenth
  // lands on 1, with no eleventh step of 1e-16.
  auto sys = build_system(test::oscillator_scene("rk4", 0.1));
  int steps = 0;
  while (sys->time() < 1.0) {
    sys->step_until(1.0);
    ++steps;
  }
  EXPECT_EQ(steps, 10);
  EXPECT_EQ(sys->time(), 1.0);
}

TEST(TimeControl, AnAdaptiveMethodLandsOnTheAnalyticOrbit) {
  SceneDesc s = test::kepler_scene("dopri5", 0.01, 0.5);
  s.system.integrator_options.adaptive.rtol = 1e-11;
  s.system.integrator_options.adaptive.atol = 1e-13;
  auto sys = build_system(s);
  for (double stop : {0.7, 2.0, 5.3, 12.0}) {
    while (sys->time() < stop) sys->step_until(stop);
    EXPECT_EQ(sys->time(), stop);
    const Vec3 want = test::kepler_position(0.5, stop);
    EXPECT_LT(norm(test::position(*sys, 0) - want), 1e-8) << "t = " << stop;
  }
  // After the last landing the controller goes on with a step of its own,
  // not the (possibly tiny) landing step.
  EXPECT_GT(sys->dt(), 1e-3);
}

TEST(TimeControl, ALimitThatIsNotAheadIsRefused) {
  auto sys = build_system(test::oscillator_scene("leapfrog", 0.1));
  sys->step();
  EXPECT_THROW(sys->step_until(0.1), std::invalid_argument);
  EXPECT_THROW(sys->step_until(0.05), std::invalid_argument);
  EXPECT_THROW(sys->step_until(std::nan("")), std::invalid_argument);
}

std::vector<double> column(const std::string& csv, int which) {
  std::vector<double> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (int k = 0; k <= which; ++k) std::getline(row, cell, ',');
    out.push_back(std::stod(cell));
  }
  return out;
}

TEST(TimeControl, ARunToTEndWritesOutputsAtRequestedTimes) {
  const fs::path out = scratch("t_end");
  // A diagnostics cadence longer than the run: the rows are the times'.
  const test::Result r = run_cli("run " + shipped_scene("kepler") + " --quiet --t-end 1.05 --out " + out.string() +
                                 " --set output.interval=0.25 --set output.times=[0.1,0.33]" +
                                 " --set output.diagnostics_every=1000000 --set simulation.integrator=\"dopri5\"");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<double> t = column(read_file(out / "diagnostics.csv"), 1);
  const std::vector<double> want = {0.0, 0.1, 0.25, 0.33, 0.5, 0.75, 1.0, 1.05};
  EXPECT_EQ(t, want);  // exactly: every one was landed on
}

TEST(TimeControl, StepsAndTEndAreAlternatives) {
  const std::string scene = test::write_scene("both.toml", R"(
[simulation]
dt = 0.01
steps = 10
t_end = 1.0
[[bodies]]
position = [0, 0, 0]
)");
  const test::Result r = run_cli("validate " + scene);
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.output, "simulation.t_end");
  EXPECT_HAS(r.output, "give simulation.steps or simulation.t_end, not both");
  const test::Result times = run_cli("validate " + shipped_scene("kepler") + " --set output.times=[0.5,0.2]");
  EXPECT_EQ(times.code, 2);
  EXPECT_HAS(times.output, "expected increasing times");
  const test::Result both = run_cli("run " + shipped_scene("kepler") + " --steps 3 --t-end 1");
  EXPECT_EQ(both.code, 2);
  EXPECT_HAS(both.output, "give --steps or --t-end, not both");
  // --steps replaces a scene's t_end.
  const std::string to_time = test::write_scene("to_time.toml", R"(
[simulation]
dt = 0.01
t_end = 100.0
[[bodies]]
position = [1, 0, 0]
)");
  const fs::path out = scratch("steps_over_t_end");
  const test::Result steps = run_cli("run " + to_time + " --quiet --steps 7 --out " + out.string());
  ASSERT_EQ(steps.code, 0) << steps.output;
  EXPECT_EQ(column(read_file(out / "diagnostics.csv"), 0).back(), 7.0);
}

TEST(TimeControl, AResumedRunGoesOnToALaterTEnd) {
  const std::string scene = shipped_scene("kepler");
  // Both runs land on 0.5 (an output time), so their steps are the same.
  const std::string sets = " --set output.times=[0.5] --set output.diagnostics_every=50";
  const fs::path straight = scratch("straight_t"), resumed = scratch("resumed_t");
  ASSERT_EQ(run_cli("run " + scene + " --quiet --t-end 1.05 --out " + straight.string() + sets).code, 0);
  const test::Result first =
      run_cli("run " + scene + " --quiet --t-end 0.5 --checkpoint-every 100 --out " + resumed.string() + sets);
  ASSERT_EQ(first.code, 0) << first.output;
  const test::Result done = run_cli("resume " + resumed.string());
  EXPECT_EQ(done.code, 2);
  EXPECT_HAS(done.output, "at or past t_end 0.5");
  const test::Result more = run_cli("resume " + resumed.string() + " --t-end 1.05 --quiet");
  ASSERT_EQ(more.code, 0) << more.output;
  EXPECT_EQ(read_file(resumed / "diagnostics.csv"), read_file(straight / "diagnostics.csv"));
  EXPECT_EQ(column(read_file(resumed / "diagnostics.csv"), 1).back(), 1.05);
}

}  // namespace
}  // namespace partix

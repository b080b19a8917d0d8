// The partix program end to end: exit codes, messages, and what it leaves
// on disk.
#include <gtest/gtest.h>

#include <vector>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using partix::test::Result;
using partix::test::scratch;
using partix::test::write_scene;

Result run(const std::string& args) { return partix::test::run_cli(args); }
std::string scene(const char* name) { return partix::test::shipped_scene(name); }

TEST(Cli, BadSceneExitsNonZeroBeforeAnyOutput) {
  const std::string bad = write_scene("bad.toml", "[simulation]\ndt = -1\n");
  const fs::path out = scratch("bad_out");
  const Result r = run("run " + bad + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.output, "bad.toml:2:6: key 'simulation.dt': expected a number > 0, got -1");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("validate " + bad).code, 2);
  EXPECT_EQ(run("info " + bad).code, 2);
  const Result flag = run("run " + scene("kepler") + " --dt 0 --out " + out.string());
  EXPECT_EQ(flag.code, 2);
  EXPECT_HAS(flag.output, "--dt: expected a finite number > 0");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("run /no/such.toml").code, 2);
}

TEST(Cli, NonFiniteStateStopsWithStepIdAndAttribute) {
  // Forward Euler on a spring at a huge step: the amplitude grows by
  // sqrt(1 + (h w)^2) per step until it overflows; v = v + h a overflows
  // first, while x = x + h v is still finite. The energy guard, which
  // would stop it at the first diagnostics row, is off: this is the test
  // of the last line of defence.
  const fs::path out = scratch("blowup");
  const Result r = run("run " + scene("oscillator") +
                       " --set simulation.integrator=euler --set simulation.max_energy_error=0 --dt 1e3 --steps 1000 "
                       "--quiet --out " +
                       out.string());
  EXPECT_EQ(r.code, 3);
  EXPECT_HAS(r.output, "non-finite state at step");
  EXPECT_HAS(r.output, "particle id 1");
  EXPECT_HAS(r.output, "attribute velocity");
  // The diagnostics up to the last good step are kept, and are finite.
  std::ifstream in(out / "diagnostics.csv");
  std::string line, last;
  int rows = 0;
  while (std::getline(in, line)) last = line, ++rows;
  EXPECT_GT(rows, 1);
  EXPECT_EQ(last.find("nan"), std::string::npos);
  EXPECT_EQ(last.find("inf"), std::string::npos);
}

TEST(Cli, StepsZeroWritesInitialStateWithAccelerations) {
  const fs::path out = scratch("zero");
  const Result r =
      run("run " + scene("oscillator") + " --steps 0 --quiet --set output.format=csv --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "snapshot_000000.csv");
  std::string header, row0, row1;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  // Every allocated attribute is a column: the anchor body is pinned.
  EXPECT_EQ(header, "id,x,y,z,vx,vy,vz,ax,ay,az,pinned");
  EXPECT_EQ(row1, "1,1,0,0,0,0,0,-1,0,0,0");  // a = -k x / m at x = 1
  EXPECT_TRUE(fs::exists(out / "diagnostics.csv"));
}

TEST(Cli, ProfileWritesPhasesAndKernels) {
  const fs::path out = scratch("profile");
  const Result r = run("run " + scene("fountain") + " --steps 50 --profile --threads 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "profile.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string csv = ss.str();
  EXPECT_EQ(csv.rfind("phase,calls,total_s\n", 0), 0u);
  for (const char* row :
       {"\nemit,50,", "\nrebuild,50,", "\nintegrate,50,", "\ncollide,50,", "\ncull,50,", "\nobserve,50,", "\nstep,50,",
        // the kernels also give the initial and final snapshots their accelerations
        "\nuniform_field,52,", "\ndrag,52,"})
    EXPECT_HAS(csv, row);
  EXPECT_HAS(r.output, "step 50/50");
}

TEST(Cli, DiagnosticsHeaderAndFullPrecision) {
  const fs::path out = scratch("diag");
  ASSERT_EQ(run("run " + scene("kepler") + " --steps 10 --quiet --out " + out.string()).code, 0);
  std::ifstream in(out / "diagnostics.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "step,time,n,kinetic,potential,energy,px,py,pz,lx,ly,lz");
  // E = -1/(2a) = -0.5 up to round-off, printed with 17 significant digits.
  std::vector<std::string> fields;
  std::stringstream rs(row);
  for (std::string f; std::getline(rs, f, ',');) fields.push_back(f);
  ASSERT_EQ(fields.size(), 12u);
  EXPECT_NEAR(std::stod(fields[5]), -0.5, 1e-15);
  EXPECT_EQ(fields[5].size(), std::string("-0.50000000000000022").size()) << fields[5];
}

TEST(Cli, ValidateAndInfo) {
  const Result v = run("validate " + scene("rope"));
  EXPECT_EQ(v.code, 0);
  EXPECT_HAS(v.output, "valid");
  const Result i = run("info " + scene("rope"));
  EXPECT_EQ(i.code, 0);
  EXPECT_HAS(i.output, "  springs");
  EXPECT_HAS(i.output, "pinned");
  EXPECT_HAS(i.output, "mass          uniform");
  // 81 B of attributes plus 48 B for the last good state (rollback).
  EXPECT_HAS(i.output, "bytes       129 per particle in the store (with the last good state)");
}

}  // namespace

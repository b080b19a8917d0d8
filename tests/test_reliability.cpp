// A corpus of bad input and injected faults against the partix program:
// every bad scene, key and option value is refused with exit 2, an
// `error:` line and nothing written; a failing write is exit 4 naming the
// file, with no temporary left; signals end a run between steps; two runs
// cannot share an output folder.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "partix/partix_scene.hpp"

extern char** environ;

namespace partix::test {
namespace {

const std::string kBody = "[[bodies]]\nposition = [0, 0, 0]\n";

// Exit 2, the message, and no output folder.
void expect_refused(const std::string& args, const std::string& message) {
  const fs::path out = scratch("refused_out");
  const Result r = run_cli(args + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
  EXPECT_HAS(r.output, "error: ");
  EXPECT_HAS(r.output, message);
  EXPECT_FALSE(fs::exists(out)) << args;
}

void expect_refused_scene(const std::string& text, const std::string& message) {
  const std::string f = write_scene("corpus.toml", text);
  expect_refused("run " + f, message);
  const Result v = run_cli("validate " + f);
  EXPECT_EQ(v.code, 2) << v.output;
  EXPECT_HAS(v.output, message);
  EXPECT_EQ(run_cli("info " + f).code, 2);
}

TEST(Reliability, ScenesWithoutParticlesAreRefused) {
  const fs::path dir = scratch("a_folder");
  fs::create_directories(dir);
  expect_refused("run " + dir.string(), "is a directory");
  EXPECT_EQ(run_cli("validate " + dir.string()).code, 2);
  expect_refused_scene("", "the scene has no particles");
  expect_refused_scene("# only a comment\n\n# and another\n", "the scene has no particles");
  expect_refused_scene("[simulation]\ndt = 0.1\n", "the scene has no particles");
}

TEST(Reliability, DeepNestingIsRefusedBeforeParsing) {
  std::string dotted = "a";
  for (int k = 0; k < 50000; ++k) dotted += ".a";
  expect_refused_scene(dotted + " = 1\n" + kBody, "corpus.toml:1: a dotted key or table header nested deeper than 64");
  expect_refused_scene("[" + dotted + "]\n" + kBody, "nested deeper than 64");
  expect_refused_scene("x = " + std::string(10000, '[') + std::string(10000, ']') + "\n" + kBody,
                       "arrays or inline tables nested deeper than 64");
  std::string inl = "x = ";
  for (int k = 0; k < 200; ++k) inl += "{a = ";
  expect_refused_scene(inl + "1" + std::string(200, '}') + "\n" + kBody, "nested deeper than 64");
  std::string long_set = "a";
  for (int k = 0; k < 100; ++k) long_set += ".a";
  expect_refused("run " + shipped_scene("kepler") + " --set " + long_set + "=1", "a key path of more than 64 parts");
  expect_refused("run " + shipped_scene("kepler") + " --set simulation.dt=" + std::string(100, '['),
                 "nested deeper than 64");
  expect_refused("run /dev/zero", "/dev/zero: not a regular file");
  // Valid TOML the scan must let through: many floats after an inline
  // table, quotes just before a multi-line string's end, a line-ending
  // backslash.
  std::string floats = "x = [{}";
  for (int k = 0; k < 100; ++k) floats += ", 1.5";
  const std::string valid =
      write_scene("valid.toml", floats + "]\nname = \"\"\"say \"hi\"\"\"\"\"\nnote = \"\"\"a \\\n  b\"\"\"\n" + kBody);
  const Result vr = run_cli("validate " + valid);
  // Parsed, then refused for its unknown keys, not for nesting.
  EXPECT_HAS(vr.output, "unknown key");
  EXPECT_EQ(vr.output.find("nested"), std::string::npos) << vr.output;
  // Dots and brackets inside strings and comments do not count.
  const std::string ok = write_scene("ok.toml", "name = \"" + std::string(500, '.') + std::string(500, '[') + "\"\n# " +
                                                    std::string(500, '{') + "\n" + kBody);
  EXPECT_EQ(run_cli("validate " + ok).code, 0);
}

TEST(Reliability, SizesBeyondMemoryAreRefusedWithTheirNumbers) {
  expect_refused_scene("[[generators]]\ntype = \"uniform_box\"\ncount = 2000000000\n",
                       "the scene places 2000000000 particles, about");
  expect_refused_scene("[[emitters]]\nrate = 1e300\n", "emitters[0].rate = 1e+300 with dt = 0.001 emits");
}

TEST(Reliability, ExtremeValuesAreBadInput) {
  expect_refused_scene("[[bodies]]\nposition = [0, 0, 0]\nvelocity = [1e200, 0, 0]\n",
                       "the initial state's kinetic is not finite");
  expect_refused_scene("[[bodies]]\nposition = [0, 0, 0]\nmass = 1e308\nvelocity = [10, 0, 0]\n",
                       "kinetic is not finite");
  expect_refused_scene("[[bodies]]\nposition = [1e308, 0, 0]\nvelocity = [0, 10, 0]\n", "lz is not finite");
  expect_refused_scene(
      "[[generators]]\ntype = \"plummer\"\ncount = 100\nscale_radius = 1e308\n"
      "[[forces]]\ntype = \"gravity\"\nsolver = \"direct\"\n",
      "is not finite");
  expect_refused_scene("[simulation]\ndt = 1e308\nsteps = 10\n" + kBody, "the end time overflows");
}

TEST(Reliability, BadOptionValuesNameTheOptionAndBound) {
  const std::string k = shipped_scene("kepler");
  expect_refused("run " + k + " --steps 1.5", "--steps: expected an integer in [0, 1000000000000], got \"1.5\"");
  expect_refused("run " + k + " --steps abc", "--steps: expected an integer");
  expect_refused("run " + k + " --steps 99999999999999999999", "--steps: expected an integer in [0, 1000000000000]");
  expect_refused("run " + k + " --steps -3", "--steps: expected an integer");
  expect_refused("run " + k + " --dt fast", "--dt: expected a finite number > 0, got \"fast\"");
  expect_refused("run " + k + " --dt inf", "--dt: expected a finite number > 0");
  expect_refused("run " + k + " --threads 100000", "--threads: expected an integer in [0, 4096]");
  expect_refused("run " + k + " --threads -1", "--threads: expected an integer");
  expect_refused("run " + k + " --steps 3 --steps 4", "--steps");
  expect_refused("run " + k + " --no-such-option", "--no-such-option");
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("--help").code, 0);
}

TEST(Reliability, SetIsExactlyOneValue) {
  const std::string k = shipped_scene("kepler");
  expect_refused("run " + k + " --set simulation..dt=0.1", "--set simulation..dt=0.1: empty part in the key path");
  expect_refused("run " + k + " --set .dt=0.1", "empty part in the key path");
  expect_refused("run " + k + " --set 'simulation.dt=0.1\nsteps = 5'", "without line breaks");
  expect_refused("run " + k + " --set =3", "--set =3: expected section.key=value");
}

// /dev/full fails every write with ENOSPC: a file of the output folder
// that is a link to it is a full disk for that file alone.
TEST(Reliability, FailedWritesExitFourNamingTheFileAndLeaveNoTemporary) {
  const std::string k = shipped_scene("kepler");
  for (const char* file :
       {"diagnostics.csv", "snapshot_000000.csv.tmp", "snapshot_000000.hdf5.tmp", "counters.csv.tmp"}) {
    const fs::path out = scratch(std::string("full_") + file);
    fs::create_directories(out);
    fs::create_symlink("/dev/full", out / file);
    const std::string format = std::string(file).find(".csv.") != std::string::npos ? "csv" : "hdf5";
    const Result r =
        run_cli("run " + k + " --steps 20 --quiet --set output.snapshot_every=10 --set output.format=" + format +
                " --out " + out.string());
    EXPECT_EQ(r.code, 4) << file << "\n" << r.output;
    std::string named = file;
    if (named.ends_with(".tmp")) named.resize(named.size() - 4);
    EXPECT_HAS(r.output, named + ": write failed");
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_FALSE(e.path().extension() == ".tmp") << e.path() << " left behind";
  }
}

// A run in the background, killed or raced by the test.
struct Background {
  pid_t pid = -1;
  fs::path log = scratch("bg_stderr.txt");
  explicit Background(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    std::vector<std::string> all = {PARTIX_EXE};
    all.insert(all.end(), args.begin(), args.end());
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, PARTIX_EXE, &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  int wait() {
    int status = 0;
    waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~Background() {
    if (pid > 0) kill(pid, SIGKILL), wait();
  }
};

// Polled to a deadline: sanitizer builds run the background scene ten to
// fifty times slower.
bool wait_for(const fs::path& p, std::chrono::seconds most = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + most;
  while (!fs::exists(p) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return fs::exists(p);
}

TEST(Reliability, SignalsEndTheRunBetweenSteps) {
  for (int sig : {SIGTERM, SIGINT}) {
    const fs::path out = scratch("signal");
    Background bg({"run", shipped_scene("kepler"), "--steps", "1000000000", "--quiet", "--set",
                   "output.snapshot_every=50", "--out", out.string()});
    ASSERT_GT(bg.pid, 0);
    ASSERT_TRUE(wait_for(out / "snapshot_000100.hdf5"));
    kill(bg.pid, sig);
    EXPECT_EQ(bg.wait(), 128 + sig);
    const std::string err = read_file(bg.log);
    EXPECT_HAS(err, sig == SIGTERM ? "stopped by SIGTERM after step" : "stopped by SIGINT after step");
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_FALSE(e.path().extension() == ".tmp") << e.path() << " left behind";
    EXPECT_TRUE(fs::exists(out / "counters.csv"));
    // The state it stopped in is a snapshot, whatever the cadence.
    const std::size_t at = err.find("after step ");
    ASSERT_NE(at, std::string::npos);
    char name[40];
    std::snprintf(name, sizeof name, "snapshot_%06lld.hdf5", std::stoll(err.substr(at + 11)));
    EXPECT_TRUE(fs::exists(out / name)) << name;
    const std::string diag = read_file(out / "diagnostics.csv");
    ASSERT_FALSE(diag.empty());
    EXPECT_EQ(diag.back(), '\n');  // the last row is whole
  }
}

TEST(Reliability, TwoRunsCannotShareAnOutputFolder) {
  const fs::path out = scratch("shared");
  Background first({"run", shipped_scene("kepler"), "--steps", "1000000000", "--quiet", "--out", out.string()});
  ASSERT_GT(first.pid, 0);
  ASSERT_TRUE(wait_for(out / ".partix.lock"));
  const Result second = run_cli("run " + shipped_scene("kepler") + " --steps 10 --quiet --out " + out.string());
  EXPECT_EQ(second.code, 4);
  EXPECT_HAS(second.output, "in use by another partix run (pid " + std::to_string(first.pid) + ")");
  kill(first.pid, SIGTERM);
  EXPECT_EQ(first.wait(), 143);
  // Free again once the first run has ended (its outputs replaced on request).
  EXPECT_EQ(run_cli("run " + shipped_scene("kepler") + " --steps 10 --quiet --overwrite --out " + out.string()).code,
            0);
}

}  // namespace
}  // namespace partix::test

namespace partix::test {
namespace {

std::string snapshot_file(std::int64_t step) {
  char name[40];
  std::snprintf(name, sizeof name, "snapshot_%06lld.hdf5", static_cast<long long>(step));
  return name;
}

TEST(RunFolder, FinalStateIsAlwaysWritten) {
  const fs::path out = scratch("final");
  const Result r = run_cli("run " + shipped_scene("kepler") +
                           " --steps 5 --quiet --set output.snapshot_every=100 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / snapshot_file(0)));
  EXPECT_TRUE(fs::exists(out / snapshot_file(5)));
  EXPECT_EQ(read_particle_file((out / snapshot_file(5)).string()).n, 1u);  // the planet (the Sun is a field)
}

TEST(RunFolder, AnotherRunsOutputsAreRefusedUnlessOverwrite) {
  const fs::path out = scratch("rerun");
  const std::string k = shipped_scene("kepler");
  ASSERT_EQ(run_cli("run " + k + " --steps 3 --quiet --set output.snapshot_every=1 --out " + out.string()).code, 0);
  std::ofstream(out / "notes.txt") << "mine\n";
  const Result again = run_cli("run " + k + " --steps 1 --quiet --out " + out.string());
  EXPECT_EQ(again.code, 4);
  EXPECT_HAS(again.output, "holds another run's outputs (counters.csv and 5 more): pass --overwrite");
  EXPECT_TRUE(fs::exists(out / snapshot_file(3)));  // nothing touched
  const Result over = run_cli("run " + k + " --steps 1 --quiet --overwrite --out " + out.string());
  ASSERT_EQ(over.code, 0) << over.output;
  EXPECT_FALSE(fs::exists(out / snapshot_file(3)));  // the old run's files are gone
  EXPECT_TRUE(fs::exists(out / snapshot_file(1)));
  EXPECT_EQ(read_file(out / "notes.txt"), "mine\n");  // and only those
  std::ofstream(out / "snapshot_notes.csv") << "mine too\n";
  std::ofstream(out / "snapshot_000009.hdf5.tmp") << "left by a killed run";
  ASSERT_EQ(run_cli("run " + k + " --steps 1 --quiet --overwrite --out " + out.string()).code, 0);
  EXPECT_TRUE(fs::exists(out / "snapshot_notes.csv"));
  EXPECT_FALSE(fs::exists(out / "snapshot_000009.hdf5.tmp"));
}

// --overwrite never deletes what the scene reads: a restart from a
// snapshot in its own folder is refused with the reason.
TEST(RunFolder, OverwriteKeepsTheScenesInputs) {
  const fs::path out = scratch("own_input");
  ASSERT_EQ(run_cli("run " + shipped_scene("kepler") + " --steps 2 --quiet --out " + out.string()).code, 0);
  const std::string scene = write_scene("own_input_scene.toml", "[[generators]]\ntype = \"file\"\npath = \"" +
                                                                    (out / snapshot_file(2)).string() + "\"\n");
  const Result r = run_cli("run " + scene + " --steps 1 --quiet --overwrite --out " + out.string());
  EXPECT_EQ(r.code, 4);
  EXPECT_HAS(r.output, "is an input of this scene: --overwrite would delete it");
  EXPECT_TRUE(fs::exists(out / snapshot_file(2)));
}

TEST(RunFolder, AFolderThatCannotBeCreatedIsRefusedBeforeTheRun) {
  const fs::path file = scratch("plain_file");
  std::ofstream(file) << "x";
  const Result r = run_cli("run " + shipped_scene("kepler") + " --steps 1 --quiet --out " + (file / "sub").string());
  EXPECT_EQ(r.code, 4);
  EXPECT_HAS(r.output, "cannot create the output folder");
}

#ifdef PARTIX_SANITIZED
constexpr int kKillCount = 20000;
#else
constexpr int kKillCount = 100000;
#endif

// kill -9 lands anywhere, a snapshot write included: every file under its
// real name is still whole (a .tmp may be left, never a short snapshot).
TEST(RunFolder, KillDuringSnapshotWritesLeavesEveryFileWhole) {
  const std::string scene = write_scene("big_plummer.toml", R"(
[simulation]
dt = 0.001
[output]
snapshot_every = 1
diagnostics_every = 0
[[forces]]
type = "gravity"
theta = 1.0
[[generators]]
type = "plummer"
count = )" + std::to_string(kKillCount) + "\n");
  // Each round kills the writer while a snapshot's temporary exists: in
  // the middle of a write (the moment the test waits for).
  for (int round = 0; round < 3; ++round) {
    const fs::path out = scratch("killed");
    Background bg({"run", scene, "--steps", "1000", "--quiet", "--threads", "1", "--out", out.string()});
    ASSERT_GT(bg.pid, 0);
    const fs::path tmp = out / (snapshot_file(1 + round) + ".tmp");
    // Polled until a deadline: sanitizer builds take tens of seconds a step.
    bool caught = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
    while (!caught && std::chrono::steady_clock::now() < deadline) {
      caught = fs::exists(tmp);
      if (!caught) std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    kill(bg.pid, SIGKILL);
    bg.wait();
    ASSERT_TRUE(caught) << "no snapshot write was seen in progress";
    int whole = 0;
    for (const auto& e : fs::directory_iterator(out)) {
      if (e.path().extension() != ".hdf5") continue;
      EXPECT_EQ(read_particle_file(e.path().string()).n, static_cast<std::size_t>(kKillCount)) << e.path();
      ++whole;
    }
    EXPECT_GE(whole, 1 + round);  // the initial state and every step before the killed write
  }
}

TEST(RunFolder, FramesAndRender) {
  const fs::path out = scratch("frames");
  const Result r = run_cli("run " + shipped_scene("plummer") +
                           " --steps 2 --quiet --set generators.0.count=2000 --set output.frames_every=1 "
                           "--set output.frames_size=[64,48] --out " +
                           out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (int k = 0; k <= 2; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", k);
    EXPECT_EQ(read_file(out / name).substr(1, 3), "PNG") << name;
  }
  const fs::path png = scratch("one.png");
  const Result ok = run_cli("render " + (out / snapshot_file(2)).string() + " -o " + png.string() +
                            " --view persp --size 80x60 --color speed");
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_HAS(ok.output, "2000 particles, 80x60");
  EXPECT_EQ(read_file(png).substr(1, 3), "PNG");
  const Result bad_size = run_cli("render " + (out / snapshot_file(2)).string() + " -o x.png --size 80");
  EXPECT_EQ(bad_size.code, 2);
  EXPECT_HAS(bad_size.output, "--size: expected WxH");
  const Result bad_view = run_cli("render " + (out / snapshot_file(2)).string() + " -o x.png --view top");
  EXPECT_EQ(bad_view.code, 2);
  EXPECT_HAS(bad_view.output, "--view: expected xy, xz, yz or persp");
  const Result missing = run_cli("render " + (out / "nothing.hdf5").string() + " -o x.png");
  EXPECT_EQ(missing.code, 2);
  EXPECT_HAS(missing.output, "nothing.hdf5: no such file");
  const fs::path empty = scratch("empty_dir");
  fs::create_directories(empty);
  const Result no_frames = run_cli("render --movie " + empty.string() + " -o run.mp4");
  EXPECT_EQ(no_frames.code, 2);
  EXPECT_HAS(no_frames.output, "no frame_*.png (run the scene with output.frames_every = K)");
  const Result not_dir = run_cli("render --movie " + (empty / "none").string() + " -o run.mp4");
  EXPECT_EQ(not_dir.code, 2);
  EXPECT_HAS(not_dir.output, "not a folder");
  const Result onto_input =
      run_cli("render " + (out / snapshot_file(2)).string() + " -o " + (out / snapshot_file(2)).string());
  EXPECT_EQ(onto_input.code, 2);
  EXPECT_HAS(onto_input.output, "is the input snapshot");
  EXPECT_EQ(read_particle_file((out / snapshot_file(2)).string()).n, 2000u);
}

// With ffmpeg installed (Debian `ffmpeg`, not in the set-up: optional), a
// run's frames become a movie; odd sizes are padded, quotes in paths are
// only characters.
TEST(RunFolder, MovieFromFrames) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg is not installed";
  const fs::path out = scratch("movie");
  ASSERT_EQ(run_cli("run " + shipped_scene("plummer") +
                    " --steps 6 --quiet --set generators.0.count=2000 --set output.frames_every=2 "
                    "--set output.frames_size=[129,97] --out " +
                    out.string())
                .code,
            0);
  const fs::path movie = out / "run o'k.mp4";
  const Result r = run_cli("render --movie " + out.string() + " -o \"" + movie.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_HAS(r.output, "4 frames");
  EXPECT_GT(fs::file_size(movie), 100u);
}

TEST(RunFolder, VersionIsPrinted) {
  const Result r = run_cli("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.output, "partix 0.");
}

}  // namespace
}  // namespace partix::test

namespace partix::test {
namespace {

void expect_same_snapshot(const fs::path& a, const fs::path& b) {
  const ParticleColumns x = read_particle_file(a.string()), y = read_particle_file(b.string());
  ASSERT_EQ(x.n, y.n) << a << " " << b;
  EXPECT_EQ(x.ids, y.ids);
  EXPECT_EQ(x.time, y.time);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(x.position[c], y.position[c]) << a;
    EXPECT_EQ(x.velocity[c], y.velocity[c]) << a;
  }
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("snapshot_", 0) == 0 || n.rfind("frame_", 0) == 0) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// A scene with emitters, colliders, drag and culling, resumed from the CLI:
// the same diagnostics file, byte for byte, and the same snapshots as one
// run straight through.
TEST(Resume, StraightAndResumedRunsAreTheSame) {
  const std::string scene = shipped_scene("fountain");
  const std::string sets = " --set output.snapshot_every=40 --set output.diagnostics_every=7";
  const fs::path straight = scratch("straight"), resumed = scratch("resumed");
  ASSERT_EQ(run_cli("run " + scene + " --steps 200 --quiet --out " + straight.string() + sets).code, 0);
  const Result first =
      run_cli("run " + scene + " --steps 110 --quiet --checkpoint-every 50 --out " + resumed.string() + sets);
  ASSERT_EQ(first.code, 0) << first.output;
  ASSERT_TRUE(fs::exists(resumed / "checkpoint.h5"));
  const Result more = run_cli("resume " + resumed.string() + " --steps 200 --quiet");
  ASSERT_EQ(more.code, 0) << more.output;
  EXPECT_EQ(read_file(resumed / "diagnostics.csv"), read_file(straight / "diagnostics.csv"));
  EXPECT_EQ(listing(resumed), listing(straight));
  for (const std::string& name : listing(straight)) expect_same_snapshot(straight / name, resumed / name);
  // Nothing left to do at step 200; a resume without a checkpoint is refused.
  const Result done = run_cli("resume " + resumed.string() + " --steps 200");
  EXPECT_EQ(done.code, 2);
  EXPECT_HAS(done.output, "the checkpoint is at step 200, at or past --steps 200");
  const Result none = run_cli("resume " + scratch("no_run").string());
  EXPECT_EQ(none.code, 2);
  EXPECT_HAS(none.output, "no checkpoint.h5");
}

// SIGTERM writes a checkpoint and says how to go on; kill -9 after a
// checkpoint leaves rows and snapshots past it, which resume trims.
#ifdef PARTIX_SANITIZED
constexpr int kResumeCount = 300, kResumeCadence = 20;
#else
constexpr int kResumeCount = 2000, kResumeCadence = 100;
#endif

TEST(Resume, AfterASignalAndAfterKillNine) {
  const std::string scene = shipped_scene("plummer");
  // Sanitizer builds (ThreadSanitizer is 50x slower) run a smaller sphere
  // with a shorter cadence: the same paths.
  const std::string count = "generators.0.count=" + std::to_string(kResumeCount);
  const std::string every = std::to_string(kResumeCadence);
  const std::vector<std::string> sets = {
      "--set", count, "--set", "output.snapshot_every=" + every, "--set", "output.diagnostics_every=10"};
  std::string set_args;
  for (const std::string& s : sets) set_args += " " + s;
  for (int sig : {SIGTERM, SIGKILL}) {
    const fs::path out = scratch(sig == SIGTERM ? "p_term" : "p_kill");
    std::vector<std::string> args = {"run",     scene,       "--steps",   "1000000000",
                                     "--quiet", "--threads", "1",         "--checkpoint-every",
                                     every,     "--out",     out.string()};
    args.insert(args.end(), sets.begin(), sets.end());
    Background bg(args);
    ASSERT_GT(bg.pid, 0);
    // The checkpoint at 3 cadences is written after the snapshot there: by
    // the snapshot at 4 cadences it is on disk.
    ASSERT_TRUE(wait_for(out / snapshot_file(4 * kResumeCadence), std::chrono::minutes(5)));
    kill(bg.pid, sig);
    const int code = bg.wait();
    if (sig == SIGTERM) {
      EXPECT_EQ(code, 143);
      EXPECT_HAS(read_file(bg.log), "with a checkpoint: partix resume " + out.string());
    }
    // Where the checkpoint is: the run goes on 250 steps past it.
    const std::vector<std::string> count_set = {count};
    SceneDesc s = load_scene(scene, count_set);
    auto probe = build_system(s);
    read_checkpoint(*probe, (out / "checkpoint.h5").string());
    const std::int64_t at = probe->step_index(), end = at + 5 * kResumeCadence / 2;
    ASSERT_GE(at, 3 * kResumeCadence);
    const Result r = run_cli("resume " + out.string() + " --steps " + std::to_string(end) + " --quiet");
    ASSERT_EQ(r.code, 0) << r.output;
    const fs::path straight = scratch(sig == SIGTERM ? "p_straight_term" : "p_straight_kill");
    ASSERT_EQ(
        run_cli("run " + scene + " --steps " + std::to_string(end) + " --quiet --out " + straight.string() + set_args)
            .code,
        0);
    EXPECT_EQ(read_file(out / "diagnostics.csv"), read_file(straight / "diagnostics.csv")) << sig;
    EXPECT_EQ(listing(out), listing(straight)) << sig;
    char last[40];
    std::snprintf(last, sizeof last, "snapshot_%06lld.hdf5", static_cast<long long>(end));
    expect_same_snapshot(straight / last, out / last);
  }
}

}  // namespace
}  // namespace partix::test

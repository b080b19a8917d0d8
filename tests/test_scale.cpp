// `partix scale`: the table, scaling.csv and scaling.png at several thread
// counts, strong and weak, and its refusals.
#include <gtest/gtest.h>

#include <oneapi/tbb/info.h>
#include <cmath>
#include <sstream>
#include <vector>

#include "cli_util.hpp"
#include "partix/io/line_chart.hpp"

namespace {

namespace fs = std::filesystem;
using partix::test::read_file;
using partix::test::run_cli;
using partix::test::scratch;
using partix::test::shipped_scene;

struct Row {
  int threads = 0;
  long n = 0;
  std::string part;
  double seconds = 0, speedup = 0, efficiency = 0, serial = 0;
  int oversubscribed = 0;
};

std::vector<Row> read_rows(const fs::path& csv) {
  std::istringstream in(read_file(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "threads,n,part,seconds_per_step,speedup,efficiency,serial_fraction,oversubscribed");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row r;
    std::istringstream f(line);
    std::string cell;
    std::getline(f, cell, ',');
    r.threads = std::stoi(cell);
    std::getline(f, cell, ',');
    r.n = std::stol(cell);
    std::getline(f, r.part, ',');
    std::getline(f, cell, ',');
    r.seconds = std::stod(cell);
    std::getline(f, cell, ',');
    r.speedup = std::stod(cell);
    std::getline(f, cell, ',');
    r.efficiency = std::stod(cell);
    std::getline(f, cell, ',');
    r.serial = std::stod(cell);
    std::getline(f, cell, ',');
    r.oversubscribed = std::stoi(cell);
    rows.push_back(r);
  }
  return rows;
}

// Width and height from the PNG's IHDR chunk.
std::pair<int, int> png_size(const fs::path& p) {
  const std::string b = read_file(p);
  EXPECT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(b[at]) << 24) | (static_cast<unsigned char>(b[at + 1]) << 16) |
           (static_cast<unsigned char>(b[at + 2]) << 8) | static_cast<unsigned char>(b[at + 3]);
  };
  return {static_cast<int>(be32(16)), static_cast<int>(be32(20))};
}

const std::string kSmallFlock = " --set generators.0.count=3000 --steps 3 --warmup 1 --quiet";

TEST(Scale, StrongScalingTableCsvAndChart) {
  const fs::path out = scratch("scale_strong");
  const auto r = run_cli("scale " + shipped_scene("flock") + " --threads 1,2 --out " + out.string() + kSmallFlock);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_HAS(r.output, "final state: the same bits on every thread count");
  const std::vector<Row> rows = read_rows(out / "scaling.csv");
  bool step1 = false, step2 = false, boids2 = false;
  for (const Row& row : rows) {
    EXPECT_EQ(row.n, 3000);
    EXPECT_GT(row.seconds, 0.0);
    // Strong scaling: the efficiency is the speed-up over the ideal.
    EXPECT_NEAR(row.efficiency * row.threads, row.speedup, 1e-5 * row.speedup) << row.part;
    if (row.threads == 1) {
      EXPECT_NEAR(row.speedup, 1.0, 1e-12);
      EXPECT_TRUE(std::isnan(row.serial));
    } else {
      // Amdahl: 1 / S = s + (1 - s) / p.
      EXPECT_NEAR(1.0 / row.speedup, row.serial + (1.0 - row.serial) / 2.0, 1e-3 / row.speedup) << row.part;
    }
    step1 = step1 || (row.threads == 1 && row.part == "step");
    step2 = step2 || (row.threads == 2 && row.part == "step");
    boids2 = boids2 || (row.threads == 2 && row.part == "boids");
  }
  EXPECT_TRUE(step1 && step2 && boids2);
  // Each part is at most the whole step.
  for (const Row& row : rows) {
    double step = 0;
    for (const Row& s : rows)
      if (s.threads == row.threads && s.part == "step") step = s.seconds;
    EXPECT_LE(row.seconds, step * 1.01) << row.part;
  }
  EXPECT_EQ(png_size(out / "scaling.png"), std::make_pair(1400, 560));
}

TEST(Scale, WeakScalingGrowsTheCounts) {
  const fs::path out = scratch("scale_weak");
  const auto r =
      run_cli("scale " + shipped_scene("flock") + " --weak --threads 1,2 --out " + out.string() + kSmallFlock);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const Row& row : read_rows(out / "scaling.csv")) {
    EXPECT_EQ(row.n, 3000 * row.threads);
    // Weak scaling: the scaled speed-up is the efficiency times the ideal.
    EXPECT_NEAR(row.speedup, row.efficiency * row.threads, 1e-5 * row.speedup);
    // Gustafson: S = p - s (p - 1).
    if (row.threads == 2) {
      EXPECT_NEAR(row.speedup, 2.0 - row.serial, 1e-3);
    }
  }
}

TEST(Scale, MarksOversubscribedCounts) {
  const int cores = oneapi::tbb::info::default_concurrency();
  const fs::path out = scratch("scale_over");
  const auto r = run_cli("scale " + shipped_scene("flock") + " --threads 1," + std::to_string(cores + 1) + " --out " +
                         out.string() + kSmallFlock);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_HAS(r.output, "oversubscribed");
  for (const Row& row : read_rows(out / "scaling.csv")) EXPECT_EQ(row.oversubscribed, row.threads > cores ? 1 : 0);
}

TEST(Scale, RefusesBadInput) {
  const std::string flock = shipped_scene("flock");
  struct Case {
    std::string args, message;
  } cases[] = {
      {"scale " + flock + " --threads 2,1", "--threads: expected increasing counts"},
      {"scale " + flock + " --threads 0", "--threads: expected an integer in [1, 4096]"},
      {"scale " + flock + " --threads 1,,2", "--threads: expected an integer"},
      {"scale " + flock + " --steps 0", "--steps: expected an integer in [1,"},
      {"scale " + shipped_scene("kepler") + " --weak --threads 1,2", "no [[generators]] table has a count"},
      {"scale /nonexistent.toml --threads 1", "cannot open"},
      {"scale " + flock + " --threads 1 --set simulation.dt=-1", "simulation.dt"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_HAS(r.output, c.message);
  }
}

TEST(Scale, ChartDrawsSeriesLabelsAndRefusesBadSizes) {
  using namespace partix;
  ChartPanel p{"title", "x", "y", {}, 0.0, 0.0, {1, 2}};
  p.series.push_back({"a", {1, 2}, {1, 2}, chart_color(0), false});
  p.series.push_back({"ideal", {1, 2}, {1, 2.5}, {0, 0, 0}, true});
  const Image im = line_chart({p}, 400, 300);
  ASSERT_EQ(im.width, 400);
  std::size_t coloured = 0, dark = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* px = im.pixel(x, y);
      coloured += px[0] == chart_color(0)[0] && px[1] == chart_color(0)[1] && px[2] == chart_color(0)[2];
      dark += px[0] == 0 && px[1] == 0 && px[2] == 0;
    }
  EXPECT_GT(coloured, 200u);  // the series' line and markers
  EXPECT_GT(dark, 200u);      // the title, labels, legend text and the dashed ideal line
  EXPECT_THROW(line_chart({p}, 100, 300), std::invalid_argument);
  p.series[0].y.pop_back();
  EXPECT_THROW(line_chart({p}, 400, 300), std::invalid_argument);
}

}  // namespace

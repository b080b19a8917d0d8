// Snapshots written and read back (HDF5 in the GADGET-4 layout, CSV), the
// file generator, and the pictures: round trips exact, bad files refused
// with what was wrong, the density image centred on the mass.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "cli_util.hpp"
#include "partix/partix_scene.hpp"
#include "test_util.hpp"

namespace partix::test {
namespace {

// Masses that differ, a radius, a charge on one body: every kind of column.
constexpr const char* kMixed = R"(
[particles]
radius = 0.01
[[forces]]
type = "gravity"
[[generators]]
type = "plummer"
count = 500
[[bodies]]
position = [1, 2, 3]
velocity = [0.1, 0, 0]
mass = 0.25
set = { charge = -2.0 }
)";

std::unique_ptr<System> mixed() { return build_system(parse_scene(kMixed, "mixed.toml")); }

void expect_same_columns(const ParticleStore& s, const ParticleColumns& c, bool ids) {
  ASSERT_EQ(c.n, s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(c.position[static_cast<std::size_t>(k)][i], s.component(Attr::Position, k)[i]) << i;
      EXPECT_EQ(c.velocity[static_cast<std::size_t>(k)][i], s.component(Attr::Velocity, k)[i]) << i;
    }
    ASSERT_FALSE(c.mass.empty());
    EXPECT_EQ(c.mass[i], s.scalar(Attr::Mass)[i]);
    if (ids) {
      EXPECT_EQ(c.ids[i], s.ids()[i]);
    }
  }
  bool radius = false, charge = false;
  for (const auto& [a, v] : c.scalars) {
    radius |= a == Attr::Radius;
    charge |= a == Attr::Charge;
    for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(v[i], s.scalar(a)[i]);
  }
  EXPECT_TRUE(radius);
  EXPECT_TRUE(charge);
}

TEST(Outputs, Hdf5RoundTripIsExact) {
  auto sys = mixed();
  for (int k = 0; k < 3; ++k) sys->step();
  const fs::path p = scratch("round.hdf5");
  write_snapshot_hdf5(*sys, p.string(), {.length_in_cm = 3.085678e21});
  const ParticleColumns c = read_particle_file(p.string());
  expect_same_columns(sys->store(), c, true);
  EXPECT_EQ(c.time, sys->time());
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
}

TEST(Outputs, CsvRoundTripIsExact) {
  auto sys = mixed();
  sys->step();
  const fs::path p = scratch("round.csv");
  write_snapshot_csv(*sys, p.string());
  expect_same_columns(sys->store(), read_particle_file(p.string()), false);
}

// Each particle's component survives both formats and a file generator.
TEST(Outputs, ComponentsRoundTrip) {
  SceneDesc s;
  s.generators.push_back(DiskGalaxyDesc{.disk_count = 200,
                                        .bulge = {.count = 30, .mass = 0.1, .scale_radius = 0.2},
                                        .halo = {.count = 70, .mass = 2.0, .scale_radius = 3.0}});
  s.generators.push_back(PlummerDesc{.count = 10, .center = {20, 0, 0}});
  auto sys = build_system(s);
  ASSERT_TRUE(sys->store().has(Attr::Type));
  const std::uint8_t* t = sys->store().flags(Attr::Type);
  EXPECT_EQ(t[0], 2);
  EXPECT_EQ(t[200], 3);
  EXPECT_EQ(t[230], 1);
  EXPECT_EQ(t[300], 1);  // another generator's particles: PartType1
  for (const char* name : {"types.hdf5", "types.csv"}) {
    const fs::path p = scratch(name);
    if (std::string(name).ends_with(".csv"))
      write_snapshot_csv(*sys, p.string());
    else
      write_snapshot_hdf5(*sys, p.string());
    const ParticleColumns c = read_particle_file(p.string());
    ASSERT_EQ(c.types.size(), 310u) << name;
    // HDF5 groups by type (PartType1 first): compare by id.
    for (std::size_t i = 0; i < c.n; ++i) {
      const std::uint64_t id = c.ids.empty() ? i : c.ids[i];
      EXPECT_EQ(c.types[i], t[sys->store().find(id)]) << name << " particle " << i;
    }
  }
  // Only PartType1 particles: no type array.
  SceneDesc one;
  one.generators.push_back(PlummerDesc{.count = 10});
  EXPECT_FALSE(build_system(one)->store().has(Attr::Type));
  // A disk beside a Plummer sphere: the disk's particles are PartType2.
  SceneDesc mix;
  mix.generators.push_back(DiskGalaxyDesc{.disk_count = 20});
  mix.generators.push_back(PlummerDesc{.count = 10, .center = {30, 0, 0}});
  auto m = build_system(mix);
  ASSERT_TRUE(m->store().has(Attr::Type));
  EXPECT_EQ(m->store().flags(Attr::Type)[0], 2);
  EXPECT_EQ(m->store().flags(Attr::Type)[25], 1);
}

TEST(Outputs, UniformMassGoesToTheMassTable) {
  SceneDesc s;
  s.generators.push_back(PlummerDesc{.count = 100});
  auto sys = build_system(s);
  const fs::path p = scratch("uniform.hdf5");
  write_snapshot_hdf5(*sys, p.string());
  const ParticleColumns c = read_particle_file(p.string());
  EXPECT_TRUE(c.mass.empty());
  ASSERT_TRUE(c.uniform_mass.has_value());
  EXPECT_EQ(*c.uniform_mass, sys->store().uniform_mass());
}

// A file generator restarts a run from its snapshot: the same particles,
// the same forces, the same next step.
TEST(Outputs, FileGeneratorPlacesASnapshotExactly) {
  auto sys = mixed();
  sys->step();
  const fs::path dir = scratch("restart");
  fs::create_directories(dir);
  write_snapshot_hdf5(*sys, (dir / "snap.hdf5").string());
  const std::string scene = write_scene("restart/scene.toml", R"(
[simulation]
dt = 0.01
[[forces]]
type = "gravity"
[[generators]]
type = "file"
path = "snap.hdf5"
)");
  auto again = build_system(load_scene(scene));
  ASSERT_EQ(again->store().size(), sys->store().size());
  EXPECT_TRUE(again->store().has(Attr::Radius));
  EXPECT_TRUE(again->store().has(Attr::Charge));
  const ParticleStore& a = sys->store();
  const ParticleStore& b = again->store();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b.component(Attr::Position, 2)[i], a.component(Attr::Position, 2)[i]);
    EXPECT_EQ(b.scalar(Attr::Mass)[i], a.scalar(Attr::Mass)[i]);
    EXPECT_EQ(b.scalar(Attr::Charge)[i], a.scalar(Attr::Charge)[i]);
  }
}

TEST(Outputs, FileGeneratorReadsACsvTableWithOffsets) {
  const fs::path dir = scratch("table");
  fs::create_directories(dir);
  std::ofstream(dir / "solar.csv") << "# name-free table\nx, y, z, vx, vy, vz, mass\n0,0,0,0,0,0,1\n1,0,0,0,1,0,3e-6\n";
  const std::string scene = write_scene("table/scene.toml", R"(
[[generators]]
type = "file"
path = "solar.csv"
offset = [10, 0, 0]
velocity = [0, 0, 1]
)");
  auto sys = build_system(load_scene(scene));
  ASSERT_EQ(sys->store().size(), 2u);
  EXPECT_EQ(position(*sys, 1).x, 11.0);
  EXPECT_EQ(velocity(*sys, 1).y, 1.0);
  EXPECT_EQ(velocity(*sys, 1).z, 1.0);
  EXPECT_EQ(sys->store().scalar(Attr::Mass)[1], 3e-6);
}

std::string file_error(const std::string& name, const std::string& content, const std::string& extra = "") {
  const fs::path dir = scratch("bad_" + name);
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << content;
  const std::string scene =
      write_scene("bad_" + name + "/scene.toml", "[[generators]]\ntype = \"file\"\npath = \"" + name + "\"\n" + extra);
  try {
    build_system(load_scene(scene));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Outputs, BadCsvSaysFileLineAndColumn) {
  EXPECT_HAS(file_error("a.csv", "x,y\n1,2\n"), "missing column 'z'");
  EXPECT_HAS(file_error("a.csv", "x,y\n1,2\n"), "key 'generators[0].path'");
  EXPECT_HAS(file_error("b.csv", "x,y,z\n1,2,3\n4,nan,6\n"),
             "b.csv:3: column 'y': expected a finite number, got \"nan\"");
  EXPECT_HAS(file_error("c.csv", "x,y,z\n1,2,3\n4,5\n"), "c.csv:3: expected 3 values (as the header), got 2");
  EXPECT_HAS(file_error("d.csv", "x,y,z,colour\n1,2,3,4\n"), "unknown column 'colour'");
  EXPECT_HAS(file_error("e.csv", "x,y,z,vx\n1,2,3,4\n"), "expected all of vx, vy, vz or none");
  EXPECT_HAS(file_error("f.csv", "x,y,z,mass\n1,2,3,-1\n"), "mass -1 (expected > 0)");
  EXPECT_HAS(file_error("g.csv", ""), "empty file");
  EXPECT_HAS(file_error("h.csv", "x,y,z\n"), "no particles");
  EXPECT_HAS(file_error("t.txt", "x,y,z\n"), "cannot tell the format from the extension '.txt'");
  EXPECT_EQ(file_error("bom.csv", "\xEF\xBB\xBFx,y,z\n+1,2,3\n"), "");  // a spreadsheet's export
  EXPECT_HAS(file_error("i.csv", "x,y,z\n1,2,3\n", "part_types = [1]\n"), "only HDF5 files have part types");
}

TEST(Outputs, TruncatedOrForeignHdf5IsRefused) {
  auto sys = mixed();
  const fs::path p = scratch("whole.hdf5");
  write_snapshot_hdf5(*sys, p.string());
  const std::string whole = read_file(p);
  // Cut where the datasets are: the superblock survives, the data does not.
  const std::string m = file_error("cut.hdf5", whole.substr(0, whole.size() / 2));
  EXPECT_HAS(m, "cut.hdf5");
  EXPECT_HAS(m, "truncated or corrupt");
  EXPECT_HAS(file_error("text.hdf5", "x,y,z\n1,2,3\n"), "not an HDF5 file");
  EXPECT_HAS(file_error("whole.hdf5", whole, "part_types = [3]\n"), "no group /PartType3");
}

TEST(Outputs, MissingFileNamesIt) {
  const std::string scene = write_scene("missing.toml", "[[generators]]\ntype = \"file\"\npath = \"nowhere.h5\"\n");
  try {
    load_scene(scene);
    ADD_FAILURE() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "nowhere.h5: no such file");
    EXPECT_HAS(std::string(e.what()), "missing.toml:3");
  }
}

// The brightest pixel of the projected density is where the mass is
// densest: the centre of a Plummer sphere placed off the origin.
// Far-off particles (an escaper at 1e300) and any extent stay off the
// picture without overflowing a pixel coordinate.
TEST(Outputs, FarParticlesAreSafe) {
  SceneDesc s;
  s.generators.push_back(PlummerDesc{.count = 1000});
  s.bodies.push_back({.position = {1e300, -1e300, 1e300}, .velocity = {1e300, 1e300, 0}});
  auto sys = build_system(s);
  for (RenderView view : {RenderView::XY, RenderView::Perspective})
    for (RenderColor color : {RenderColor::Density, RenderColor::Speed, RenderColor::Heading}) {
      const Image img = render(RenderInput::of(sys->store()),
                               {.view = view, .color = color, .width = 64, .height = 64, .extent = 1e-3});
      EXPECT_EQ(img.rgb.size(), 64u * 64u * 3u);
    }
}

TEST(Outputs, DensityImagePeaksAtThePlummerCentre) {
  SceneDesc s;
  s.generators.push_back(PlummerDesc{.count = 50000, .center = {3.0, -2.0, 1.0}});
  auto sys = build_system(s);
  for (RenderView view : {RenderView::XY, RenderView::XZ, RenderView::Perspective}) {
    const Image img = render(RenderInput::of(sys->store()), {.view = view, .width = 96, .height = 64, .extent = 4.0});
    int best = -1, bx = 0, by = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const std::uint8_t* p = img.pixel(x, y);
        const int v = p[0] + p[1] + p[2];
        if (v > best) best = v, bx = x, by = y;
      }
    // The view is centred on the median particle; the centre is 4 / 32
    // length units a pixel: within 2 pixels is within a quarter of the core.
    EXPECT_NEAR(bx, 48, 2) << static_cast<int>(view);
    EXPECT_NEAR(by, 32, 2) << static_cast<int>(view);
    EXPECT_GT(best, 3 * 200);
    // The corners are empty sky.
    EXPECT_EQ(img.pixel(0, 0)[0] + img.pixel(0, 0)[1], 0);
  }
}

TEST(Outputs, ImagesAreTheSameBitsOnAnyThreadCount) {
  SceneDesc s;
  s.generators.push_back(PlummerDesc{.count = 20000});
  auto sys = build_system(s);
  for (RenderColor color : {RenderColor::Density, RenderColor::Speed, RenderColor::Heading}) {
    // 2048 px: dots of 4 px cross the 16-row bands.
    const RenderOptions o{.color = color, .width = 2048, .height = 1200};
    Image one, many;
    {
      oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism, 1);
      one = render(RenderInput::of(sys->store()), o);
    }
    oneapi::tbb::task_arena arena(8);
    arena.execute([&] { many = render(RenderInput::of(sys->store()), o); });
    EXPECT_EQ(one.rgb, many.rgb);
  }
}

TEST(Outputs, PngIsWrittenWhole) {
  Image img{4, 2, std::vector<std::uint8_t>(24, 200)};
  const fs::path p = scratch("tiny.png");
  write_png(img, p.string());
  const std::string bytes = read_file(p);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_THROW(write_png(img, "/nonexistent/dir/x.png"), OutputError);
  EXPECT_THROW(render(RenderInput{}, {.width = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace partix::test

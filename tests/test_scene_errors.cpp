#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "partix/partix_scene.hpp"

namespace partix {
namespace {

// Parses text as scene "bad.toml" and returns the error message ("" if it
// loaded).
std::string error_of(const std::string& text, std::vector<std::string> sets = {}) {
  try {
    const SceneDesc s = parse_scene(text, "bad.toml", sets);
    build_system(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

TEST(SceneErrors, UnknownKeyNamesFileLineAndKey) {
  const std::string m = error_of("[simulation]\ndt = 0.1\ndtt = 0.2\n");
  EXPECT_HAS(m, "bad.toml:3:");
  EXPECT_HAS(m, "'simulation.dtt'");
  EXPECT_HAS(m, "unknown key");
  EXPECT_HAS(error_of("colour = 3\n"), "'colour': unknown key");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"uniform\"\ngee = [0,0,1]\n"), "bad.toml:3:7: key 'forces[0].gee'");
}

TEST(SceneErrors, WrongTypeSaysWhatWasExpected) {
  const std::string m = error_of("[simulation]\ndt = \"fast\"\n");
  EXPECT_HAS(m, "bad.toml:2:");
  EXPECT_HAS(m, "'simulation.dt'");
  EXPECT_HAS(m, "expected a number > 0, got \"fast\"");
  EXPECT_HAS(error_of("[simulation]\nsteps = 1.5\n"), "expected an integer");
  EXPECT_HAS(error_of("[[bodies]]\nposition = [1, 2]\n"), "expected an array of 3 numbers");
  EXPECT_HAS(error_of("[[bodies]]\nposition = [0,0,0]\npinned = 1\n"), "expected true or false");
  EXPECT_HAS(error_of("simulation = 3\n"), "expected a table");
}

TEST(SceneErrors, OutOfRangeValues) {
  EXPECT_HAS(error_of("[simulation]\ndt = 0\n"), "bad.toml:2:6: key 'simulation.dt': expected a number > 0, got 0");
  EXPECT_HAS(error_of("[simulation]\ndt = -0.5\n"), "got -0.5");
  EXPECT_HAS(error_of("[particles]\nmass = -1\n"), "key 'particles.mass': expected a number > 0, got -1");
  EXPECT_HAS(error_of("[[bodies]]\nposition = [0,0,0]\nmass = -2.0\n"), "key 'bodies[0].mass'");
  EXPECT_HAS(error_of("[[colliders]]\ntype = \"plane\"\nrestitution = 1.5\n"), "expected a number in [0, 1]");
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"verlet2\"\n"),
             "expected one of \"backward-euler\", \"blanes-moan6\", \"block-leapfrog\", \"boris\", \"bs32\"");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"orbit\"\neccentricity = 1.0\n"), "in [0, 1)");
  EXPECT_HAS(error_of("[cull]\nbounds_min = [0,0,0]\nbounds_max = [1,-1,1]\n"), "below the maximum");
}

TEST(SceneErrors, MissingRequiredFields) {
  EXPECT_HAS(error_of("[[bodies]]\nvelocity = [0,0,0]\n"),
             "bad.toml:1:1: key 'bodies[0].position': missing required key");
  EXPECT_HAS(error_of("[[forces]]\ngm = 1.0\n"), "key 'forces[0].type': missing required key");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"springs\"\npairs = [[0, 1]]\n"),
             "'forces[0].stiffness': missing required key");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"central\"\n"), "'forces[0].gm': missing required key");
  EXPECT_HAS(error_of("[[emitters]]\nspeed = 1\n"), "'emitters[0].rate': missing required key");
}

TEST(SceneErrors, SpringPairsMustNameParticles) {
  const std::string m =
      error_of("[[bodies]]\nposition = [0,0,0]\n[[forces]]\ntype = \"springs\"\nstiffness = 1\npairs = [[0, 1]]\n");
  EXPECT_HAS(m, "bad.toml:6:9: key 'forces[0].pairs'");  // at the value
  EXPECT_HAS(m, "pair [0, 1]");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"springs\"\nstiffness = 1\npairs = [[0, -1]]\n"), "indices >= 0");
}

TEST(SceneErrors, GravityAndGalaxyKeys) {
  EXPECT_HAS(error_of("[[forces]]\ntype = \"gravity\"\ntheta = 1.5\n"),
             "bad.toml:3:9: key 'forces[0].theta': expected a number in [0, 1.15], got 1.5");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"gravity\"\nsolver = \"fmm\"\n"),
             "expected one of \"barnes-hut\", \"direct\"");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"gravity\"\nsoftening = -0.1\n"),
             "'forces[0].softening': expected a number >= 0");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"gravity\"\nleaf_size = 0\n"),
             "'forces[0].leaf_size': expected an integer in [1, 1024]");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"gravity\"\nG = 0\n"), "'forces[0].G': expected a number > 0");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"plummer\"\ncount = 0\n"),
             "'generators[0].count': expected an integer in [1,");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"plummer\"\nradius = 1\n"), "'generators[0].radius': unknown key");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"disk_galaxy\"\nbulge_count = 10\n"),
             "'generators[0].bulge_mass': a component needs both a count > 0 and a mass > 0");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"disk_galaxy\"\nhalo_profile = \"nfw\"\n"),
             "expected one of \"hernquist\", \"plummer\"");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"disk_galaxy\"\ndispersion = 1\n"), "in [0, 1)");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"galaxy_pair\"\npericenter = 5\nseparation = 2\n"),
             "'generators[0].separation': expected a number >= 5");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"galaxy_pair\"\nspin2 = [0, 0, 0]\n"),
             "'generators[0].spin2': expected a non-zero axis");
}

TEST(SceneErrors, BoidsAndFlockKeys) {
  const std::string boids = "[[forces]]\ntype = \"boids\"\n";
  EXPECT_HAS(error_of(boids + "radius = 0\n"), "bad.toml:3:10: key 'forces[0].radius': expected a number > 0, got 0");
  EXPECT_HAS(error_of(boids + "radius = 1\nseparation_radius = 2\n"),
             "'forces[0].separation_radius': expected a number in [0, 1]");
  EXPECT_HAS(error_of(boids + "fov_angle = 200\n"), "'forces[0].fov_angle': expected a number in (0, 180]");
  EXPECT_HAS(error_of(boids + "min_speed = 2\nmax_speed = 1\n"), "'forces[0].max_speed': expected a number >= 2");
  EXPECT_HAS(error_of(boids + "noise = 1.5\n"), "'forces[0].noise': expected a number in [0, 1]");
  EXPECT_HAS(error_of(boids + "dimensions = 4\n"), "'forces[0].dimensions': expected an integer in [2, 3]");
  EXPECT_HAS(error_of(boids + "boundary = \"torus\"\n"), "expected one of \"periodic\", \"walls\", \"open\"");
  EXPECT_HAS(error_of(boids + "radius = 3\nbox_max = [5, 10, 10]\n"), "at least twice the interaction radius");
  EXPECT_HAS(error_of(boids + "topological = -1\n"), "'forces[0].topological': expected an integer in [0, 1000]");
  EXPECT_HAS(error_of(boids + "cohesion = \"strong\"\n"), "expected a number >= 0, got \"strong\"");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"uniform_box\"\ncount = 0\n"),
             "'generators[0].count': expected an integer in [1,");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"uniform_box\"\nmin = [1, 0, 0]\nmax = [0, 1, 1]\n"),
             "'generators[0].max'");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"uniform_box\"\nspeed = -1\n"),
             "'generators[0].speed': expected a number >= 0");
}

TEST(SceneErrors, TomlSyntaxError) {
  const std::string m = error_of("[simulation\ndt = 1\n");
  EXPECT_HAS(m, "bad.toml:1:");
  EXPECT_HAS(m, "TOML syntax error");
}

TEST(SceneErrors, OverridesAreValidatedAndNamed) {
  EXPECT_HAS(error_of("[simulation]\ndt = 0.1\n", {"simulation.dt=-1"}),
             "--set simulation.dt=-1: key 'simulation.dt': expected a number > 0");
  EXPECT_HAS(error_of("", {"simulation.colour=3"}), "'simulation.colour': unknown key");
  EXPECT_HAS(error_of("", {"nonsense"}), "expected section.key=value");
  EXPECT_HAS(error_of("[[forces]]\ntype = \"uniform\"\n", {"forces.3.g=[0,0,1]"}), "not an index");
  // Unquoted strings are taken as strings; good values load.
  EXPECT_EQ(error_of("[[forces]]\ntype = \"uniform\"\n", {"simulation.integrator=rk4", "forces.0.g=[0,0,-1]"}), "");
  const SceneDesc s = parse_scene("", "x", std::vector<std::string>{"simulation.integrator=rk4", "simulation.steps=5"});
  EXPECT_EQ(s.system.integrator, "rk4");
  EXPECT_EQ(s.steps, 5);
}

TEST(SceneErrors, ShippedScenesAreValid) {
  for (const char* name : {"fountain", "rope", "kepler", "oscillator"})
    EXPECT_NO_THROW(build_system(load_scene(std::string(PARTIX_SCENES) + "/" + name + ".toml"))) << name;
  EXPECT_THROW(load_scene("/no/such/file.toml"), SceneError);
}

}  // namespace
}  // namespace partix

namespace partix {
namespace {

// Electromagnetism: every key of coulomb and em_field validated with the
// file, line and key path.
TEST(SceneErrors, CoulombKeys) {
  const std::string f = "[[forces]]\ntype = \"coulomb\"\n";
  EXPECT_HAS(error_of(f + "k = 0\n"), "bad.toml:3:5: key 'forces[0].k': expected a number > 0");
  EXPECT_HAS(error_of(f + "softening = -1\n"), "'forces[0].softening': expected a number >= 0");
  EXPECT_HAS(error_of(f + "theta = 1.0\n"), "'forces[0].theta': expected a number in (0, 1)");
  EXPECT_HAS(error_of(f + "solver = \"fmm\"\n"), "'forces[0].solver': expected one of \"tree\", \"direct\"");
  EXPECT_HAS(error_of(f + "order = 4\n"), "'forces[0].order'");
  EXPECT_HAS(error_of(f + "leaf_size = 0\n"), "'forces[0].leaf_size'");
  EXPECT_HAS(error_of(f + "quadrupole = true\n"), "'forces[0].quadrupole': unknown key");
  // A charge given where no kernel reads one is still a valid attribute;
  // a charge of the wrong type is not.
  EXPECT_HAS(error_of(f + "[[bodies]]\nposition = [0, 0, 0]\nset = { charge = \"plus\" }\n"), "'bodies[0].set.charge'");
}

TEST(SceneErrors, GranularKeys) {
  const std::string grains = "[particles]\nradius = 0.1\n[[bodies]]\nposition = [0, 0, 1]\n";
  const std::string f = grains + "[[forces]]\ntype = \"granular\"\n";
  EXPECT_HAS(error_of(f), "bad.toml:5:1: key 'forces[0].stiffness': missing required key");
  EXPECT_HAS(error_of(f + "stiffness = -1\n"), "bad.toml:7:13: key 'forces[0].stiffness': expected a number > 0");
  EXPECT_HAS(error_of(f + "model = \"dmt\"\n"), "'forces[0].model': expected one of \"hooke\", \"hertz\"");
  EXPECT_HAS(error_of(f + "model = \"hertz\"\n"), "'forces[0].youngs_modulus': missing required key");
  EXPECT_HAS(error_of(f + "model = \"hertz\"\nstiffness = 1\nyoungs_modulus = 1\n"), "not both");
  EXPECT_HAS(error_of(f + "model = \"hertz\"\nyoungs_modulus = 1e6\npoisson_ratio = 0.5\n"),
             "'forces[0].poisson_ratio': expected a number in [0, 0.5)");
  EXPECT_HAS(error_of(f + "stiffness = 1\nyoungs_modulus = 1\n"),
             "'forces[0].youngs_modulus': expected only with model");
  EXPECT_HAS(error_of(f + "stiffness = 1\nrestitution = 0\n"),
             "'forces[0].restitution': expected a number in [0.01, 1]");
  EXPECT_HAS(error_of(f + "stiffness = 1\nrestitution = 0.5\nnormal_damping = 1\n"), "not both");
  EXPECT_HAS(error_of(f + "stiffness = 1\nfriction = -0.1\n"), "'forces[0].friction': expected a number >= 0");
  EXPECT_HAS(error_of(f + "stiffness = 1\nlimit_damping = 1\n"), "expected true or false");
  EXPECT_HAS(error_of(f + "stiffness = 1\nperiodic = \"xw\"\n"), "'forces[0].periodic': expected a subset of \"xyz\"");
  EXPECT_HAS(error_of(f + "stiffness = 1\nperiodic = \"x\"\n"), "'forces[0].box_min': missing required key");
  EXPECT_HAS(error_of(f + "stiffness = 1\nfrction = 0.1\n"), "'forces[0].frction': unknown key");
  const std::string w = f + "stiffness = 1\n[[forces.walls]]\n";
  EXPECT_HAS(error_of(w), "'forces[0].walls[0].type': missing required key");
  EXPECT_HAS(error_of(w + "type = \"cone\"\n"), "expected one of \"plane\", \"box\", \"sphere\", \"cylinder\"");
  EXPECT_HAS(error_of(w + "type = \"plane\"\nnormal = [0, 0, 0]\n"),
             "'forces[0].walls[0].normal': expected a non-zero vector");
  EXPECT_HAS(error_of(w + "type = \"box\"\nmin = [0, 0, 0]\n"), "'forces[0].walls[0].max': missing required key");
  EXPECT_HAS(error_of(w + "type = \"box\"\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n"), "'forces[0].walls[0].max'");
  EXPECT_HAS(error_of(w + "type = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\ninside = false\nopen_top = true\n"),
             "'forces[0].walls[0].open_top': expected only on a container");
  EXPECT_HAS(error_of(w + "type = \"sphere\"\n"), "'forces[0].walls[0].radius': missing required key");
  EXPECT_HAS(error_of(w + "type = \"cylinder\"\nradius = 1\nheight = -1\n"),
             "'forces[0].walls[0].height': expected a number > 0");
  EXPECT_HAS(error_of(w + "type = \"plane\"\nradius = 1\n"), "'forces[0].walls[0].radius': unknown key");
  // Contacts need radii, and the step must resolve them.
  EXPECT_HAS(error_of("[[bodies]]\nposition = [0, 0, 1]\n[[forces]]\ntype = \"granular\"\nstiffness = 1\n"),
             "particles need radii");
  EXPECT_HAS(error_of(f + "stiffness = 1\n"), "simulation.neighbor_skin: granular contacts need a neighbour skin");
  EXPECT_HAS(error_of("[simulation]\ndt = 1\nneighbor_skin = 0.01\n" + f + "stiffness = 1\n"),
             "simulation.dt: too large for the granular");
  // Integrators that cannot carry the spins or need Jacobians are refused.
  EXPECT_HAS(
      error_of("[simulation]\nintegrator = \"boris\"\ndt = 1e-4\nneighbor_skin = 0.01\n" + f + "stiffness = 1\n"),
      "'boris' does not integrate");
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"backward-euler\"\ndt = 1e-4\nneighbor_skin = 0.01\n" + f +
                      "stiffness = 1\n"),
             "cannot supply a Jacobian");
}

TEST(SceneErrors, GrainLatticeKeys) {
  const std::string g = "[[generators]]\ntype = \"grain_lattice\"\n";
  EXPECT_HAS(error_of(g + "counts = [1, 2]\nradius_min = 0.1\n"), "'generators[0].counts': expected 3 integers");
  EXPECT_HAS(error_of(g + "counts = [1, 2.5, 1]\nradius_min = 0.1\n"), "expected whole numbers");
  EXPECT_HAS(error_of(g + "counts = [1, 0, 1]\nradius_min = 0.1\n"), "'generators[0].counts'");
  EXPECT_HAS(error_of(g + "jitter = 1\nradius_min = 0.1\n"), "'generators[0].jitter': expected a number in [0, 1)");
  EXPECT_HAS(error_of(g + "radius_min = 0.2\nradius_max = 0.1\n"),
             "'generators[0].radius_max': expected a number >= radius_min");
  EXPECT_HAS(error_of(g + "radius_max = 0.1\n"), "'generators[0].radius_max': expected radius_min with it");
  EXPECT_HAS(error_of(g + "radius_min = 0.6\n"), "spacing 1 is below the largest diameter 1.2");
  EXPECT_HAS(error_of(g), "grains need a radius");
}

TEST(SceneErrors, PbfAndFluidBlockKeys) {
  const std::string sie = "[simulation]\nintegrator = \"semi-implicit-euler\"\n";
  const std::string block =
      sie + "[[generators]]\ntype = \"fluid_block\"\nmax = [0.1, 0.1, 0.1]\nspacing = 0.01\ndensity = 1000.0\n";
  const std::string pbf = "[[forces]]\ntype = \"pbf\"\n";
  EXPECT_HAS(error_of(pbf), "'forces[0].smoothing_length': missing required key (expected a number > 0)");
  EXPECT_HAS(error_of(pbf + "smoothing_length = -1\n"), "bad.toml:3:20: key 'forces[0].smoothing_length'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\niterations = 0\n"), "'forces[0].iterations'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nartificial_pressure_radius = 1.0\n"),
             "'forces[0].artificial_pressure_radius': expected a number in (0, 1)");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nxsph_viscosity = 2\n"), "'forces[0].xsph_viscosity'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nvorticity = -1\n"), "'forces[0].vorticity'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nviscosity = 0.1\n"), "'forces[0].viscosity': unknown key");
  // h against the spacing the masses and rest density give (0.01 here).
  EXPECT_HAS(error_of(block + pbf + "smoothing_length = 0.05\n"),
             "bad.toml:10:20: key 'forces[0].smoothing_length': h = 0.05 is 5 particle spacings");
  // A scene that starts empty and pours: the emitter's particles count.
  EXPECT_HAS(
      error_of(sie + "[particles]\nmass = 1e-6\n[[emitters]]\nrate = 10.0\n" + pbf + "smoothing_length = 0.05\n"),
      "'forces[0].smoothing_length': h = 0.05 is 50 particle spacings");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nrelaxation = 0\n"), "'forces[0].relaxation'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nartificial_pressure_exponent = 9\n"),
             "'forces[0].artificial_pressure_exponent'");
  EXPECT_HAS(error_of(pbf + "smoothing_length = 0.02\nunilateral = 1\n"), "'forces[0].unilateral'");
  EXPECT_EQ(error_of(block + pbf + "smoothing_length = 0.02\n"), "");
  const std::string other = block.substr(sie.size());
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"dopri5\"\n" + other + pbf + "smoothing_length = 0.02\n"),
             "simulation.integrator is 'dopri5', expected \"semi-implicit-euler\"");
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"leapfrog\"\n" + other + pbf + "smoothing_length = 0.02\n"),
             "bad.toml:9:8: key 'forces[0].type': pbf projects the positions semi-implicit Euler predicts");
  const std::string g = "[[generators]]\ntype = \"fluid_block\"\n";
  EXPECT_HAS(error_of(g + "spacing = 2\n"), "'generators[0].spacing': expected at most the block's smallest side (1)");
  EXPECT_HAS(error_of(g + "spacing = 0\n"), "'generators[0].spacing'");
  EXPECT_HAS(error_of(g + "min = [0, 0, 2]\n"), "'generators[0].max'");
  EXPECT_HAS(error_of(g + "density = -3\n"), "'generators[0].density'");
}

TEST(SceneErrors, SocialForceAndCrowdKeys) {
  const std::string f = "[[forces]]\ntype = \"social_force\"\n";
  const std::string crowd = "[[generators]]\ntype = \"crowd\"\nregion = [0, 0, 10, 10]\ncount = 20\n";
  const std::string walls = "[[forces.walls]]\npoints = [0, 0, 10, 0, 10, 10, 0, 10]\nclosed = true\n";
  const std::string exits = "[[forces.exits]]\nname = \"door\"\npoints = [11, 0, 11, 10]\n";
  EXPECT_HAS(error_of(f), "'forces[0].exits': expected exits (agents walk to the nearest) or a fixed direction");
  EXPECT_HAS(error_of(f + "range = 0\ndirection = [1, 0, 0]\n"), "'forces[0].range'");
  EXPECT_HAS(error_of(f + "anisotropy = 2\ndirection = [1, 0, 0]\n"), "'forces[0].anisotropy'");
  EXPECT_HAS(error_of(f + "wall_guard = 1\ndirection = [1, 0, 0]\n"), "'forces[0].wall_guard'");
  EXPECT_HAS(error_of(f + "direction = [0, 0, 1]\n"),
             "'forces[0].direction': expected a direction with x or y nonzero");
  EXPECT_HAS(error_of(f + "[[forces.walls]]\npoints = [0, 0, 1]\n"),
             "key 'forces[0].walls[0].points': expected an even number of coordinates");
  EXPECT_HAS(error_of(f + "[[forces.walls]]\npoints = [0, 0, 1, 1]\nclosd = true\n"),
             "'forces[0].walls[0].closd': unknown key");
  EXPECT_HAS(error_of(f + "[[forces.exits]]\npoints = [0, 0, 1, 1]\n"), "'forces[0].exits[0].name': required");
  EXPECT_HAS(error_of(f + "[[forces.exits]]\nname = \"a b\"\npoints = [0, 0, 1, 1]\n"), "expected letters, digits");
  EXPECT_HAS(error_of(f + exits + exits), "exit 'door' is named twice");
  const std::string door = "[[forces.doors]]\nname = \"d1\"\npoints = [5, 0, 5, 10]\n";
  EXPECT_HAS(error_of(f + exits + door + door), "door 'd1' is named twice");
  EXPECT_HAS(error_of(f + exits + "[[forces.doors]]\npoints = [5, 0, 5, 10]\n"),
             "'forces[0].doors[0].name': required: the door's name");
  EXPECT_HAS(error_of(f + exits + "[[forces.doors]]\nname = \"d\"\npoints = [5, 0, 5, 0]\n"),
             "expected a door of length > 0");
  EXPECT_HAS(error_of(f + "[[forces.exits]]\nname = \"e\"\npoints = [0, 0, 1, 1, 2, 2]\n"),
             "'forces[0].exits[0].points': expected 2 points");
  EXPECT_HAS(error_of(f + "svg = \"missing.svg\"\n"), "'forces[0].svg': ");
  EXPECT_HAS(error_of(f + "svg = \"missing.svg\"\n"), "cannot open the plan");
  // A closed room holds its agents: no way to the exit.
  EXPECT_HAS(error_of(crowd + f + walls + exits), "cannot reach any exit");
  EXPECT_EQ(error_of(crowd + f + exits), "");
  EXPECT_HAS(error_of("[particles]\nradius = 0.3\n[[bodies]]\nposition = [5, 0.05, 0]\n" + f + walls + exits),
             "is inside a wall");
  EXPECT_HAS(error_of(f + "field_resolution = 0.5\n" + exits + crowd), "field_resolution: 0.5 m is too coarse");
  const std::string g = "[[generators]]\ntype = \"crowd\"\n";
  EXPECT_HAS(error_of(g + "count = 3\n"), "'generators[0].region': missing required key");
  EXPECT_HAS(error_of(g + "region = [0, 0, 10]\ncount = 3\n"),
             "'generators[0].region': expected [xmin, ymin, xmax, ymax]");
  EXPECT_HAS(error_of(g + "region = [0, 0, 10, 10]\n"), "expected exactly one of count and density");
  EXPECT_HAS(error_of(g + "region = [0, 0, 10, 10]\ncount = 3\ndensity = 1\n"),
             "expected exactly one of count and density");
  EXPECT_HAS(error_of(g + "region = [0, 0, 10, 10]\ncount = 3\nradius_max = 0.2\n"),
             "'generators[0].radius_max': expected at least radius_min");
  EXPECT_HAS(error_of(g + "region = [0, 0, 10, 10]\ncount = 3\n"), "crowd places agents for a social_force kernel");
  EXPECT_HAS(error_of(f + exits + g + "region = [0, 0, 10, 10]\ndensity = 4\n"),
             "'generators[0].density': the agents would cover");
}

TEST(SceneErrors, EmFieldKeys) {
  const std::string f = "[[forces]]\ntype = \"em_field\"\n";
  EXPECT_HAS(error_of(f), "bad.toml:1:1: key 'forces[0].electric': missing required key");
  EXPECT_HAS(error_of(f + "electric = \"radial\"\n"), "'forces[0].electric': expected one of \"none\", \"uniform\"");
  EXPECT_HAS(error_of(f + "magnetic = \"uniform\"\n"), "'forces[0].B': missing required key");
  EXPECT_HAS(error_of(f + "B = [0, 0]\n"), "'forces[0].B'");
  EXPECT_HAS(error_of(f + "electric = \"quadrupole\"\nV0 = 1\nd = 0\n"), "'forces[0].d': expected a number > 0");
  EXPECT_HAS(error_of(f + "magnetic = \"bottle\"\nB0 = 1\nL = -2\n"), "'forces[0].L': expected a number > 0");
  EXPECT_HAS(error_of(f + "E = [1, 0, 0]\nV0 = 2\n"),
             "'forces[0].V0': applies to electric = \"quadrupole\" only (here electric = \"uniform\")");
  EXPECT_HAS(error_of(f + "B = [0, 0, 1]\nmoment = [0, 0, 1]\n"),
             "'forces[0].moment': applies to magnetic = \"dipole\"");
  EXPECT_HAS(error_of(f + "electric = \"harmonic\"\n"), "'forces[0].stiffness': missing required key");
  EXPECT_HAS(error_of(f + "B = [0, 0, 1]\ncentre = [0, 0, 0]\n"), "'forces[0].centre': unknown key");
  // Implicit methods need every kernel's Jacobian.
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"backward-euler\"\n" + f + "B = [0, 0, 1]\n"), "em_field");
}

}  // namespace
}  // namespace partix

namespace partix {
namespace {

TEST(SceneErrors, OutputFormatFramesAndUnitsKeys) {
  EXPECT_HAS(error_of("[output]\nformat = \"vtk\"\n"),
             "bad.toml:2:10: key 'output.format': expected one of \"hdf5\", \"csv\"");
  EXPECT_HAS(error_of("[output]\nframes_every = -1\n"), "'output.frames_every': expected an integer");
  EXPECT_HAS(error_of("[output]\nframes_view = \"top\"\n"), "'output.frames_view': expected one of \"xy\"");
  EXPECT_HAS(error_of("[output]\nframes_color = \"red\"\n"), "'output.frames_color': expected one of \"density\"");
  EXPECT_HAS(error_of("[output]\nframes_size = [100]\n"), "'output.frames_size': expected [width, height]");
  EXPECT_HAS(error_of("[output]\nframes_size = [100.5, 20]\n"), "'output.frames_size': expected [width, height]");
  EXPECT_HAS(error_of("[output]\nframes_size = [0, 20]\n"), "'output.frames_size'");
  EXPECT_HAS(error_of("[output]\nframes_extent = -1\n"), "'output.frames_extent': expected a number >= 0");
  EXPECT_HAS(error_of("[units]\nlength_in_cm = 0\n"), "bad.toml:2:16: key 'units.length_in_cm': expected a number > 0");
  EXPECT_HAS(error_of("[units]\nmass_in_g = \"solar\"\n"), "'units.mass_in_g': expected a number");
  EXPECT_HAS(error_of("[units]\ntime_in_s = 1\n"), "'units.time_in_s': unknown key");
}

TEST(SceneErrors, FileGeneratorKeys) {
  const std::string head = "[[generators]]\ntype = \"file\"\n";
  EXPECT_HAS(error_of(head), "bad.toml:1:1: key 'generators[0].path': missing required key");
  EXPECT_HAS(error_of(head + "path = 3\n"), "'generators[0].path': expected a string");
  EXPECT_HAS(error_of(head + "path = \"none.hdf5\"\n"),
             "bad.toml:3:8: key 'generators[0].path': none.hdf5: no such file");
  EXPECT_HAS(error_of(head + "path = \"x.csv\"\nformat = \"vtk\"\n"),
             "'generators[0].format': expected one of \"auto\"");
  EXPECT_HAS(error_of(head + "path = \"x.h5\"\npart_types = [6]\n"), "'generators[0].part_types'");
  EXPECT_HAS(error_of(head + "path = \"x.h5\"\npart_types = [1, 1]\n"), "group 1 listed twice");
  EXPECT_HAS(error_of(head + "path = \"x.h5\"\npart_types = []\n"), "expected at least one group");
  EXPECT_HAS(error_of(head + "path = \"x.h5\"\noffset = [1, 2]\n"), "'generators[0].offset'");
}

}  // namespace
}  // namespace partix

namespace partix {
namespace {

// validate reports every error of a file, in file order, the first per key.
TEST(SceneErrors, EveryErrorOfAFileAtOnce) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("partix_many_" + std::to_string(::getpid()) + ".toml")).string();
  std::ofstream(path) << "[simulation]\ndt = -0.5\nsteps = \"many\"\nintegrater = \"rk4\"\n"
                         "[output]\nformat = \"vtk\"\n"
                         "[[forces]]\ntype = \"gravity\"\ntheta = 7\n"
                         "[[generators]]\ntype = \"plummer\"\ncount = -3\ncolour = 1\n";
  const std::vector<std::string> e = scene_file_errors(path);
  ASSERT_EQ(e.size(), 7u);
  EXPECT_HAS(e[0], ":2:6: key 'simulation.dt': expected a number > 0");
  EXPECT_HAS(e[1], ":3:9: key 'simulation.steps'");
  EXPECT_HAS(e[2], ":4:14: key 'simulation.integrater': unknown key");
  EXPECT_HAS(e[3], ":6:10: key 'output.format'");
  EXPECT_HAS(e[4], ":9:9: key 'forces[0].theta'");
  EXPECT_HAS(e[5], ":12:9: key 'generators[0].count'");
  EXPECT_HAS(e[6], ":13:10: key 'generators[0].colour': unknown key");
  // A clean file has none; a syntax error is the one error.
  std::ofstream(path) << "[simulation]\ndt = 0.1\n[[bodies]]\nposition = [0, 0, 0]\n";
  EXPECT_TRUE(scene_file_errors(path).empty());
  std::ofstream(path) << "[simulation\ndt = 0.1\n";
  ASSERT_EQ(scene_file_errors(path).size(), 1u);
  EXPECT_HAS(scene_file_errors(path)[0], "TOML syntax error");
  // The same messages as the run's first error (which stops there).
  std::ofstream(path) << "[simulation]\ndt = -0.5\nsteps = \"many\"\n";
  try {
    load_scene(path);
    ADD_FAILURE();
  } catch (const SceneError& x) {
    EXPECT_EQ(std::string(x.what()), scene_file_errors(path)[0]);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace partix

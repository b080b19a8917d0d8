// The plug-in registry: a kernel defined only here, registered like the
// built-ins, runs from a scene file with the same validation; every table
// refuses an unknown type with the list of registered names; every
// plug-in's keys are documented.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "test_util.hpp"

namespace partix {
namespace {

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

// A host's kernel: a harmonic pull toward a centre, a = -k (x - c), with
// a per-particle "charge"-like weight it declares as a host attribute.
class Pull final : public ForceKernel {
 public:
  Pull(double k, Vec3 c) : k_(k), c_(c) {}
  std::string_view name() const override { return "pull"; }
  void accumulate(const ForceState& s, double* a) const override {
    const std::size_t st = s.stride();
    for (std::size_t i = 0; i < s.n(); ++i)
      for (int d = 0; d < 3; ++d) a[d * st + i] -= k_ * (s.x[d * st + i] - c_[d]);
  }

 private:
  double k_;
  Vec3 c_;
};

struct PullDesc {
  static constexpr std::string_view kType = "pull";
  double k = 1.0;
  Vec3 center{};
  std::unique_ptr<ForceKernel> build(BuildContext&) const { return std::make_unique<Pull>(k, center); }
};

void register_pull() {
  static const bool once = [] {
    registry().kernels.add(
        {.doc = {.name = "pull",
                 .summary = "a harmonic pull toward a centre (test kernel)",
                 .keys = {{"k", "required", "1/time^2", "> 0"}, {"center", "[0, 0, 0]", "length", ""}}},
         .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
           return PullDesc{.k = r.require_number("k", kPositive), .center = r.vec3("center", {})};
         }});
    return true;
  }();
  (void)once;
}

std::string error_of(const std::string& text) {
  try {
    build_system(parse_scene(text, "host.toml"));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Plugins, HostKernelRunsFromASceneFile) {
  register_pull();
  const std::string text =
      "[simulation]\ndt = 1e-3\nsteps = 0\nintegrator = \"rk4\"\n"
      "[[bodies]]\nposition = [1, 0, 0]\n"
      "[[forces]]\ntype = \"pull\"\nk = 4.0\n";
  auto sys = build_system(parse_scene(text, "host.toml"));
  ASSERT_EQ(sys->kernels().size(), 1u);
  EXPECT_EQ(sys->kernels()[0]->name(), "pull");
  // x(t) = cos(2 t): one period of the host's kernel, integrated by rk4.
  const int steps = static_cast<int>(std::lround(std::numbers::pi / 1e-3));
  for (int k = 0; k < steps; ++k) sys->step();
  EXPECT_NEAR(sys->store().component(Attr::Position, 0)[0], std::cos(2.0 * sys->time()), 1e-9);
}

TEST(Plugins, HostKernelKeysAreValidatedLikeBuiltIns) {
  register_pull();
  const std::string head = "[[bodies]]\nposition = [0, 0, 0]\n[[forces]]\ntype = \"pull\"\n";
  EXPECT_HAS(error_of(head), "host.toml:3:1: key 'forces[0].k': missing required key (expected a number > 0)");
  EXPECT_HAS(error_of(head + "k = -1\n"), "host.toml:5:5: key 'forces[0].k': expected a number > 0, got -1");
  EXPECT_HAS(error_of(head + "k = 1\nkk = 2\n"), "key 'forces[0].kk': unknown key (known keys here: center, k, type)");
  // ... and it is listed among the known names of the table.
  EXPECT_HAS(error_of("[[forces]]\ntype = \"push\"\n"), "\"pull\"");
}

TEST(Plugins, DuplicateRegistrationIsRefused) {
  register_pull();
  EXPECT_THROW(registry().kernels.add({.doc = {.name = "pull", .summary = "again"}, .read = {}}),
               std::invalid_argument);
  EXPECT_THROW(registry().kernels.add({.doc = {.name = "", .summary = "nameless"}, .read = {}}), std::invalid_argument);
}

// Each table lists every registered name when the type is unknown.
std::string expected_list(const std::vector<std::string_view>& names) { return one_of(names); }

TEST(Plugins, UnknownTypeInEveryTableListsTheRegisteredNames) {
  register_scene_plugins();
  const Registry& r = registry();
  EXPECT_HAS(error_of("[[forces]]\ntype = \"nope\"\n"),
             "key 'forces[0].type': expected " + expected_list(r.kernels.names()) + ", got \"nope\"");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"nope\"\n"),
             "key 'generators[0].type': expected " + expected_list(r.generators.names()) + ", got \"nope\"");
  EXPECT_HAS(error_of("[[colliders]]\ntype = \"nope\"\n"),
             "key 'colliders[0].type': expected " + expected_list(r.colliders.names()) + ", got \"nope\"");
  EXPECT_HAS(error_of("[[emitters]]\nrate = 1\nshape = \"nope\"\n"),
             "key 'emitters[0].shape': expected " + expected_list(r.emit_shapes.names()) + ", got \"nope\"");
  EXPECT_HAS(error_of("[simulation]\nintegrator = \"nope\"\n"),
             "key 'simulation.integrator': expected " + expected_list(r.integrators.names()) + ", got \"nope\"");
  // A missing type is a missing required key, with the same list.
  EXPECT_HAS(error_of("[[forces]]\ng = [0, 0, 1]\n"),
             "missing required key (expected " + expected_list(r.kernels.names()));
}

// Keys that records what a reader asks and answers "absent" to everything
// (so defaults apply); required keys throw, which ends that reader.
class RecordingKeys final : public Keys {
 public:
  std::set<std::string> asked;
  std::optional<double> maybe_number(std::string_view k, Range) override { return note(k), std::nullopt; }
  std::optional<std::int64_t> maybe_integer(std::string_view k, std::int64_t, std::int64_t) override {
    return note(k), std::nullopt;
  }
  std::optional<bool> maybe_boolean(std::string_view k) override { return note(k), std::nullopt; }
  std::optional<std::string> maybe_string(std::string_view k) override { return note(k), std::nullopt; }
  std::optional<std::string> maybe_choice(std::string_view k, const std::vector<std::string_view>&) override {
    return note(k), std::nullopt;
  }
  std::optional<Vec3> maybe_vec3(std::string_view k) override { return note(k), std::nullopt; }
  std::optional<std::vector<double>> maybe_numbers(std::string_view k, Range) override { return note(k), std::nullopt; }
  std::vector<std::array<std::uint32_t, 2>> index_pairs(std::string_view k) override {
    note(k);
    return {};
  }
  std::unique_ptr<Keys> table(std::string_view k) override { return note(k), nullptr; }
  std::vector<std::unique_ptr<Keys>> tables(std::string_view k) override {
    note(k);
    return {};
  }
  bool has(std::string_view) const override { return false; }
  KeyKind kind(std::string_view) const override { return KeyKind::Absent; }
  std::vector<std::string> present_keys() const override { return {}; }
  void finish() override {}
  [[noreturn]] void fail(std::string_view k, const std::string& what) const override {
    throw SceneError(std::string(k) + ": " + what);
  }
  std::string key_path(std::string_view k) const override { return std::string(k); }

 private:
  void note(std::string_view k) { asked.emplace(k); }
};

template <class P, class Read>
void expect_documented(const PluginTable<P>& table, Read read) {
  for (const P& p : table.all()) {
    RecordingKeys keys;
    try {
      read(p, keys);
    } catch (const SceneError&) {
      // A required key is missing: what was asked up to there is checked.
    }
    std::set<std::string> documented;
    for (const KeyDoc& k : p.doc.keys) documented.insert(k.key);
    for (const std::string& k : keys.asked)
      EXPECT_TRUE(documented.count(k)) << p.doc.name << ": key '" << k << "' is read but not documented";
    EXPECT_FALSE(p.doc.summary.empty()) << p.doc.name;
  }
}

TEST(Plugins, EveryKeyAPluginReadsIsDocumented) {
  register_scene_plugins();
  const Registry& r = registry();
  const SceneDesc scene;
  expect_documented(r.kernels, [&](const KernelPlugin& p, Keys& k) { p.read(k, scene); });
  expect_documented(r.generators, [&](const GeneratorPlugin& p, Keys& k) { p.read(k, scene); });
  expect_documented(r.colliders, [&](const ColliderPlugin& p, Keys& k) { p.read(k); });
  expect_documented(r.emit_shapes, [&](const EmitShapePlugin& p, Keys& k) { p.read(k); });
}

// Every kernel, generator and collider refuses a key it does not know (or
// names a required one first), with file, line and key path.
TEST(Plugins, EveryPluginRefusesUnknownKeys) {
  register_scene_plugins();
  const Registry& r = registry();
  auto check = [&](const std::string& table, std::string_view name) {
    const std::string m = error_of("[[" + table + "]]\ntype = \"" + std::string(name) + "\"\nno_such_key = 1\n");
    EXPECT_HAS(m, "host.toml:");
    EXPECT_HAS(m, "key '" + table + "[0].");
    EXPECT_TRUE(m.find("unknown key (known keys here:") != std::string::npos ||
                m.find("missing required key") != std::string::npos)
        << name << ": " << m;
  };
  for (auto n : r.kernels.names()) check("forces", n);
  for (auto n : r.generators.names()) check("generators", n);
  for (auto n : r.colliders.names()) check("colliders", n);
}

// A kernel that reads an attribute its description did not declare would
// see it zero-filled after placement: the builder refuses that by name.
class NeedsRadius final : public ForceKernel {
 public:
  std::string_view name() const override { return "needs_radius"; }
  KernelNeeds needs() const override {
    KernelNeeds k;
    k.attributes = {Attr::Radius};
    return k;
  }
  void accumulate(const ForceState&, double*) const override {}
};
struct UndeclaredDesc {
  static constexpr std::string_view kType = "undeclared";
  std::unique_ptr<ForceKernel> build(BuildContext&) const { return std::make_unique<NeedsRadius>(); }
};
struct DeclaredDesc {
  static constexpr std::string_view kType = "declared";
  AttrSet attributes() const { return {Attr::Radius}; }
  std::unique_ptr<ForceKernel> build(BuildContext&) const { return std::make_unique<NeedsRadius>(); }
};

TEST(Plugins, AttributesAreDeclaredBeforePlacement) {
  SceneDesc s;
  s.bodies.push_back({.position = {0, 0, 0}, .radius = std::nullopt});
  s.forces.push_back(UndeclaredDesc{});
  EXPECT_THROW(build_system(s), std::logic_error);
  s.forces = {DeclaredDesc{}};
  s.radius = 0.25;  // the uniform radius reaches the particle placed after the allocation
  auto sys = build_system(s);
  ASSERT_TRUE(sys->store().has(Attr::Radius));
  EXPECT_EQ(sys->store().scalar(Attr::Radius)[0], 0.25);
}

TEST(Plugins, DescriptionsAreValuesWithTypedAccess) {
  ForceDesc f = GravityDesc{.theta = 0.7};
  ForceDesc copy = f;
  f.get_if<GravityDesc>()->theta = 0.3;  // copies are independent
  EXPECT_EQ(copy.get_if<GravityDesc>()->theta, 0.7);
  EXPECT_EQ(f.get_if<GravityDesc>()->theta, 0.3);
  EXPECT_EQ(f.get_if<DragDesc>(), nullptr);
  EXPECT_EQ(f.type(), "gravity");
}

TEST(Plugins, HostAttributeIsAllocatedAndWritten) {
  static const Attr charge = [] {
    if (auto a = find_attribute("test_charge")) return *a;
    return register_attribute(
        {.name = "test_charge", .components = 1, .type = AttrType::F64, .columns = {}, .unit = "charge"});
  }();
  EXPECT_THROW(register_attribute({.name = "test_charge"}), std::invalid_argument);
  EXPECT_EQ(attr_info(charge).columns[0], "test_charge");
  ParticleStore st;
  st.allocate(charge);
  st.add(3);
  st.scalar(charge)[2] = -1.5;
  std::vector<std::uint8_t> keep{1, 0, 1};
  st.compact(keep);
  EXPECT_EQ(st.scalar(charge)[1], -1.5);  // follows its particle like the built-ins
}

}  // namespace
}  // namespace partix

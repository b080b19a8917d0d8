// Particles and kernels added to a running simulation from Python.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "../engine/load/document.hpp"
#include "callback_force.hpp"
#include "partix/core/error.hpp"
#include "partix/plugin/descs.hpp"
#include "scene_dict.hpp"
#include "simulation.hpp"

namespace py = pybind11;

namespace partix::python {
namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (n, 3) array as three component columns (the store's layout).
std::array<std::vector<double>, 3> columns(py::handle obj, const char* what, std::size_t n_expected, bool known) {
  Doubles a = Doubles::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(what) + ": expected an (N, 3) array of numbers");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw std::invalid_argument(std::string(what) + ": expected shape (N, 3), got " +
                                std::string(py::str(py::getattr(a, "shape"))));
  const auto n = static_cast<std::size_t>(a.shape(0));
  if (known && n != n_expected)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(n) + " rows for " +
                                std::to_string(n_expected) + " positions");
  std::array<std::vector<double>, 3> out;
  auto r = a.unchecked<2>();
  for (int c = 0; c < 3; ++c) {
    out[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) out[c][i] = r(static_cast<py::ssize_t>(i), c);
  }
  return out;
}

template <class T>
std::vector<T> column(py::handle obj, const std::string& what, std::size_t n) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw std::invalid_argument(what + ": expected an array of numbers");
  if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n)
    throw std::invalid_argument(what + ": expected shape (" + std::to_string(n) + ",), got " +
                                std::string(py::str(py::getattr(a, "shape"))));
  return {a.data(), a.data() + n};
}

}  // namespace

std::size_t Simulation::add_particles(py::object positions, py::object velocities, py::object masses, py::object radii,
                                      py::object pinned, py::dict scalars) {
  System& sys = idle();
  BusyScope busy(*core_);
  ParticleStore& store = sys.store();
  const auto x = columns(positions, "positions", 0, false);
  const std::size_t n = x[0].size();
  std::array<std::vector<double>, 3> v;
  if (!velocities.is_none()) v = columns(velocities, "velocities", n, true);
  std::vector<double> m, r;
  std::vector<std::uint8_t> pin;
  if (!masses.is_none()) m = column<double>(masses, "masses", n);
  if (!radii.is_none()) {
    if (!store.has(Attr::Radius))
      throw Error("radii: this scene has no radius attribute (set [particles] radius or use a kernel that needs one)");
    r = column<double>(radii, "radii", n);
    for (double ri : r)
      if (!(ri > 0.0) || !std::isfinite(ri)) throw std::invalid_argument("radii: expected finite numbers > 0");
  }
  if (!pinned.is_none()) {
    if (!store.has(Attr::Pinned)) throw Error("pinned: this scene has no pinned attribute");
    pin = column<std::uint8_t>(pinned, "pinned", n);
  }
  std::vector<std::pair<Attr, std::vector<double>>> extra;
  for (auto [key, value] : scalars) {
    const std::string name = py::str(key);
    if (name == "mass" || name == "radius" || name == "pinned")
      throw std::invalid_argument(name + ": pass it as " +
                                  (name == "pinned" ? name : name + (name == "mass" ? "es" : "")) +
                                  "=, which is checked");
    const std::optional<Attr> a = find_attribute(name);
    if (!a || attr_info(*a).components != 1 || attr_info(*a).type != AttrType::F64)
      throw std::invalid_argument(name + ": not a registered scalar attribute of doubles");
    if (!store.has(*a)) throw Error(name + ": this scene allocates no '" + name + "'");
    extra.emplace_back(*a, column<double>(value, name, n));
  }
  ParticleArrays arrays;
  arrays.x = x[0];
  arrays.y = x[1];
  arrays.z = x[2];
  if (!v[0].empty() || n == 0) {
    arrays.vx = v[0];
    arrays.vy = v[1];
    arrays.vz = v[2];
  }
  arrays.mass = m;
  arrays.radius = r;
  arrays.pinned = pin;
  for (const auto& [a, values] : extra) arrays.scalars.emplace_back(a, values);
  const bool new_masses = !m.empty() && !store.has(Attr::Mass);
  if (!m.empty())
    for (double mi : m)
      if (!(mi > 0.0) || !std::isfinite(mi)) throw std::invalid_argument("masses: expected finite numbers > 0");
  // What append() would refuse, refused before a mass array is made for it.
  for (const auto& cols : {x, v})
    for (const auto& col : cols)
      for (double value : col)
        if (!std::isfinite(value)) throw std::invalid_argument("positions and velocities: expected finite numbers");
  py::gil_scoped_release release;
  if (new_masses) {
    // Masses of their own: the particles so far keep the uniform one.
    const std::size_t before = store.size();
    store.allocate(Attr::Mass);
    std::fill_n(store.scalar(Attr::Mass), before, store.uniform_mass());
  }
  return sys.add_particles(arrays);
}

void Simulation::add_kernel(py::dict table) {
  System& sys = idle();
  BusyScope busy(*core_);
  toml::table doc = core_->doc;
  const std::size_t k = core_->scene.forces.size();
  toml::table force = to_table(table, core_->source, "forces[" + std::to_string(k) + "]");
  if (toml::array* forces = doc["forces"].as_array()) {
    forces->push_back(std::move(force));
  } else {
    toml::array a;
    a.push_back(std::move(force));
    doc.insert_or_assign("forces", std::move(a));
  }
  SceneDesc scene = detail::read_scene_document(doc, core_->source);
  BuildContext ctx{sys, scene};
  std::unique_ptr<ForceKernel> kernel = scene.forces.back().build(ctx);
  {
    py::gil_scoped_release release;
    sys.add_kernel(std::move(kernel));
    // Neighbour search for it is planned now, so that a scene that cannot
    // serve it says so here rather than at the next step.
    try {
      sys.prepare_neighbors();
    } catch (const std::invalid_argument& e) {
      throw SceneError(core_->source + ": forces[" + std::to_string(k) + "]: " + e.what());
    }
  }
  core_->doc = std::move(doc);
  core_->scene = std::move(scene);
}

void Simulation::add_callback(py::function f, bool accelerations, std::string name) {
  System& sys = idle();
  sys.add_kernel(std::make_unique<CallbackForce>(std::move(f), accelerations, std::move(name)));
}

}  // namespace partix::python

#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "../engine/load/document.hpp"
#include "partix/core/error.hpp"
#include "partix/plugin/descs.hpp"
#include "scene_dict.hpp"

namespace py = pybind11;

namespace partix::python {

namespace {

// Of the first n values of each component block of the attributes: what
// tells a host's write through a view (64-bit, about 1 ns per value).
std::uint64_t fingerprint_of(const ParticleStore& s, const std::vector<Attr>& attrs) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  const std::size_t n = s.size();
  for (Attr a : attrs) {
    const AttrInfo& info = attr_info(a);
    for (int c = 0; c < info.components; ++c) {
      if (info.bytes_per_component() == 8) {
        const auto* w = reinterpret_cast<const std::uint64_t*>(s.vec(a)) + static_cast<std::size_t>(c) * s.stride();
        for (std::size_t i = 0; i < n; ++i) h = (h ^ w[i]) * 0x100000001b3ull + (h >> 29);
      } else {
        const std::uint8_t* b = s.flags(a) + static_cast<std::size_t>(c) * s.stride();
        for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull + (h >> 29);
      }
    }
  }
  return h;
}

}  // namespace

BusyScope::BusyScope(Core& c) : core_(c) {
  if (c.busy)
    throw std::runtime_error(
        "the simulation is busy: another thread is stepping it, or a Python force called it during its own step");
  c.busy = true;
}

bool Lease::valid() const { return why().empty(); }

std::string Lease::why() const {
  const std::shared_ptr<Core> core = core_.lock();
  if (!core) return "the simulation this view of '" + attribute_ + "' belongs to is gone";
  if (core->busy)
    return "the simulation is busy (stepping in another thread, or calling a Python force): this view of '" +
           attribute_ + "' cannot be used until it returns";
  if (core->system->store().layout_version() != version_)
    return "this view of '" + attribute_ +
           "' is stale: the store moved its blocks since (a step commits into fresh blocks; growth, removal and "
           "reordering move them too); take the array from the simulation again (no copy)";
  return {};
}

Simulation::Simulation(const std::string& path, const std::vector<std::string>& overrides, int threads)
    : core_(std::make_shared<Core>()) {
  core_->source = path;
  core_->doc = detail::scene_document(path, overrides);
  build(threads);
}

Simulation::Simulation(py::dict scene, int threads) : core_(std::make_shared<Core>()) {
  core_->source = "scene dict";
  core_->doc = to_table(scene, core_->source, "");
  build(threads);
}

void Simulation::build(int threads) {
  if (threads < 0) throw std::invalid_argument("threads: expected 0 (the scene's choice) or more");
  core_->scene = detail::read_scene_document(core_->doc, core_->source);
  if (threads > 0) core_->scene.system.threads = threads;
  py::gil_scoped_release release;
  core_->system = build_system(core_->scene);
}

System& Simulation::idle() const {
  if (core_->busy)
    throw std::runtime_error(
        "the simulation is busy: another thread is stepping it, or a Python force called it during its own step");
  return *core_->system;
}

void Simulation::take_writes() {
  Core& c = *core_;
  const ParticleStore& store = c.system->store();
  if (c.writable.empty() || c.written_version != store.layout_version()) {
    c.writable.clear();  // those views are stale: nothing more can come through them
    return;
  }
  if (fingerprint_of(store, c.writable) != c.fingerprint) c.system->state_changed();
}

void Simulation::refresh_fingerprint() {
  Core& c = *core_;
  const ParticleStore& store = c.system->store();
  // Views that stayed valid (no block moved: simulation.rollback = false)
  // see the engine's own writes; only a host's later writes should count.
  if (!c.writable.empty() && c.written_version == store.layout_version())
    c.fingerprint = fingerprint_of(store, c.writable);
  else
    c.writable.clear();
}

template <class Step>
void Simulation::loop(Step&& one, std::int64_t most) {
  idle();
  BusyScope busy(*core_);
  std::int64_t done = 0;
  bool more = most > 0;
  if (!more) return;
  {
    py::gil_scoped_release release;
    take_writes();
  }
  // However the loop ends (a signal, an error), the fingerprint is of the
  // state left behind.
  struct Refresh {
    Simulation& s;
    ~Refresh() { s.refresh_fingerprint(); }
  } refresh{*this};
  while (more) {
    {
      // Python threads (and the callback kernel) run while C++ steps.
      py::gil_scoped_release release;
      using Clock = std::chrono::steady_clock;
      const Clock::time_point start = Clock::now();
      const auto period = std::chrono::duration<double>(kSignalPeriod);
      // Reading the clock costs a short step (one body) some 15%: read it
      // every `stride` steps, doubling while steps are short.
      Clock::time_point last = start;
      std::int64_t stride = 1, since = 0;
      while (more) {
        more = one() && ++done < most;
        if (++since < stride) continue;
        since = 0;
        const Clock::time_point now = Clock::now();
        if (now - start >= period) break;
        if (now - last < period / 64 && stride < 1024) stride *= 2;
        last = now;
      }
    }
    // Between two steps: a KeyboardInterrupt leaves a committed state.
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
}

void Simulation::step(std::int64_t n) {
  if (n < 0) throw std::invalid_argument("step: n must be >= 0, not " + std::to_string(n));
  System& sys = idle();
  loop(
      [&] {
        sys.step();
        return true;
      },
      n);
}

void Simulation::run_until(double t) {
  System& sys = idle();
  if (!std::isfinite(t) || !(t > sys.time()))
    throw std::invalid_argument("run_until: t must be finite and after the current time " + std::to_string(sys.time()));
  loop(
      [&] {
        sys.step_until(t);
        return sys.time() < t;
      },
      std::numeric_limits<std::int64_t>::max());
}

void Simulation::run() {
  if (core_->scene.t_end) {
    if (time() < *core_->scene.t_end) run_until(*core_->scene.t_end);
    return;
  }
  if (step_index() < core_->scene.steps) step(core_->scene.steps - step_index());
}

void Simulation::set_dt(double dt) {
  if (!std::isfinite(dt) || !(dt > 0.0)) throw std::invalid_argument("dt: expected a finite number > 0");
  idle().set_dt(dt);
}

std::vector<std::string> Simulation::attributes() const {
  std::vector<std::string> out;
  for (Attr a : idle().store().attributes()) out.emplace_back(attr_info(a).name);
  return out;
}

std::vector<std::string> Simulation::kernel_names() const {
  std::vector<std::string> out;
  for (const auto& k : idle().kernels()) out.emplace_back(k->name());
  return out;
}

py::dict Simulation::diagnostics() {
  System& sys = idle();
  BusyScope busy(*core_);
  Diagnostics d;
  {
    // The potential may walk a tree or call a Python kernel from a worker.
    py::gil_scoped_release release;
    take_writes();
    d = sys.diagnostics();
    refresh_fingerprint();
  }
  py::dict out;
  out["step"] = d.step;
  out["time"] = d.time;
  out["n"] = d.n;
  out["kinetic"] = d.kinetic;
  out["potential"] = d.potential;
  out["energy"] = d.energy();
  out["momentum"] = py::make_tuple(d.momentum.x, d.momentum.y, d.momentum.z);
  out["angular_momentum"] = py::make_tuple(d.angular_momentum.x, d.angular_momentum.y, d.angular_momentum.z);
  for (const auto& [name, value] : d.extra) out[py::str(name)] = value;
  return out;
}

py::dict Simulation::counters() const {
  const StepCounters c = idle().counters();
  py::dict out;
  out["accepted"] = c.accepted;
  out["rejected"] = c.rejected;
  out["evaluations"] = c.evaluations;
  out["jacobian_products"] = c.jacobian_products;
  out["newton_iterations"] = c.newton_iterations;
  out["cg_iterations"] = c.cg_iterations;
  out["cg_unconverged"] = c.cg_unconverged;
  out["particle_evaluations"] = c.particle_evaluations;
  out["substeps"] = c.substeps;
  return out;
}

py::array Simulation::view(const std::string& name) {
  const std::optional<Attr> a = find_attribute(name);
  if (!a) throw std::invalid_argument("no attribute '" + name + "' is registered");
  ParticleStore& store = idle().store();
  if (!store.has(*a)) {
    std::string have;
    for (const std::string& s : attributes()) have += (have.empty() ? "" : ", ") + s;
    throw Error("this scene allocates no '" + name + "' (it has " + have + ")" +
                (*a == Attr::Mass ? "; every particle has the uniform mass, sim.uniform_mass" : ""));
  }
  const AttrInfo& info = attr_info(*a);
  py::dtype dtype = info.type == AttrType::F64   ? py::dtype::of<double>()
                    : info.type == AttrType::U64 ? py::dtype::of<std::uint64_t>()
                                                 : py::dtype::of<std::uint8_t>();
  const auto size = static_cast<py::ssize_t>(store.size());
  const auto item = static_cast<py::ssize_t>(info.bytes_per_component());
  std::vector<py::ssize_t> shape{size}, strides{item};
  if (info.components == 3) {
    shape.push_back(3);
    strides.push_back(item * static_cast<py::ssize_t>(store.stride()));
  }
  // Id and acceleration are the engine's to write; the rest is the host's.
  const bool writable = *a != Attr::Id && *a != Attr::Acceleration;
  py::object lease = py::cast(Lease(core_, store.share(*a), store.layout_version(), name));
  void* data = store.vec(*a);
  py::array out(dtype, shape, strides, data, lease);
  if (!writable) {
    py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return out;
  }
  Core& c = *core_;
  if (c.written_version != store.layout_version()) c.writable.clear();
  if (std::find(c.writable.begin(), c.writable.end(), *a) == c.writable.end()) {
    BusyScope busy(c);
    py::gil_scoped_release release;
    // A write through an earlier view must not vanish into the new
    // fingerprint: the system hears of it now.
    if (!c.writable.empty()) take_writes();
    c.writable.push_back(*a);
    c.written_version = store.layout_version();
    c.fingerprint = fingerprint_of(store, c.writable);
  }
  return out;
}

}  // namespace partix::python

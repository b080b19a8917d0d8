#pragma once
// The Python module's simulation: a scene (from a file or a dict), the
// System built from it, and the NumPy views handed out over its store.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <toml++/toml.h>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix::python {

/// What views and the simulation share: a view knows from its weak
/// reference whether the simulation still exists.
struct Core {
  toml::table doc;     ///< the scene as the loader read it (kernels added from Python extend it)
  std::string source;  ///< the file, or "scene dict"
  SceneDesc scene;
  std::unique_ptr<System> system;
  /// A call has released the GIL and is using the system: every other call
  /// (another thread's, or a Python force's during the step) is refused.
  bool busy = false;
  /// Writable views handed out at layout `written_version`, and the
  /// fingerprint of those attributes then (or after the last engine call):
  /// a different one means the host wrote through a view.
  std::vector<Attr> writable{};
  std::uint64_t written_version = 0;
  std::uint64_t fingerprint = 0;
};

/// Marks the core busy for a scope; throws when it already is.
class BusyScope {
 public:
  explicit BusyScope(Core& c);
  ~BusyScope() { core_.busy = false; }
  BusyScope(const BusyScope&) = delete;
  BusyScope& operator=(const BusyScope&) = delete;

 private:
  Core& core_;
};

/// What a view's array holds as its base: the block's owner (so the bytes
/// outlive any growth of the store) and the layout it was taken under.
class Lease {
 public:
  Lease(std::weak_ptr<Core> core, std::shared_ptr<const void> bytes, std::uint64_t version, std::string attribute)
      : core_(std::move(core)), bytes_(std::move(bytes)), version_(version), attribute_(std::move(attribute)) {}
  bool valid() const;
  /// Why the view is stale ("" while valid).
  std::string why() const;

 private:
  std::weak_ptr<Core> core_;
  std::shared_ptr<const void> bytes_;
  std::uint64_t version_;
  std::string attribute_;
};

class Simulation {
 public:
  /// A scene file, with "section.key=value" overrides (the CLI's --set).
  Simulation(const std::string& path, const std::vector<std::string>& overrides, int threads);
  /// A scene as a dict of the file's tables.
  Simulation(pybind11::dict scene, int threads);

  /// n steps with the GIL released; Ctrl-C (any Python signal handler that
  /// raises) ends the loop between two steps, with the state intact.
  void step(std::int64_t n);
  /// Steps until time t exactly (System::step_until), same signal handling.
  void run_until(double t);
  /// The scene's own length: `steps` steps, or up to `t_end`.
  void run();
  double time() const { return idle().time(); }
  std::int64_t step_index() const { return idle().step_index(); }
  double dt() const { return idle().dt(); }
  void set_dt(double dt);
  std::size_t size() const { return idle().store().size(); }
  double uniform_mass() const { return idle().store().uniform_mass(); }
  std::vector<std::string> attributes() const;
  pybind11::dict diagnostics();
  /// Steps accepted and rejected, derivative evaluations, solver iterations.
  pybind11::dict counters() const;
  std::string name() const { return core_->scene.name; }
  std::vector<std::string> kernel_names() const;
  std::vector<std::string> warnings() const { return idle().warnings(); }

  /// A NumPy array over attribute `name`'s block(s), no copy: (N, 3) for a
  /// 3-vector (strides 8 and 8 * stride: row i is particle i across the
  /// three component blocks), (N,) otherwise. Its base is a Lease.
  pybind11::array view(const std::string& name);
  /// Appends particles; returns the index of the first.
  std::size_t add_particles(pybind11::object positions, pybind11::object velocities, pybind11::object masses,
                            pybind11::object radii, pybind11::object pinned, pybind11::dict scalars);
  /// A built-in kernel from its [[forces]] table, validated as in a file.
  void add_kernel(pybind11::dict table);
  /// A Python function f(t, x, v) -> (N, 3) forces (or accelerations).
  void add_callback(pybind11::function f, bool accelerations, std::string name);

 private:
  void build(int threads);
  /// The system, when no call is using it (else RuntimeError).
  System& idle() const;
  /// Before the engine uses the state: a write through a view since the
  /// views were handed out tells the system (state_changed). After: the
  /// fingerprint of what the engine itself wrote.
  void take_writes();
  void refresh_fingerprint();
  /// Signals are checked at least this often while stepping (seconds).
  static constexpr double kSignalPeriod = 0.02;
  template <class Step>
  void loop(Step&& one, std::int64_t most);
  std::shared_ptr<Core> core_;
};

}  // namespace partix::python

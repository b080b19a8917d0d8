// The compiled half of the `partix` Python package (partix/__init__.py is
// the other): scene loading, stepping, views and kernels over the library.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "partix/core/error.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/loader.hpp"
#include "simulation.hpp"

namespace py = pybind11;
using partix::python::Lease;
using partix::python::Simulation;

PYBIND11_MODULE(_partix, m) {
  m.doc() = "partix, a data-parallel particle engine (the compiled module; import partix)";
  // The library's error hierarchy, base first (pybind11 tries the last
  // registered translator first, so the derived ones win).
  static py::exception<partix::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<partix::SceneError> scene_error(m, "SceneError", error.ptr());
  static py::exception<partix::NonFiniteError> non_finite(m, "NonFiniteError", error.ptr());
  static py::exception<partix::SolverError> solver_error(m, "SolverError", error.ptr());
  static py::exception<partix::OutputError> output_error(m, "OutputError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const partix::SceneError& e) {
      PyErr_SetString(scene_error.ptr(), e.what());
    } catch (const partix::NonFiniteError& e) {
      PyErr_SetString(non_finite.ptr(), e.what());
    } catch (const partix::SolverError& e) {
      PyErr_SetString(solver_error.ptr(), e.what());
    } catch (const partix::OutputError& e) {
      PyErr_SetString(output_error.ptr(), e.what());
    } catch (const partix::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<Lease>(m, "_Lease", "What a view's array holds: its block and the store layout it was taken under")
      .def_property_readonly("valid", &Lease::valid)
      .def("why", &Lease::why);

  py::class_<Simulation>(m, "_Simulation")
      .def(py::init<const std::string&, const std::vector<std::string>&, int>(), py::arg("path"), py::arg("overrides"),
           py::arg("threads"))
      .def(py::init<py::dict, int>(), py::arg("scene"), py::arg("threads"))
      .def("step", &Simulation::step, py::arg("n") = 1)
      .def("run_until", &Simulation::run_until, py::arg("t"))
      .def("run", &Simulation::run)
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("step_index", &Simulation::step_index)
      .def_property("dt", &Simulation::dt, &Simulation::set_dt)
      .def_property_readonly("n", &Simulation::size)
      .def("__len__", &Simulation::size)
      .def_property_readonly("uniform_mass", &Simulation::uniform_mass)
      .def_property_readonly("attributes", &Simulation::attributes)
      .def_property_readonly("name", &Simulation::name)
      .def_property_readonly("kernels", &Simulation::kernel_names)
      .def_property_readonly("warnings", &Simulation::warnings)
      .def("diagnostics", &Simulation::diagnostics)
      .def("counters", &Simulation::counters)
      .def("_view", &Simulation::view, py::arg("name"))
      .def("_add_particles", &Simulation::add_particles)
      .def("_add_kernel", &Simulation::add_kernel)
      .def("_add_callback", &Simulation::add_callback);

  m.def("integrators", [] {
    std::vector<std::string> out;
    for (std::string_view s : partix::integrator_names()) out.emplace_back(s);
    return out;
  });
  m.def("kernel_types", [] {
    partix::register_scene_plugins();
    std::vector<std::string> out;
    for (std::string_view s : partix::registry().kernels.names()) out.emplace_back(s);
    return out;
  });
}

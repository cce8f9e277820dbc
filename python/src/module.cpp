// The compiled part of the Python package `relsafe` (docs/python.md): thin bindings over the libraries, one
// source per layer. relsafe::InputError becomes relsafe.InputError, a ValueError with the CLI's message.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/version.hpp"

namespace relsafe::python {

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

}  // namespace relsafe::python

PYBIND11_MODULE(_relsafe, m) {
  namespace py = pybind11;
  m.doc() = "relsafe: decentralized CBF safety filters under relative state estimation (C++ bindings)";
  m.attr("__version__") = relsafe::kVersion;
  py::register_exception<relsafe::InputError>(m, "InputError", PyExc_ValueError);
  relsafe::python::bind_core(m);
  relsafe::python::bind_sim(m);
  relsafe::python::bind_verify(m);
  relsafe::python::bind_certify(m);
}

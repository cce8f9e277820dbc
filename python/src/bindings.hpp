#pragma once
// Shared pieces of the Python bindings (docs/python.md): one bind_<layer> function per layer, the conversion of
// the library's JSON to Python objects, and the runner of long calls (GIL released, Ctrl-C honoured).
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <future>
#include <optional>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace relsafe::python {

namespace py = pybind11;

void bind_core(py::module_& m);
void bind_sim(py::module_& m);
void bind_verify(py::module_& m);
void bind_certify(py::module_& m);

/// A JSON document of the library (summary.json, certificate.json, ...) as the Python object json.loads gives.
py::object to_python(const nlohmann::json& j);

/// Thrown by a library hook (a step sink, a stop flag) once a long call is interrupted; never reaches Python.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Set when Python asked a long call to stop (Ctrl-C): the hooks a call hands to the library poll it.
struct StopFlag {
  std::atomic<bool> requested{false};
  void throw_if_requested() const {
    if (requested.load(std::memory_order_relaxed)) throw Interrupted();
  }
};

/// Runs `work()` on a worker thread with the GIL released while the calling thread polls Python's signal
/// handlers every 20 ms. When a handler raises (Ctrl-C: KeyboardInterrupt), `stop` is set, the call waits until
/// the library returns at its next hook (`stop` is polled there) and the handler's exception is raised.
/// Exceptions of `work` (InputError, ...) reach Python through the module's translators.
template <class Work>
auto run_interruptible(StopFlag& stop, Work&& work) -> decltype(work()) {
  std::optional<py::error_already_set> raised;
  auto result = std::async(std::launch::async, std::forward<Work>(work));
  {
    py::gil_scoped_release release;
    while (result.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      if (raised) continue;
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        raised.emplace();  // fetches the handler's exception
        stop.requested = true;
      }
    }
  }
  if (raised) {
    try {
      result.get();
    } catch (...) {  // Interrupted, or whatever the library was doing when it stopped
    }
    throw std::move(*raised);
  }
  return result.get();
}

}  // namespace relsafe::python

#include <string>

#include "relsafe/core/conditions.hpp"
#include "relsafe/sim/params.hpp"

namespace relsafe::python {

/// A ParameterSet, or the path of a parameter set or scenario file (loaded as the analysis commands load it;
/// `weights_sum_to_one`: reject w_1 + w_2 != 1, which `certify` decides as a claim instead).
ParameterSet parameter_set_argument(const py::object& params, bool weights_sum_to_one);

/// A family by its name (family_name); anything else is an InputError naming `option`.
Family family_argument(const std::string& name, const char* option = "family");

}  // namespace relsafe::python

// relsafe::certify from Python: the certificate of a parameter set, as the certificate.json document.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "relsafe/certify/certificate.hpp"
#include "relsafe/verify/claims.hpp"

namespace relsafe::python {

void bind_certify(py::module_& m) {
  m.def("certificate_claim_ids", &certify::certificate_claim_ids, "Every claim id the certificate decides.");
  m.def(
      "certify",
      [](const py::object& params, const std::optional<std::vector<std::string>>& claims, double budget_seconds,
         long max_boxes, long falsifier_budget, std::uint64_t seed, int threads) {
        const ParameterSet ps = parameter_set_argument(params, false);
        const std::string file = py::isinstance<py::str>(params) ? params.cast<std::string>() : ps.source;
        certify::CertifyOptions co;
        if (claims) co.claims = *claims;
        co.budget_seconds = budget_seconds;
        co.max_boxes = max_boxes;
        co.falsifier_budget = falsifier_budget;
        co.seed = seed;
        co.threads = threads;
        StopFlag stop;
        co.stop = &stop.requested;
        const certify::Certificate cert =
            run_interruptible(stop, [&] { return certify::certify_parameter_set(ps, file, co); });
        return to_python(certify::to_json(cert));
      },
      py::arg("params"), py::arg("claims") = py::none(), py::kw_only(), py::arg("budget_seconds") = 1200.0,
      py::arg("max_boxes") = 4'000'000L, py::arg("falsifier_budget") = 20000L, py::arg("seed") = 1,
      py::arg("threads") = 0,
      "The certificate of a parameter set (a ParameterSet or a file path) for the given claim ids (None: all), as "
      "the certificate.json document (docs/certify.md). Releases the GIL; Ctrl-C raises KeyboardInterrupt once "
      "the claims under way are decided.");
}

}  // namespace relsafe::python

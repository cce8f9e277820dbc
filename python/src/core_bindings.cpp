// relsafe::core from Python: condition constants, the one-robot safety filter (scalar and over arrays of
// instances), the multi-neighbour filter of a swarm, the relative EKF and the range model. Arrays are only
// packed here; every formula is the library's.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <limits>
#include <algorithm>
#include <optional>
#include <thread>
#include <vector>

#include "bindings.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/range_model.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/unicycle.hpp"
#include "relsafe/sim/input_error.hpp"

namespace relsafe::python {

Family family_argument(const std::string& name, const char* option) {
  const std::optional<Family> f = family_from_name(name);
  if (!f) throw InputError(option, "", "expected one of " + family_list() + ", got '" + name + "'");
  return *f;
}

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `a` has the shape `shape` (−1: any extent, returned); otherwise an InputError naming `what`.
py::ssize_t check_shape(const Array& a, std::initializer_list<py::ssize_t> shape, const char* what) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  py::ssize_t free_extent = -1;
  int axis = 0;
  for (py::ssize_t extent : shape) {
    if (!ok) break;
    if (extent < 0) {
      free_extent = a.shape(axis);
    } else if (a.shape(axis) != extent) {
      ok = false;
    }
    ++axis;
  }
  if (!ok) {
    std::string want = "(";
    for (py::ssize_t extent : shape)
      want += (want.size() > 1 ? ", " : "") + (extent < 0 ? std::string("n") : std::to_string(extent));
    throw InputError(what, "", "expected an array of shape " + want + ")");
  }
  return free_extent;
}

/// The doubles of `h` when it is already a C-contiguous float64 ndarray (no conversion, no new reference), else
/// null: the fast path of one filter call (an array_t argument converts through PyArray_FromAny every call).
const double* float64_data(py::handle h, py::ssize_t size) {
  if (!py::array::check_(h)) return nullptr;
  const auto* a = py::detail::array_proxy(h.ptr());
  const auto* d = py::detail::array_descriptor_proxy(a->descr);
  if (d->type_num != py::detail::npy_api::NPY_DOUBLE_ || (a->flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) == 0)
    return nullptr;
  py::ssize_t n = 1;
  for (int k = 0; k < a->nd; ++k) n *= a->dimensions[k];
  return n == size ? static_cast<const double*>(static_cast<const void*>(a->data)) : nullptr;
}

/// The `size` doubles of any array-like, row-major (a float64 array in place; otherwise a converted copy that
/// `keep` holds), or an InputError naming `what`.
const double* doubles_argument(py::handle h, py::ssize_t size, py::object& keep, const char* what,
                               const char* expected) {
  if (const double* d = float64_data(h, size)) return d;
  const Array converted = Array::ensure(h);
  if (!converted || converted.size() != size) {
    PyErr_Clear();
    throw InputError(what, "", expected);
  }
  keep = converted;
  return converted.data();
}
Vec2 vec2_argument(py::handle h, const char* what) {
  py::object keep;
  const double* d = doubles_argument(h, 2, keep, what, "expected 2 numbers");
  return Vec2(d[0], d[1]);
}
Mat2 mat2_argument(py::handle h, const char* what) {
  if (h.is_none()) return Mat2::Zero();
  py::object keep;
  const double* d = doubles_argument(h, 4, keep, what, "expected a 2 x 2 array");
  Mat2 m;
  m << d[0], d[1], d[2], d[3];
  return m;
}
/// The smallest measured range of the activation rule: the given one, else ‖p̂‖ (no range sensor in the loop).
double min_range_argument(py::handle h, const Vec2& p_hat) { return h.is_none() ? p_hat.norm() : h.cast<double>(); }
py::array_t<double> vec2_array(const Vec2& v) {
  py::array_t<double> out(2);
  double* d = out.mutable_data();
  d[0] = v(0);
  d[1] = v(1);
  return out;
}

VelocityBox box_argument(const std::optional<Eigen::Matrix2d>& v_box, const VelocityBox& fallback) {
  if (!v_box) return fallback;
  VelocityBox b;
  b.lo = Vec2((*v_box)(0, 0), (*v_box)(1, 0));
  b.hi = Vec2((*v_box)(0, 1), (*v_box)(1, 1));
  if (!(b.lo.array() <= b.hi.array()).all())
    throw InputError("v_box", "", "expected [[vx_lo, vx_hi], [vy_lo, vy_hi]] with lo <= hi");
  return b;
}

FilterConfig filter_config(const std::string& family, const ConditionParams<double>& params,
                           const std::optional<Eigen::Matrix2d>& v_box, double activation_range,
                           bool moments_from_estimator, double moment_inflation) {
  FilterConfig cfg;
  cfg.family = family_argument(family);
  if (cfg.family == Family::centralized)
    throw InputError("family", "", "expected a decentralized family (cor1, prop1, prop2, thm5, thm6) or none");
  cfg.params = params;
  cfg.box = box_argument(v_box, VelocityBox{});
  cfg.activation_range = activation_range;
  cfg.moments_from_estimator = moments_from_estimator;
  cfg.moment_inflation = moment_inflation;
  return cfg;
}

py::dict filter_output_dict(const FilterOutput& o) {
  py::dict d;
  d["v"] = o.v;
  d["a"] = o.constraint.a;
  d["b"] = o.constraint.b;
  d["constraint_value"] = o.constraint_value;
  d["active"] = o.active;
  d["feasible"] = o.feasible;
  return d;
}

/// The filter over n instances (v_ref, p̂: (n, 2); covariance: (n, 2, 2) or none; min_range: (n,) or none), on
/// `threads` workers (0: all cores) over contiguous blocks: every instance is independent, so the result does not
/// depend on the count.
py::dict filter_many(const FilterConfig& cfg, const Array& v_ref, const Array& p_hat, const std::optional<Array>& cov,
                     const std::optional<Array>& min_range, int threads) {
  const py::ssize_t n = check_shape(v_ref, {-1, 2}, "v_ref");
  if (check_shape(p_hat, {-1, 2}, "p_hat") != n) throw InputError("p_hat", "", "expected as many rows as v_ref");
  if (cov) check_shape(*cov, {n, 2, 2}, "covariance");
  if (min_range) check_shape(*min_range, {n}, "min_range");
  if (threads < 0) throw InputError("threads", "", "expected a number of threads >= 0 (0: all cores)");
  py::array_t<double> v({n, py::ssize_t{2}});
  py::array_t<double> value(n);
  py::array_t<bool> active(n), feasible(n);
  const double* vr = v_ref.data();
  const double* ph = p_hat.data();
  const double* P = cov ? cov->data() : nullptr;
  const double* r = min_range ? min_range->data() : nullptr;
  double* vo = v.mutable_data();
  double* co = value.mutable_data();
  bool* ao = active.mutable_data();
  bool* fo = feasible.mutable_data();
  auto block = [&](py::ssize_t begin, py::ssize_t end) {
    for (py::ssize_t k = begin; k < end; ++k) {
      const Vec2 vk(vr[2 * k], vr[2 * k + 1]);
      const Vec2 pk(ph[2 * k], ph[2 * k + 1]);
      Mat2 Pk = Mat2::Zero();
      if (P) Pk << P[4 * k], P[4 * k + 1], P[4 * k + 2], P[4 * k + 3];
      const FilterOutput o = filter_velocity(cfg, vk, pk, r ? r[k] : pk.norm(), Pk);
      vo[2 * k] = o.v(0);
      vo[2 * k + 1] = o.v(1);
      co[k] = o.constraint_value;
      ao[k] = o.active;
      fo[k] = o.feasible;
    }
  };
  {
    py::gil_scoped_release release;
    constexpr py::ssize_t kMinBlock = 1 << 16;  // below this a thread costs more than it saves
    const py::ssize_t cores =
        threads > 0 ? threads : static_cast<py::ssize_t>(std::max(1u, std::thread::hardware_concurrency()));
    const py::ssize_t workers = std::max<py::ssize_t>(1, std::min(cores, n / kMinBlock));
    std::vector<std::thread> pool;
    for (py::ssize_t w = 1; w < workers; ++w) pool.emplace_back(block, n * w / workers, n * (w + 1) / workers);
    block(0, n / workers);
    for (auto& t : pool) t.join();
  }
  py::dict d;
  d["v"] = v;
  d["constraint_value"] = value;
  d["active"] = active;
  d["feasible"] = feasible;
  return d;
}

/// Robot i's neighbours in world-aligned axes (single integrators have no heading): p̂_ij = estimates[i, j]
/// when given and finite, else x_j − x_i; P_ij = covariances[i, j] or 0; min_range = ‖p̂_ij‖.
class SingleIntegratorCertificate {
 public:
  SingleIntegratorCertificate(FilterConfig cfg, double share) : cfg_(std::move(cfg)), share_(share) {}

  py::array_t<double> operator()(const Array& dxi_in, const Array& x_in, const std::optional<Array>& estimates,
                                 const std::optional<Array>& covariances) {
    const py::ssize_t n = check_shape(x_in, {2, -1}, "x");
    if (check_shape(dxi_in, {2, -1}, "dxi") != n) throw InputError("dxi", "", "expected the shape of x, (2, N)");
    // rows of the (2, N) arrays: x[0] = all x coordinates, x[1] = all y coordinates
    const double* xs = x_in.data();
    const double* us = dxi_in.data();
    auto position = [&](py::ssize_t i) { return Vec2(xs[i], xs[n + i]); };
    const double* est = nullptr;
    const double* cov = nullptr;
    if (estimates) {
      check_shape(*estimates, {n, n, 2}, "estimates");
      est = estimates->data();
    }
    if (covariances) {
      check_shape(*covariances, {n, n, 2, 2}, "covariances");
      cov = covariances->data();
    }
    neighbours_.resize(static_cast<std::size_t>(std::max<py::ssize_t>(n - 1, 0)));
    py::array_t<double> out({py::ssize_t{2}, n});
    double* os = out.mutable_data();
    last_feasible_ = true;
    for (py::ssize_t i = 0; i < n; ++i) {
      std::size_t c = 0;
      for (py::ssize_t j = 0; j < n; ++j) {
        if (j == i) continue;
        NeighbourEstimate& e = neighbours_[c++];
        const py::ssize_t ij = i * n + j;
        if (est && std::isfinite(est[2 * ij]) && std::isfinite(est[2 * ij + 1]))
          e.p_hat = Vec2(est[2 * ij], est[2 * ij + 1]);
        else e.p_hat = position(j) - position(i);
        if (cov) e.P_pp << cov[4 * ij], cov[4 * ij + 1], cov[4 * ij + 2], cov[4 * ij + 3];
        else e.P_pp.setZero();
        e.share = share_;
        e.min_range = e.p_hat.norm();
      }
      const NeighbourFilterOutput o = filter_velocity_neighbours(cfg_, Vec2(us[i], us[n + i]), neighbours_);
      os[i] = o.v(0);
      os[n + i] = o.v(1);
      last_feasible_ = last_feasible_ && o.feasible;
    }
    return out;
  }
  const FilterConfig& config() const { return cfg_; }
  double share() const { return share_; }
  bool last_feasible() const { return last_feasible_; }

 private:
  FilterConfig cfg_;
  double share_;
  std::vector<NeighbourEstimate> neighbours_;
  bool last_feasible_ = true;
};

/// Robotarium's unicycle certificate: the offset point q_i = p_i + l (cos ψ_i, sin ψ_i) of each robot is a single
/// integrator (unicycle.hpp); its velocity uni_to_si(u_i) is filtered by the single-integrator certificate at the
/// points q and mapped back by si_to_uni. x: (3, N) poses, dxu: (2, N) forward speeds and yaw rates.
class UnicycleCertificate {
 public:
  UnicycleCertificate(SingleIntegratorCertificate si, double l) : si_(std::move(si)), l_(l) {
    if (!(l > 0.0 && std::isfinite(l))) throw InputError("projection_distance", "", "expected a distance > 0");
  }

  py::array_t<double> operator()(const Array& dxu_in, const Array& x_in) {
    const py::ssize_t n = check_shape(x_in, {3, -1}, "x");
    if (check_shape(dxu_in, {2, -1}, "dxu") != n) throw InputError("dxu", "", "expected the shape (2, N) of x's N");
    const double* x = x_in.data();
    const double* u = dxu_in.data();
    Array q({py::ssize_t{2}, n}), q_dot({py::ssize_t{2}, n});
    double* qs = q.mutable_data();
    double* qd = q_dot.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const double psi = x[2 * n + i];
      const Vec2 qi = offset_point(Pose2{Vec2(x[i], x[n + i]), psi}, l_);
      const Vec2 vi = uni_to_si(UnicycleInput{u[i], u[n + i]}, psi, l_);
      qs[i] = qi(0);
      qs[n + i] = qi(1);
      qd[i] = vi(0);
      qd[n + i] = vi(1);
    }
    const py::array_t<double> filtered = si_(q_dot, q, std::nullopt, std::nullopt);
    const double* f = filtered.data();
    py::array_t<double> out({py::ssize_t{2}, n});
    double* os = out.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const UnicycleInput ui = si_to_uni(Vec2(f[i], f[n + i]), x[2 * n + i], l_);
      os[i] = ui.v;
      os[n + i] = ui.omega;
    }
    return out;
  }
  const SingleIntegratorCertificate& single_integrator() const { return si_; }
  double projection_distance() const { return l_; }

 private:
  SingleIntegratorCertificate si_;
  double l_;
};

EkfPrediction prediction_argument(const std::string& s) {
  if (s == "euler_thesis") return EkfPrediction::euler_thesis;
  if (s == "exact_se2") return EkfPrediction::exact_se2;
  throw InputError("prediction", "", "expected euler_thesis or exact_se2, got '" + s + "'");
}
EkfUpdate update_argument(const std::string& s) {
  if (s == "joint") return EkfUpdate::joint;
  if (s == "sequential") return EkfUpdate::sequential;
  throw InputError("update", "", "expected joint or sequential, got '" + s + "'");
}

TagMatrix tags_argument(const Eigen::MatrixXd& tags, const char* what) {
  if (tags.rows() != 2 || tags.cols() < 1 || tags.cols() > kMaxTags)
    throw InputError(what, "", "expected an array of shape (2, n) with 1 <= n <= " + std::to_string(kMaxTags));
  return tags;
}

RangeVector ranges_argument(const Eigen::VectorXd& d, int expected, const char* what) {
  if (d.size() != expected)
    throw InputError(what, "", "expected " + std::to_string(expected) + " entries (layout order)");
  return d;
}

Twist2 twist_argument(const Eigen::Vector3d& u) { return Twist2{Vec2(u(0), u(1)), u(2)}; }

}  // namespace

void bind_core(py::module_& m) {
  py::class_<ConditionParams<double>>(m, "ConditionParams",
                                      "The constants of one robot's safety condition (conditions.hpp): its own share "
                                      "w and error bound gamma.")
      .def(py::init([](double R, double alpha, double w, double gamma, double kb, double eta, double M, double Mdot,
                       double gamma_h, double m1, double m2) {
             return ConditionParams<double>{R, alpha, w, gamma, kb, eta, M, Mdot, gamma_h, m1, m2};
           }),
           py::kw_only(), py::arg("R") = 0.5, py::arg("alpha") = 0.5, py::arg("w") = 0.5, py::arg("gamma") = 0.3,
           py::arg("kb") = 0.7072, py::arg("eta") = 0.5, py::arg("M") = 0.1, py::arg("Mdot") = 0.0,
           py::arg("gamma_h") = 16.0, py::arg("m1") = 0.125, py::arg("m2") = 0.02)
      .def_readwrite("R", &ConditionParams<double>::R)
      .def_readwrite("alpha", &ConditionParams<double>::alpha)
      .def_readwrite("w", &ConditionParams<double>::w)
      .def_readwrite("gamma", &ConditionParams<double>::gamma)
      .def_readwrite("kb", &ConditionParams<double>::kb)
      .def_readwrite("eta", &ConditionParams<double>::eta)
      .def_readwrite("M", &ConditionParams<double>::M)
      .def_readwrite("Mdot", &ConditionParams<double>::Mdot)
      .def_readwrite("gamma_h", &ConditionParams<double>::gamma_h)
      .def_readwrite("m1", &ConditionParams<double>::m1)
      .def_readwrite("m2", &ConditionParams<double>::m2)
      .def("__repr__", [](const ConditionParams<double>& c) {
        return py::str(
                   "ConditionParams(R={}, alpha={}, w={}, gamma={}, kb={}, eta={}, M={}, Mdot={}, gamma_h={}, "
                   "m1={}, m2={})")
            .format(c.R, c.alpha, c.w, c.gamma, c.kb, c.eta, c.M, c.Mdot, c.gamma_h, c.m1, c.m2);
      });

  m.def(
      "families", [] { return family_list(); }, "The family names: none, centralized, cor1, prop1, prop2, thm5, thm6.");
  m.def(
      "halfplane",
      [](const std::string& family, const ConditionParams<double>& params, const Vec2& p_hat) {
        const Family f = family_argument(family);
        if (f == Family::centralized) throw InputError("family", "", "expected a decentralized family");
        const HalfPlane<double> hp = family_halfplane<double>(f, p_hat, params);
        return py::make_tuple(Vec2(hp.a), hp.b);
      },
      py::arg("family"), py::arg("params"), py::arg("p_hat"),
      "The family's half-plane a^T v <= b at the estimate p_hat: returns (a, b).");

  py::class_<FilterConfig>(m, "SafetyFilter",
                           "One robot's decentralized CBF safety filter (safety_filter.hpp): the family's half-plane "
                           "at the robot's own estimate, then the exact QP over the box U_ad.")
      .def(py::init(&filter_config), py::arg("family"), py::arg("params"), py::kw_only(), py::arg("v_box") = py::none(),
           py::arg("activation_range") = 2.0, py::arg("moments_from_estimator") = true,
           py::arg("moment_inflation") = 1.0)
      .def_property_readonly("family", [](const FilterConfig& c) { return std::string(family_name(c.family)); })
      .def_readwrite("params", &FilterConfig::params)
      .def_property_readonly("v_box",
                             [](const FilterConfig& c) {
                               Eigen::Matrix2d b;
                               b << c.box.lo(0), c.box.hi(0), c.box.lo(1), c.box.hi(1);
                               return b;
                             })
      .def_readwrite("activation_range", &FilterConfig::activation_range)
      .def_readwrite("moment_inflation", &FilterConfig::moment_inflation)
      .def(
          "velocity",
          [](const FilterConfig& cfg, py::handle v_ref, py::handle p_hat, py::handle covariance, py::handle min_range) {
            const Vec2 p = vec2_argument(p_hat, "p_hat");
            return vec2_array(filter_velocity(cfg, vec2_argument(v_ref, "v_ref"), p, min_range_argument(min_range, p),
                                              mat2_argument(covariance, "covariance"))
                                  .v);
          },
          py::arg("v_ref"), py::arg("p_hat"), py::arg("covariance") = py::none(), py::arg("min_range") = py::none(),
          "The filtered velocity alone (the fast path).")
      .def(
          "filter",
          [](const FilterConfig& cfg, py::handle v_ref, py::handle p_hat, py::handle covariance, py::handle min_range) {
            const Vec2 p = vec2_argument(p_hat, "p_hat");
            return filter_output_dict(filter_velocity(cfg, vec2_argument(v_ref, "v_ref"), p,
                                                      min_range_argument(min_range, p),
                                                      mat2_argument(covariance, "covariance")));
          },
          py::arg("v_ref"), py::arg("p_hat"), py::arg("covariance") = py::none(), py::arg("min_range") = py::none(),
          "filter_velocity: dict with v, the half-plane a, b, constraint_value (a^T v - b), active, feasible.")
      .def("filter_many", &filter_many, py::arg("v_ref"), py::arg("p_hat"), py::arg("covariance") = py::none(),
           py::arg("min_range") = py::none(), py::kw_only(), py::arg("threads") = 0,
           "The filter over n instances: v_ref, p_hat of shape (n, 2), covariance (n, 2, 2); dict of arrays v (n, 2), "
           "constraint_value, active, feasible (n,). The GIL is released; blocks of at least 65536 instances run on "
           "`threads` workers (0: all cores), with the same result for any count.")
      .def(
          "filter_neighbours",
          [](const FilterConfig& cfg, const Vec2& v_ref, const Array& p_hat, const std::optional<Array>& cov,
             double share, const std::optional<Array>& min_range) {
            const py::ssize_t k = check_shape(p_hat, {-1, 2}, "p_hat");
            if (cov) check_shape(*cov, {k, 2, 2}, "covariance");
            if (min_range) check_shape(*min_range, {k}, "min_range");
            std::vector<NeighbourEstimate> nb(static_cast<std::size_t>(k));
            for (py::ssize_t j = 0; j < k; ++j) {
              NeighbourEstimate& e = nb[static_cast<std::size_t>(j)];
              e.p_hat = Vec2(p_hat.at(j, 0), p_hat.at(j, 1));
              if (cov) e.P_pp << cov->at(j, 0, 0), cov->at(j, 0, 1), cov->at(j, 1, 0), cov->at(j, 1, 1);
              e.share = share;
              e.min_range = min_range ? min_range->at(j) : e.p_hat.norm();
            }
            const NeighbourFilterOutput o = filter_velocity_neighbours(cfg, v_ref, nb);
            py::dict d;
            d["v"] = o.v;
            d["constraint_value"] = o.constraint_value;
            d["least_violation"] = o.least_violation;
            d["enforced"] = o.enforced;
            d["active"] = o.active;
            d["feasible"] = o.feasible;
            return d;
          },
          py::arg("v_ref"), py::arg("p_hat"), py::arg("covariance") = py::none(), py::arg("share") = 0.5,
          py::arg("min_range") = py::none(),
          "filter_velocity_neighbours: one exact QP with the half-plane of every neighbour (p_hat: (k, 2)).");

  py::class_<SingleIntegratorCertificate>(
      m, "SingleIntegratorCertificate",
      "f(dxi, x) -> dxi over (2, N) arrays: every robot's filter_velocity_neighbours "
      "with its own estimates (relsafe.robotarium builds it).")
      .def(py::init([](const FilterConfig& cfg, double share) { return SingleIntegratorCertificate(cfg, share); }),
           py::arg("filter"), py::arg("share") = 0.5)
      .def("__call__", &SingleIntegratorCertificate::operator(), py::arg("dxi"), py::arg("x"),
           py::arg("estimates") = py::none(), py::arg("covariances") = py::none())
      .def_property_readonly("filter", &SingleIntegratorCertificate::config)
      .def_property_readonly("share", &SingleIntegratorCertificate::share)
      .def_property_readonly("last_feasible", &SingleIntegratorCertificate::last_feasible,
                             "Whether every robot's QP was feasible at the last call.");

  py::class_<UnicycleCertificate>(m, "UnicycleCertificate",
                                  "f(dxu, x) -> dxu for (2, N) unicycle inputs [v; omega] and (3, N) poses: the "
                                  "single-integrator certificate at the offset points (relsafe.robotarium builds it).")
      .def(py::init<SingleIntegratorCertificate, double>(), py::arg("single_integrator"),
           py::arg("projection_distance"))
      .def("__call__", &UnicycleCertificate::operator(), py::arg("dxu"), py::arg("x"))
      .def_property_readonly("single_integrator", &UnicycleCertificate::single_integrator)
      .def_property_readonly("projection_distance", &UnicycleCertificate::projection_distance);

  py::class_<TagLayout>(m, "TagLayout", "Tag positions of both robots in their own body frames, (2, n) and (2, m).")
      .def(py::init([](const Eigen::MatrixXd& self, const Eigen::MatrixXd& other) {
             return TagLayout{tags_argument(self, "tags_self"), tags_argument(other, "tags_other")};
           }),
           py::arg("tags_self"), py::arg("tags_other"))
      .def_property_readonly("tags_self", [](const TagLayout& l) { return Eigen::MatrixXd(l.self); })
      .def_property_readonly("tags_other", [](const TagLayout& l) { return Eigen::MatrixXd(l.other); })
      .def_property_readonly("num_ranges", &TagLayout::num_ranges)
      .def("swapped", &TagLayout::swapped);
  m.def(
      "ranges", [](const Eigen::Vector3d& x, const TagLayout& layout) { return Eigen::VectorXd(ranges(x, layout)); },
      py::arg("x"), py::arg("layout"), "The noiseless ranges d(x) (3.7) in the layout's order (n + n_self * m).");

  py::class_<RelativeEkf>(m, "RelativeEkf",
                          "Relative-state EKF (4.26)-(4.29) / DEKF (4.30) of x = [p_12^1; psi_12] (ekf.hpp).")
      .def(py::init([](const TagLayout& layout, const Eigen::Vector3d& x0, const Mat3& P0, const std::optional<Mat6>& Q,
                       double range_variance, double beta, const std::string& prediction, const std::string& update) {
             EkfConfig cfg;
             if (Q) cfg.Q = *Q;
             cfg.range_variance = range_variance;
             cfg.beta = beta;
             cfg.prediction = prediction_argument(prediction);
             cfg.update = update_argument(update);
             return RelativeEkf(layout, cfg, x0, P0);
           }),
           py::arg("layout"), py::arg("x0"), py::arg("P0"), py::kw_only(), py::arg("Q") = py::none(),
           py::arg("range_variance") = 0.01, py::arg("beta") = 0.0, py::arg("prediction") = "euler_thesis",
           py::arg("update") = "joint")
      .def(
          "predict",
          [](RelativeEkf& ekf, const Eigen::Vector3d& u_self, const Eigen::Vector3d& u_other, double Ts) {
            ekf.predict(twist_argument(u_self), twist_argument(u_other), Ts);
          },
          py::arg("u_self"), py::arg("u_other"), py::arg("Ts"),
          "Prediction over Ts with the measured twists [vx, vy, omega] of both robots held constant.")
      .def(
          "update",
          [](RelativeEkf& ekf, const Eigen::VectorXd& d, const std::optional<std::vector<bool>>& valid) {
            const RangeVector r = ranges_argument(d, ekf.layout().num_ranges(), "ranges");
            RangeMask mask;
            if (valid) {
              if (static_cast<int>(valid->size()) != r.size())
                throw InputError("valid", "", "expected one flag per range");
              mask.resize(r.size());
              for (int k = 0; k < r.size(); ++k) mask(k) = (*valid)[static_cast<std::size_t>(k)];
            }
            const EkfUpdateInfo info = ekf.update(r, mask);
            py::dict out;
            out["used"] = info.used;
            out["nis"] = info.nis;
            out["log_det_S"] = info.log_det_S;
            return out;
          },
          py::arg("ranges"), py::arg("valid") = py::none(),
          "Measurement update with the ranges in layout order (non-finite entries are skipped): dict used, nis, "
          "log_det_S.")
      .def_property_readonly("state", [](const RelativeEkf& e) { return Eigen::Vector3d(e.state()); })
      .def_property_readonly("covariance", [](const RelativeEkf& e) { return Mat3(e.covariance()); })
      .def_property_readonly("position_covariance", &RelativeEkf::position_covariance)
      .def_property_readonly("layout", &RelativeEkf::layout)
      .def("nees", &RelativeEkf::nees, py::arg("truth"), "NEES of the full state at the true relative state.");
}

}  // namespace relsafe::python

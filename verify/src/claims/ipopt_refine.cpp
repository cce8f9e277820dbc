#include "ipopt_refine.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <mutex>

namespace relsafe::verify::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class ClaimTnlp : public Ipopt::TNLP {
 public:
  ClaimTnlp(const SmoothProblem& p, std::span<const double> x0) : p_(p), x0_(x0.begin(), x0.end()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = p_.n;
    m = p_.m;
    nnz_jac_g = p_.n * p_.m;  // dense: at most 6 variables
    nnz_h_lag = p_.n * (p_.n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = p_.lo[static_cast<std::size_t>(i)];
      x_u[i] = p_.hi[static_cast<std::size_t>(i)];
    }
    for (Index j = 0; j < m; ++j) {
      g_l[j] = -2e19;  // Ipopt's default "−∞"
      g_u[j] = 0.0;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = x0_[static_cast<std::size_t>(i)];
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    std::vector<double> g(static_cast<std::size_t>(p_.m));
    double f = 0.0;
    if (!p_.values(x, f, g.data())) return false;
    obj = -f;
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    std::vector<double> jac(static_cast<std::size_t>(p_.m * p_.n));
    if (!p_.first(x, grad, jac.data())) return false;
    for (Index i = 0; i < n; ++i) grad[i] = -grad[i];
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    double f = 0.0;
    return p_.values(x, f, g);
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index j = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i) {
          iRow[j * n + i] = j;
          jCol[j * n + i] = i;
        }
      return true;
    }
    std::vector<double> grad(static_cast<std::size_t>(n));
    return p_.first(x, grad.data(), values);
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index r = 0; r < n; ++r)
        for (Index c = 0; c <= r; ++c) {
          iRow[k] = r;
          jCol[k] = c;
          ++k;
        }
      return true;
    }
    return p_.second(x, obj_factor, lambda, values);
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_.assign(x, x + n);
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  std::vector<double> x_;

 private:
  const SmoothProblem& p_;
  std::vector<double> x0_;
};

std::mutex& ipopt_mutex() {
  static std::mutex mu;
  return mu;
}

}  // namespace

std::optional<std::vector<double>> refine_with_ipopt(const SmoothProblem& problem, std::span<const double> x0,
                                                     int max_iterations, double max_seconds) {
  const std::lock_guard<std::mutex> lock(ipopt_mutex());
  Ipopt::SmartPtr<ClaimTnlp> nlp = new ClaimTnlp(problem, x0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetIntegerValue("max_iter", max_iterations);
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-12);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // stay inside the coordinate intervals
  app->Options()->SetStringValue("hessian_approximation", "exact");
  if (max_seconds > 0.0 && std::isfinite(max_seconds)) app->Options()->SetNumericValue("max_cpu_time", max_seconds);
  if (app->Initialize() != Ipopt::Solve_Succeeded) return std::nullopt;
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  const auto s = nlp->status_;
  if ((s == Ipopt::SUCCESS || s == Ipopt::STOP_AT_ACCEPTABLE_POINT || s == Ipopt::MAXITER_EXCEEDED ||
       s == Ipopt::STOP_AT_TINY_STEP) &&
      static_cast<int>(nlp->x_.size()) == problem.n)
    return nlp->x_;
  return std::nullopt;
}

}  // namespace relsafe::verify::detail

#include "relsafe/sim/uwb_log.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "relsafe/sim/input_error.hpp"

namespace relsafe {
namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  cells.push_back(cur);
  for (auto& s : cells) {  // trim
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return cells;
}

std::string where(const std::string& path, int line, int col = 0) {
  return col > 0 ? fmt::format("{}:{}:{}", path, line, col) : fmt::format("{}:{}", path, line);
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

void parse_header_line(const std::string& text, UwbLogHeader& h, const std::string& path, int line) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return;  // free comment
  const std::string key = trim(text.substr(0, colon));
  const std::string value = trim(text.substr(colon + 1));
  if (key == "params") {
    h.params_file = value;
  } else if (key == "ekf") {
    std::istringstream in(value);
    std::string item;
    while (in >> item) {
      const auto eq = item.find('=');
      double v = 0.0;
      if (eq == std::string::npos || !parse_double(item.substr(eq + 1), v) || !(v >= 0.0))
        throw InputError(where(path, line), "ekf", "expected entries key=number >= 0 (Q, V, P0, beta), got '" + item + "'");
      const std::string k = item.substr(0, eq);
      if (k == "Q") h.Q = v;
      else if (k == "V") h.V = v;
      else if (k == "P0") h.P0 = v;
      else if (k == "beta") h.beta = v;
      else throw InputError(where(path, line), "ekf", "expected one of Q, V, P0, beta, got '" + k + "'");
    }
  } else if (key == "init") {
    const auto cells = split_csv(value);
    RelState x;
    if (cells.size() != 3) throw InputError(where(path, line), "init", "expected x,y,psi");
    for (int i = 0; i < 3; ++i)
      if (!parse_double(cells[static_cast<std::size_t>(i)], x(i)) || !std::isfinite(x(i)))
        throw InputError(where(path, line), "init", "expected three finite numbers x,y,psi");
    h.init = x;
  }
}

}  // namespace

std::string uwb_log_params_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the log for reading");
  std::string line;
  UwbLogHeader h;
  int n = 0;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') parse_header_line(line.substr(1), h, path, ++n);
  return h.params_file;
}

UwbLog read_uwb_log(const std::string& path, const ParameterSet& ps) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the log for reading");
  UwbLog log;
  log.source = path;
  const int n1 = static_cast<int>(ps.tags1.cols()), n2 = static_cast<int>(ps.tags2.cols());
  const TagLayout layout = ps.layout_for(0);

  enum Role { time, range, v1x, v1y, w1, v2x, v2y, w2, p12x, p12y, psi12, x1, y1, psi1, x2, y2, psi2, vref1x, vref1y };
  const std::map<std::string, Role> named = {
      {"t", time},     {"v1x", v1x},     {"v1y", v1y},     {"w1", w1},   {"v2x", v2x},
      {"v2y", v2y},    {"w2", w2},       {"p12x", p12x},   {"p12y", p12y}, {"psi12", psi12},
      {"x1", x1},      {"y1", y1},       {"psi1", psi1},   {"x2", x2},   {"y2", y2},
      {"psi2", psi2},  {"vref1x", vref1x}, {"vref1y", vref1y}};
  std::vector<Role> roles;
  std::vector<int> range_index;  // per column, or -1
  std::string line;
  int line_no = 0;
  bool have_columns = false;
  std::map<Role, bool> seen;
  double t_prev = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (!have_columns) parse_header_line(line.substr(1), log.header, path, line_no);
      continue;
    }
    const auto cells = split_csv(line);
    if (!have_columns) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string& name = cells[c];
        const int col = static_cast<int>(c) + 1;
        int n = 0, m = 0;
        if (std::sscanf(name.c_str(), "range_%d_%d", &n, &m) == 2 && name == fmt::format("range_{}_{}", n, m)) {
          if (n < 1 || n > n1 || m <= n1 || m > n1 + n2)
            throw InputError(where(path, line_no, col), name,
                             fmt::format("a range column range_n_m with n in 1..{} (robot 1's tags) and m in {}..{} "
                                         "(robot 2's tags) of parameter set {}",
                                         n1, n1 + 1, n1 + n2, ps.source));
          roles.push_back(range);
          range_index.push_back(layout.range_index(n - 1, m - n1 - 1));
          log.range_columns.push_back(name);
          continue;
        }
        const auto it = named.find(name);
        if (it == named.end())
          throw InputError(where(path, line_no, col), name,
                           "expected a known column: t, range_n_m, v1x, v1y, w1, v2x, v2y, w2, p12x, p12y, psi12, "
                           "x1, y1, psi1, x2, y2, psi2, vref1x, vref1y");
        if (seen[it->second]) throw InputError(where(path, line_no, col), name, "expected each column once");
        seen[it->second] = true;
        roles.push_back(it->second);
        range_index.push_back(-1);
      }
      for (const char* req : {"t", "v1x", "v1y", "w1", "v2x", "v2y", "w2"})
        if (!seen[named.at(req)])
          throw InputError(where(path, line_no), req, "expected this column in the column line");
      if (log.range_columns.empty()) throw InputError(where(path, line_no), "range_n_m", "expected at least one range column");
      const bool rel = seen[p12x] || seen[p12y] || seen[psi12];
      const bool world = seen[x1] || seen[y1] || seen[psi1] || seen[x2] || seen[y2] || seen[psi2];
      if (rel && !(seen[p12x] && seen[p12y] && seen[psi12]))
        throw InputError(where(path, line_no), "p12x", "expected all of p12x, p12y, psi12 for relative ground truth");
      if (world && !(seen[x1] && seen[y1] && seen[psi1] && seen[x2] && seen[y2] && seen[psi2]))
        throw InputError(where(path, line_no), "x1", "expected all of x1, y1, psi1, x2, y2, psi2 for world ground truth");
      if (seen[vref1x] != seen[vref1y]) throw InputError(where(path, line_no), "vref1x", "expected both vref1x and vref1y");
      log.has_truth = rel || world;
      log.has_vref = seen[vref1x];
      have_columns = true;
      continue;
    }
    if (cells.size() != roles.size())
      throw InputError(where(path, line_no), "",
                       fmt::format("expected {} cells as in the column line, got {}", roles.size(), cells.size()));
    UwbLogRow row;
    row.ranges = RangeVector::Constant(layout.num_ranges(), NAN);
    double v[19];
    for (double& x : v) x = NAN;
    bool any_truth_missing = false;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double x = NAN;
      const bool blank = cells[c].empty() || cells[c] == "nan" || cells[c] == "NaN";
      if (!blank && (!parse_double(cells[c], x) || !std::isfinite(x)))
        throw InputError(where(path, line_no, static_cast<int>(c) + 1), "",
                         "expected a number (or an empty cell for a missing range), got '" + cells[c] + "'");
      if (roles[c] == range) {
        row.ranges(range_index[c]) = x;
        continue;
      }
      if (blank && roles[c] != p12x && roles[c] != p12y && roles[c] != psi12 && roles[c] != x1 && roles[c] != y1 &&
          roles[c] != psi1 && roles[c] != x2 && roles[c] != y2 && roles[c] != psi2 && roles[c] != vref1x &&
          roles[c] != vref1y)
        throw InputError(where(path, line_no, static_cast<int>(c) + 1), "", "expected a number in this column");
      if (blank) any_truth_missing = true;
      v[roles[c]] = x;
    }
    row.t = v[time];
    if (!(row.t > t_prev))
      throw InputError(where(path, line_no, 1), "t",
                       fmt::format("expected strictly increasing time stamps (previous {:g}, got {:g})", t_prev, row.t));
    t_prev = row.t;
    row.u1 = Twist2{Vec2(v[v1x], v[v1y]), v[w1]};
    row.u2 = Twist2{Vec2(v[v2x], v[v2y]), v[w2]};
    if (log.has_truth && !any_truth_missing) {
      if (seen[p12x]) {
        row.truth = RelState(v[p12x], v[p12y], v[psi12]);
      } else {
        row.truth = relative_state(Pose2{Vec2(v[x1], v[y1]), v[psi1]}, Pose2{Vec2(v[x2], v[y2]), v[psi2]});
      }
    }
    if (log.has_vref && std::isfinite(v[vref1x]) && std::isfinite(v[vref1y])) row.vref1 = Vec2(v[vref1x], v[vref1y]);
    log.rows.push_back(row);
  }
  if (!have_columns) throw InputError(path, "", "expected a column line (t, range_n_m, ..., v1x, ...)");
  if (log.rows.empty()) throw InputError(path, "", "expected at least one data row");
  return log;
}

std::string uwb_log_header(const ParameterSet& ps, const UwbLogHeader& h, bool with_truth, bool with_vref) {
  std::string out = "# relsafe-uwb-log 1\n";
  if (!h.params_file.empty()) out += "# params: " + h.params_file + "\n";
  if (h.Q || h.V || h.P0 || h.beta) {
    out += "# ekf:";
    if (h.Q) out += fmt::format(" Q={:.17g}", *h.Q);
    if (h.V) out += fmt::format(" V={:.17g}", *h.V);
    if (h.P0) out += fmt::format(" P0={:.17g}", *h.P0);
    if (h.beta) out += fmt::format(" beta={:.17g}", *h.beta);
    out += "\n";
  }
  if (h.init) out += fmt::format("# init: {:.17g},{:.17g},{:.17g}\n", (*h.init)(0), (*h.init)(1), (*h.init)(2));
  out += "t";
  const int n1 = static_cast<int>(ps.tags1.cols()), n2 = static_cast<int>(ps.tags2.cols());
  for (int m = 0; m < n2; ++m)
    for (int n = 0; n < n1; ++n) out += fmt::format(",range_{}_{}", n + 1, n1 + m + 1);
  out += ",v1x,v1y,w1,v2x,v2y,w2";
  if (with_truth) out += ",p12x,p12y,psi12";
  if (with_vref) out += ",vref1x,vref1y";
  return out + "\n";
}

std::string uwb_log_row(const UwbLogRow& row, bool with_truth, bool with_vref) {
  fmt::memory_buffer b;
  auto put = [&](double x) {
    if (std::isfinite(x)) fmt::format_to(std::back_inserter(b), ",{:.17g}", x);
    else fmt::format_to(std::back_inserter(b), ",");
  };
  fmt::format_to(std::back_inserter(b), "{:.17g}", row.t);
  for (Eigen::Index k = 0; k < row.ranges.size(); ++k) put(row.ranges(k));
  for (const Twist2* u : {&row.u1, &row.u2}) {
    put(u->v.x());
    put(u->v.y());
    put(u->omega);
  }
  if (with_truth)
    for (int i = 0; i < 3; ++i) put(row.truth ? (*row.truth)(i) : NAN);
  if (with_vref) {
    put(row.vref1 ? row.vref1->x() : NAN);
    put(row.vref1 ? row.vref1->y() : NAN);
  }
  return std::string(b.data(), b.size()) + "\n";
}

std::string uwb_log_run_header(const Scenario& sc, const RelState& initial_estimate, const std::string& params_ref) {
  UwbLogHeader h;
  h.params_file = params_ref;
  const EstimatorSettings& e = sc.estimator;
  if (e.ekf.Q.isApprox(e.ekf.Q(0, 0) * Mat6::Identity(), 0.0)) h.Q = e.ekf.Q(0, 0);
  h.V = e.ekf.range_variance;
  if (e.P0.isApprox(e.P0(0, 0) * Mat3::Identity(), 0.0)) h.P0 = e.P0(0, 0);
  h.beta = e.ekf.beta;
  h.init = initial_estimate;
  return uwb_log_header(sc.params, h, true, true);
}

std::string uwb_log_step_row(const StepRecord& st, bool final) {
  UwbLogRow row;
  row.t = st.t;
  row.ranges = Eigen::Map<const RangeVector>(st.ranges1.data(), st.num_ranges);
  row.u1 = final ? Twist2{} : st.u_meas[0];  // no input is applied after the final state
  row.u2 = final ? Twist2{} : st.u_meas[1];
  row.truth = st.rel_true[0];
  if (!final) row.vref1 = st.v_ref[0];
  return uwb_log_row(row, true, true);
}

std::string uwb_log_of_run(const Scenario& sc, const RunResult& run, const std::string& params_ref) {
  std::string out = uwb_log_run_header(sc, run.initial_estimate[0], params_ref);
  for (std::size_t k = 0; k < run.steps.size(); ++k) out += uwb_log_step_row(run.steps[k], k + 1 == run.steps.size());
  return out;
}

}  // namespace relsafe

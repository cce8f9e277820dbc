#include "relsafe/sim/uwb_log.hpp"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string_view>

#include "relsafe/sim/input_error.hpp"

namespace relsafe {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// Cells of a CSV line, trimmed (no quoting: the format has none).
void split_csv(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

std::string where(const std::string& path, int line, int col = 0) {
  return col > 0 ? fmt::format("{}:{}:{}", path, line, col) : fmt::format("{}:{}", path, line);
}

/// A finite number written in full (an optional leading '+').
bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

bool is_word(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

constexpr const char* kVersionTag = "relsafe-uwb-log";
constexpr const char* kHeaderForms =
    "a header line is '# key: value' with key params, ekf or init, or the version line '# relsafe-uwb-log 1'; "
    "free comments start with '##'";

/// Lines of a log within the limits: line length, number of lines, bytes.
class LineReader {
 public:
  LineReader(const std::string& path, const UwbLogLimits& limits) : path_(path), limits_(limits) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "expected a log file, got a directory");
    in_.open(path, std::ios::binary);
    if (!in_) throw InputError(path, "", "cannot open the log for reading");
    buf_.resize(limits.max_line_bytes + 2);
  }
  /// The next line without its newline (and a trailing '\r'); false at the end of the file.
  bool next(std::string_view& line) {
    in_.getline(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    const std::streamsize got = in_.gcount();
    if (got == 0 && (in_.eof() || in_.fail())) return false;
    ++line_no_;
    bytes_ += got;
    if (line_no_ > limits_.max_lines)
      throw InputError(where(path_, line_no_), "",
                       fmt::format("expected at most {} lines in a log (split a longer recording)", limits_.max_lines));
    if (bytes_ > limits_.max_bytes)
      throw InputError(where(path_, line_no_), "",
                       fmt::format("expected at most {} bytes in a log (split a longer recording)", limits_.max_bytes));
    std::size_t n = static_cast<std::size_t>(got);
    const bool newline = !in_.fail() && !in_.eof();  // the delimiter was extracted
    if (newline) --n;
    if (in_.fail() && !in_.eof()) n = buf_.size();   // the buffer filled before the end of the line
    if (n > limits_.max_line_bytes)
      throw InputError(where(path_, line_no_), "",
                       fmt::format("expected lines of at most {} bytes (is this a UWB log?)", limits_.max_line_bytes));
    if (n > 0 && buf_[n - 1] == '\r') --n;
    line = std::string_view(buf_.data(), n);
    return true;
  }
  int line_no() const { return line_no_; }
  /// Remembers the position after the current line, to come back to it.
  void mark() {
    mark_pos_ = in_.tellg();
    mark_line_ = line_no_;
    mark_bytes_ = bytes_;
  }
  bool back_to_mark() {
    if (mark_pos_ < 0) return false;
    in_.clear();
    in_.seekg(mark_pos_);
    line_no_ = mark_line_;
    bytes_ = mark_bytes_;
    return static_cast<bool>(in_);
  }

 private:
  std::string path_;
  UwbLogLimits limits_;
  std::ifstream in_;
  std::vector<char> buf_;
  int line_no_ = 0;
  std::int64_t bytes_ = 0;
  std::streampos mark_pos_ = -1;
  int mark_line_ = 0;
  std::int64_t mark_bytes_ = 0;
};

/// Header lines seen so far (each key at most once), with their line numbers.
struct HeaderState {
  std::map<std::string, int, std::less<>> seen;
};

/// A position in a header line, as file:line:column (1-based).
struct HeaderLine {
  const std::string& path;
  int line;
  std::string_view text;  ///< the whole line, starting with '#'
  std::string at(std::string_view part) const {
    return where(path, line, static_cast<int>(part.data() - text.data()) + 1);
  }
};

void parse_ekf_entries(std::string_view value, UwbLogHeader& h, const HeaderLine& hl) {
  std::map<std::string, bool, std::less<>> given;
  std::size_t pos = 0;
  while (pos < value.size()) {
    const std::size_t b = value.find_first_not_of(" \t", pos);
    if (b == std::string_view::npos) break;
    const std::size_t e = value.find_first_of(" \t", b);
    const std::string_view item = value.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
    pos = e == std::string_view::npos ? value.size() : e;
    const auto eq = item.find('=');
    const std::string_view k = item.substr(0, eq);
    if (eq == std::string_view::npos || !(k == "Q" || k == "V" || k == "P0" || k == "beta"))
      throw InputError(hl.at(item), "ekf",
                       fmt::format("expected entries key=number with key Q, V, P0 or beta, got '{}'", item));
    const std::string key = fmt::format("ekf.{}", k);
    if (given[std::string(k)]) throw InputError(hl.at(item), key, "expected each of Q, V, P0, beta at most once");
    given[std::string(k)] = true;
    double v = 0.0;
    const bool positive = k == "V" || k == "P0";
    const std::string_view number = item.substr(eq + 1);
    if (!parse_double(number, v) || (positive ? !(v > 0.0) : !(v >= 0.0)))
      throw InputError(hl.at(number), key,
                       fmt::format("expected a finite number {} 0, got '{}'", positive ? ">" : ">=", number));
    if (k == "Q") h.Q = v;
    else if (k == "V") h.V = v;
    else if (k == "P0") h.P0 = v;
    else h.beta = v;
  }
}

/// One header line (starting with '#', not '##').
void parse_header_line(std::string_view line, UwbLogHeader& h, HeaderState& st, const std::string& path, int line_no) {
  const HeaderLine hl{path, line_no, line};
  const std::string_view text = trim(line.substr(1));
  if (text.substr(0, std::string_view(kVersionTag).size()) == kVersionTag) {
    if (st.seen.count(kVersionTag))
      throw InputError(hl.at(text), kVersionTag,
                       fmt::format("given twice (first on line {})", st.seen.find(kVersionTag)->second));
    st.seen.emplace(kVersionTag, line_no);
    const std::string_view version = trim(text.substr(std::string_view(kVersionTag).size()));
    if (version != "1") throw InputError(hl.at(text), kVersionTag, fmt::format("expected version 1, got '{}'", version));
    return;
  }
  const auto colon = text.find(':');
  const std::string_view key = colon == std::string_view::npos ? std::string_view() : trim(text.substr(0, colon));
  if (!is_word(key))
    throw InputError(where(path, line_no), "", fmt::format("expected a header line, got '{}': {}", line, kHeaderForms));
  if (key != "params" && key != "ekf" && key != "init")
    throw InputError(hl.at(key), std::string(key), fmt::format("unknown header key: {}", kHeaderForms));
  if (const auto it = st.seen.find(key); it != st.seen.end())
    throw InputError(hl.at(key), std::string(key), fmt::format("given twice (first on line {})", it->second));
  st.seen.emplace(std::string(key), line_no);
  const std::string_view value = trim(text.substr(colon + 1));
  if (key == "params") {
    if (value.empty()) throw InputError(hl.at(key), "params", "expected the parameter set's file name");
    h.params_file = std::string(value);
  } else if (key == "ekf") {
    parse_ekf_entries(value, h, hl);
  } else {
    std::vector<std::string_view> cells;
    split_csv(value, cells);
    RelState x;
    bool ok = cells.size() == 3;
    for (int i = 0; ok && i < 3; ++i) ok = parse_double(cells[static_cast<std::size_t>(i)], x(i));
    if (!ok)
      throw InputError(value.empty() ? hl.at(key) : hl.at(value), "init",
                       fmt::format("expected three finite numbers x,y,psi, got '{}'", value));
    h.init = x;
  }
}

/// Reads the header lines; returns false at the end of the file, else `line` is the column line.
bool read_header(LineReader& lines, UwbLogHeader& h, const std::string& path, std::string_view& line) {
  HeaderState st;
  while (lines.next(line)) {
    if (trim(line).empty() || line.substr(0, 2) == "##") continue;
    if (line.front() != '#') return true;
    parse_header_line(line, h, st, path, lines.line_no());
  }
  return false;
}

enum Role { time, range, v1x, v1y, w1, v2x, v2y, w2, p12x, p12y, psi12, x1, y1, psi1, x2, y2, psi2, vref1x, vref1y, kRoles };

bool optional_role(Role r) { return r >= p12x; }  // ground truth and vref may be blank (a row without them)

}  // namespace

struct UwbLogReader::Impl {
  Impl(const std::string& path, const UwbLogLimits& limits) : lines(path, limits) {}
  LineReader lines;
  std::vector<Role> roles;
  std::vector<int> range_index;  // per column, or -1
  std::vector<std::string> names;
  std::array<bool, kRoles> seen{};
  std::vector<std::string_view> cells;
  double t_prev = -INFINITY;
  bool any_row = false;
};

UwbLogReader::UwbLogReader(const std::string& path, const ParameterSet& ps, const UwbLogLimits& limits)
    : path_(path), impl_(new Impl(path, limits)) {
  try {
    Impl& m = *impl_;
    std::string_view line;
    if (!read_header(m.lines, header_, path, line))
      throw InputError(path, "", "expected a column line (t, range_n_m, ..., v1x, ...)");
    const int line_no = m.lines.line_no();
    const int n1 = static_cast<int>(ps.tags1.cols()), n2 = static_cast<int>(ps.tags2.cols());
    const TagLayout layout = ps.layout_for(0);
    num_ranges_ = layout.num_ranges();
    const std::map<std::string_view, Role> named = {
        {"t", time},     {"v1x", v1x},     {"v1y", v1y},     {"w1", w1},   {"v2x", v2x},
        {"v2y", v2y},    {"w2", w2},       {"p12x", p12x},   {"p12y", p12y}, {"psi12", psi12},
        {"x1", x1},      {"y1", y1},       {"psi1", psi1},   {"x2", x2},   {"y2", y2},
        {"psi2", psi2},  {"vref1x", vref1x}, {"vref1y", vref1y}};
    split_csv(line, m.cells);
    for (std::size_t c = 0; c < m.cells.size(); ++c) {
      const std::string name(m.cells[c]);
      const int col = static_cast<int>(c) + 1;
      m.names.push_back(name);
      int n = 0, mm = 0;
      if (std::sscanf(name.c_str(), "range_%d_%d", &n, &mm) == 2 && name == fmt::format("range_{}_{}", n, mm)) {
        if (n < 1 || n > n1 || mm <= n1 || mm > n1 + n2)
          throw InputError(where(path, line_no, col), name,
                           fmt::format("a range column range_n_m with n in 1..{} (robot 1's tags) and m in {}..{} "
                                       "(robot 2's tags) of parameter set {}",
                                       n1, n1 + 1, n1 + n2, ps.source));
        m.roles.push_back(range);
        m.range_index.push_back(layout.range_index(n - 1, mm - n1 - 1));
        range_columns_.push_back(name);
        continue;
      }
      const auto it = named.find(name);
      if (it == named.end())
        throw InputError(where(path, line_no, col), name,
                         "expected a known column: t, range_n_m, v1x, v1y, w1, v2x, v2y, w2, p12x, p12y, psi12, "
                         "x1, y1, psi1, x2, y2, psi2, vref1x, vref1y");
      if (m.seen[it->second]) throw InputError(where(path, line_no, col), name, "expected each column once");
      m.seen[it->second] = true;
      m.roles.push_back(it->second);
      m.range_index.push_back(-1);
    }
    for (const char* req : {"t", "v1x", "v1y", "w1", "v2x", "v2y", "w2"})
      if (!m.seen[named.at(req)]) throw InputError(where(path, line_no), req, "expected this column in the column line");
    if (range_columns_.empty()) throw InputError(where(path, line_no), "range_n_m", "expected at least one range column");
    const auto& seen = m.seen;
    const bool rel = seen[p12x] || seen[p12y] || seen[psi12];
    const bool world = seen[x1] || seen[y1] || seen[psi1] || seen[x2] || seen[y2] || seen[psi2];
    if (rel && !(seen[p12x] && seen[p12y] && seen[psi12]))
      throw InputError(where(path, line_no), "p12x", "expected all of p12x, p12y, psi12 for relative ground truth");
    if (world && !(seen[x1] && seen[y1] && seen[psi1] && seen[x2] && seen[y2] && seen[psi2]))
      throw InputError(where(path, line_no), "x1", "expected all of x1, y1, psi1, x2, y2, psi2 for world ground truth");
    if (rel && world) throw InputError(where(path, line_no), "x1", "expected one form of ground truth, p12* or world poses");
    if (seen[vref1x] != seen[vref1y]) throw InputError(where(path, line_no), "vref1x", "expected both vref1x and vref1y");
    has_truth_ = rel || world;
    has_vref_ = seen[vref1x];
    m.lines.mark();
  } catch (...) {
    delete impl_;
    throw;
  }
}

UwbLogReader::~UwbLogReader() { delete impl_; }

void UwbLogReader::rewind() {
  if (!impl_->lines.back_to_mark())
    throw InputError(path_, "", "expected a regular file (the log is read twice: for the bias calibration, then to replay)");
  impl_->t_prev = -INFINITY;
}

bool UwbLogReader::next(UwbLogRow& row) {
  Impl& m = *impl_;
  std::string_view line;
  for (;;) {
    if (!m.lines.next(line)) {
      if (!m.any_row) throw InputError(path_, "", "expected at least one data row");
      return false;
    }
    if (trim(line).empty() || line.substr(0, 2) == "##") continue;
    if (line.front() == '#')
      throw InputError(where(path_, m.lines.line_no()), "",
                       "expected a data row: header lines go before the column line; free comments start with '##'");
    break;
  }
  const int line_no = m.lines.line_no();
  split_csv(line, m.cells);
  if (m.cells.size() != m.roles.size())
    throw InputError(where(path_, line_no), "",
                     fmt::format("expected {} cells as in the column line, got {}", m.roles.size(), m.cells.size()));
  row.ranges = RangeVector::Constant(num_ranges_, NAN);
  row.truth.reset();
  row.vref1.reset();
  std::array<double, kRoles> v;
  v.fill(NAN);
  bool any_truth_missing = false;
  for (std::size_t c = 0; c < m.cells.size(); ++c) {
    const std::string_view cell = m.cells[c];
    const Role role = m.roles[c];
    const int col = static_cast<int>(c) + 1;
    double x = NAN;
    const bool blank = cell.empty() || cell == "nan" || cell == "NaN";
    if (!blank && !parse_double(cell, x))
      throw InputError(where(path_, line_no, col), m.names[c],
                       fmt::format("expected a number, finite (or an empty cell for a missing range), got '{}'", cell));
    if (role == range) {
      if (x < 0.0)
        throw InputError(where(path_, line_no, col), m.names[c], fmt::format("expected a range >= 0 m, got '{}'", cell));
      row.ranges(m.range_index[c]) = x;
      continue;
    }
    if (blank && !optional_role(role))
      throw InputError(where(path_, line_no, col), m.names[c], "expected a number in this column");
    if (blank && role != vref1x && role != vref1y) any_truth_missing = true;
    v[role] = x;
  }
  row.t = v[time];
  if (!(row.t > m.t_prev))
    throw InputError(where(path_, line_no, 1), "t",
                     fmt::format("expected strictly increasing time stamps (previous {:g}, got {:g})", m.t_prev, row.t));
  m.t_prev = row.t;
  m.any_row = true;
  row.u1 = Twist2{Vec2(v[v1x], v[v1y]), v[w1]};
  row.u2 = Twist2{Vec2(v[v2x], v[v2y]), v[w2]};
  if (has_truth_ && !any_truth_missing) {
    if (m.seen[p12x]) row.truth = RelState(v[p12x], v[p12y], v[psi12]);
    else row.truth = relative_state(Pose2{Vec2(v[x1], v[y1]), v[psi1]}, Pose2{Vec2(v[x2], v[y2]), v[psi2]});
  }
  if (has_vref_ && std::isfinite(v[vref1x]) && std::isfinite(v[vref1y])) row.vref1 = Vec2(v[vref1x], v[vref1y]);
  return true;
}

UwbLog read_uwb_log(const std::string& path, const ParameterSet& ps, const UwbLogLimits& limits) {
  UwbLogReader reader(path, ps, limits);
  UwbLog log;
  log.source = path;
  log.header = reader.header();
  log.range_columns = reader.range_columns();
  log.has_truth = reader.has_truth();
  log.has_vref = reader.has_vref();
  for (UwbLogRow row; reader.next(row);) log.rows.push_back(row);
  return log;
}

std::string uwb_log_params_file(const std::string& path, const UwbLogLimits& limits) {
  LineReader lines(path, limits);
  UwbLogHeader h;
  std::string_view line;
  read_header(lines, h, path, line);
  return h.params_file;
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

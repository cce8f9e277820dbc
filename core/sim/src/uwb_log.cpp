#include "relsafe/sim/uwb_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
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
  if (line <= 0) return col > 0 ? fmt::format("{} (character {})", path, col) : path;  // an option's value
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
    "a header line is '# key: value' with key params, ekf, init or unicycle, or the version line '# relsafe-uwb-log 2' "
    "(or 1); free comments start with '##'";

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
    if (in_.fail() && !in_.eof()) n = buf_.size();  // the buffer filled before the end of the line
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
  std::string ekf_line;  ///< the `# ekf:` line, parsed once the version is known (the version line may follow it)
  int ekf_line_no = 0;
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

/// The value of an entry key=value: a word, or a list of numbers separated by commas, each at its column.
struct EntryValue {
  std::string_view text;
  std::vector<std::string_view> items;
};

/// The numbers of a list entry: `counts` sizes allowed (empty: any from 1 to kMaxRanges), each checked.
std::vector<double> entry_numbers(const EntryValue& v, const HeaderLine& hl, const std::string& key,
                                  std::initializer_list<std::size_t> counts, const char* (*check)(double),
                                  const std::string& what) {
  bool size_ok = counts.size() == 0 ? (!v.items.empty() && v.items.size() <= kMaxRanges)
                                    : std::find(counts.begin(), counts.end(), v.items.size()) != counts.end();
  if (!size_ok) throw InputError(hl.at(v.text), key, fmt::format("expected {}, got '{}'", what, v.text));
  std::vector<double> out;
  for (std::string_view item : v.items) {
    double x = 0.0;
    const char* bad = parse_double(item, x) ? check(x) : "a finite number";
    if (bad)
      throw InputError(hl.at(item.empty() ? v.text : item), key, fmt::format("expected {}, got '{}'", bad, item));
    out.push_back(x);
  }
  return out;
}

template <class Enum>
Enum entry_word(const EntryValue& v, const HeaderLine& hl, const std::string& key,
                std::optional<Enum> (*from)(std::string_view), const char* names) {
  const auto e = from(v.text);
  if (!e) throw InputError(hl.at(v.text), key, fmt::format("expected {}, got '{}'", names, v.text));
  return *e;
}

/// The `# ekf:` entries, key=value separated by blanks, each key once. Version 1: Q, V, P0, beta (one
/// number each); version 2 also the options of estimator_options.hpp. `num_ranges` (0: not known yet)
/// checks the sizes of the per-pair lists.
void parse_ekf_entries(std::string_view value, UwbLogHeader& h, const HeaderLine& hl, int num_ranges) {
  static constexpr std::string_view v1_keys[] = {"Q", "V", "P0", "beta"};
  static constexpr std::string_view v2_keys[] = {
      "prediction", "process_noise", "Q",           "linear",     "angular", "V",   "common_mode",
      "update",     "bias",          "bias_offset", "bias_slope", "P0",      "beta"};
  const bool v1 = h.version == 1;
  const std::string known = v1 ? "Q, V, P0 or beta (version 1)"
                               : "prediction, process_noise, Q, linear, angular, V, common_mode, update, bias, "
                                 "bias_offset, bias_slope, P0 or beta";
  std::map<std::string, bool, std::less<>> given;
  EstimatorSpec& e = h.ekf;
  h.has_ekf = true;
  std::size_t pos = 0;
  while (pos < value.size()) {
    const std::size_t b = value.find_first_not_of(" \t", pos);
    if (b == std::string_view::npos) break;
    const std::size_t end = value.find_first_of(" \t", b);
    const std::string_view item = value.substr(b, end == std::string_view::npos ? std::string_view::npos : end - b);
    pos = end == std::string_view::npos ? value.size() : end;
    const auto eq = item.find('=');
    const std::string_view k = item.substr(0, eq);
    const auto in = [&](const auto& keys) { return std::find(std::begin(keys), std::end(keys), k) != std::end(keys); };
    if (eq == std::string_view::npos || !(v1 ? in(v1_keys) : in(v2_keys))) {
      if (v1 && eq != std::string_view::npos && in(v2_keys))
        throw InputError(hl.at(item), fmt::format("ekf.{}", k),
                         "a version 2 entry: write '# relsafe-uwb-log 2' (or no version line) to use it");
      throw InputError(hl.at(item), "ekf",
                       fmt::format("expected entries key=value with key {}, got '{}'", known, item));
    }
    const std::string key = fmt::format("ekf.{}", k);
    if (given[std::string(k)]) throw InputError(hl.at(item), key, "expected each key at most once");
    given[std::string(k)] = true;
    EntryValue v{item.substr(eq + 1), {}};
    for (std::size_t s = 0;;) {
      const std::size_t c = v.text.find(',', s);
      v.items.push_back(v.text.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      if (c == std::string_view::npos) break;
      s = c + 1;
    }
    const std::string one = v1 ? "one number" : "one number or";
    if (k == "prediction") e.prediction = entry_word(v, hl, key, &ekf_prediction_from_name, kPredictionNames);
    else if (k == "process_noise")
      e.process_noise = entry_word(v, hl, key, &process_noise_from_name, kProcessNoiseNames);
    else if (k == "update") e.update = entry_word(v, hl, key, &ekf_update_from_name, kUpdateNames);
    else if (k == "bias") e.bias = entry_word(v, hl, key, &range_bias_from_name, kBiasNames);
    else if (k == "Q") {
      const auto q = entry_numbers(
          v, hl, key, v1 ? std::initializer_list<std::size_t>{1} : std::initializer_list<std::size_t>{1, 6},
          &check_nonnegative_variance, v1 ? "one number" : "one number or 6 (the diagonal)");
      e.Q = q.size() == 1 ? Eigen::Matrix<double, 6, 1>::Constant(q[0]) : Eigen::Matrix<double, 6, 1>(q.data());
    } else if (k == "P0") {
      const auto q = entry_numbers(
          v, hl, key, v1 ? std::initializer_list<std::size_t>{1} : std::initializer_list<std::size_t>{1, 3},
          &check_variance, v1 ? "one number" : "one number or 3 (the diagonal)");
      e.P0 = q.size() == 1 ? Vec3::Constant(q[0]) : Vec3(q[0], q[1], q[2]);
    } else if (k == "linear" || k == "angular") {
      const auto q =
          entry_numbers(v, hl, key, {1, 2}, &check_nonnegative_variance, "one density or two (robot 1, robot 2)");
      const std::array<double, 2> d{q[0], q.size() == 2 ? q[1] : q[0]};
      (k == "linear" ? e.linear : e.angular) = d;
    } else if (k == "V") {
      e.V = entry_numbers(v, hl, key, {1}, &check_variance, "one number")[0];
    } else if (k == "common_mode") {
      e.common_mode = entry_numbers(v, hl, key, {1}, &check_nonnegative_variance, "one number")[0];
    } else if (k == "beta") {
      e.beta = entry_numbers(v, hl, key, {1}, &check_beta, "one number")[0];
    } else {
      const bool offset = k == "bias_offset";
      const std::string what = num_ranges > 0 ? fmt::format("one number or {} (one per pair)", num_ranges)
                                              : std::string("one number or one per pair");
      const auto q = num_ranges > 0
                         ? entry_numbers(v, hl, key, {1, static_cast<std::size_t>(num_ranges)},
                                         offset ? &check_bias_offset : &check_bias_slope, what)
                         : entry_numbers(v, hl, key, {}, offset ? &check_bias_offset : &check_bias_slope, what);
      (offset ? e.bias_offset : e.bias_slope) = q;
    }
  }
  const ProcessNoise noise = e.process_noise.value_or(ProcessNoise::per_step);
  if (const char* bad = e.check_keys(noise)) throw InputError(hl.at(value.empty() ? hl.text : value), "ekf", bad);
  if (num_ranges > 0)
    if (const char* bad = e.check_bias(num_ranges))
      throw InputError(hl.at(value), "ekf.bias", fmt::format("expected {}", bad));
}

}  // namespace

EstimatorSpec parse_uwb_log_ekf_entries(std::string_view entries, const std::string& source, int num_ranges) {
  UwbLogHeader h;
  const HeaderLine hl{source, 0, entries};
  parse_ekf_entries(entries, h, hl, num_ranges);
  return h.ekf;
}

namespace {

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
    if (version != "1" && version != "2")
      throw InputError(hl.at(text), kVersionTag, fmt::format("expected version 1 or 2, got '{}'", version));
    h.version = version == "1" ? 1 : 2;
    return;
  }
  const auto colon = text.find(':');
  const std::string_view key = colon == std::string_view::npos ? std::string_view() : trim(text.substr(0, colon));
  if (!is_word(key))
    throw InputError(where(path, line_no), "", fmt::format("expected a header line, got '{}': {}", line, kHeaderForms));
  if (key != "params" && key != "ekf" && key != "init" && key != "unicycle")
    throw InputError(hl.at(key), std::string(key), fmt::format("unknown header key: {}", kHeaderForms));
  if (const auto it = st.seen.find(key); it != st.seen.end())
    throw InputError(hl.at(key), std::string(key), fmt::format("given twice (first on line {})", it->second));
  st.seen.emplace(std::string(key), line_no);
  const std::string_view value = trim(text.substr(colon + 1));
  if (key == "params") {
    if (value.empty()) throw InputError(hl.at(key), "params", "expected the parameter set's file name");
    h.params_file = std::string(value);
  } else if (key == "ekf") {
    st.ekf_line = std::string(line);
    st.ekf_line_no = line_no;
  } else if (key == "unicycle") {
    double l = 0.0;
    if (!parse_double(value, l) || !(l > 0.0))
      throw InputError(value.empty() ? hl.at(key) : hl.at(value), "unicycle",
                       fmt::format("expected the unicycles' offset l > 0 (m) of the steered point, got '{}'", value));
    h.unicycle_offset = l;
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
/// `num_ranges` (0: unknown) checks the per-pair lists of the `# ekf:` line.
bool read_header(LineReader& lines, UwbLogHeader& h, const std::string& path, std::string_view& line, int num_ranges) {
  HeaderState st;
  bool found = false;
  while (lines.next(line)) {
    if (trim(line).empty() || line.substr(0, 2) == "##") continue;
    if (line.front() != '#') {
      found = true;
      break;
    }
    parse_header_line(line, h, st, path, lines.line_no());
  }
  if (!st.ekf_line.empty()) {
    const std::string_view ekf_line = st.ekf_line;
    const HeaderLine hl{path, st.ekf_line_no, ekf_line};
    const std::string_view text = trim(ekf_line.substr(1));
    parse_ekf_entries(trim(text.substr(text.find(':') + 1)), h, hl, num_ranges);
  }
  return found;
}

enum Role {
  time,
  range,
  range_std,
  v1x,
  v1y,
  w1,
  v2x,
  v2y,
  w2,
  p12x,
  p12y,
  psi12,
  x1,
  y1,
  psi1,
  x2,
  y2,
  psi2,
  vref1x,
  vref1y,
  vref2x,
  vref2y,
  kRoles
};

bool optional_role(Role r) { return r >= p12x; }  // ground truth and vref may be blank (a row without them)
bool vref_role(Role r) { return r >= vref1x; }

/// `prefix_n_m` with n, m written as plain integers (so range_01_3 is not range_1_3).
bool pair_column(const std::string& name, const char* prefix, int& n, int& m) {
  const std::string form = std::string(prefix) + "_%d_%d";
  return std::sscanf(name.c_str(), form.c_str(), &n, &m) == 2 && name == fmt::format("{}_{}_{}", prefix, n, m);
}

}  // namespace

struct UwbLogReader::Impl {
  Impl(const std::string& path, const UwbLogLimits& limits) : lines(path, limits) {}
  LineReader lines;
  std::vector<Role> roles;
  std::vector<int> range_index;  // per range or std column, or -1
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
    const TagLayout layout = ps.layout_for(0);
    num_ranges_ = layout.num_ranges();
    if (!read_header(m.lines, header_, path, line, num_ranges_))
      throw InputError(path, "", "expected a column line (t, range_n_m, ..., v1x, ...)");
    const int line_no = m.lines.line_no();
    const int n1 = static_cast<int>(ps.tags1.cols()), n2 = static_cast<int>(ps.tags2.cols());
    const std::map<std::string_view, Role> named = {
        {"t", time},    {"v1x", v1x},       {"v1y", v1y},       {"w1", w1},         {"v2x", v2x},
        {"v2y", v2y},   {"w2", w2},         {"p12x", p12x},     {"p12y", p12y},     {"psi12", psi12},
        {"x1", x1},     {"y1", y1},         {"psi1", psi1},     {"x2", x2},         {"y2", y2},
        {"psi2", psi2}, {"vref1x", vref1x}, {"vref1y", vref1y}, {"vref2x", vref2x}, {"vref2y", vref2y}};
    const bool v1 = header_.version == 1;
    split_csv(line, m.cells);
    std::vector<bool> range_seen(static_cast<std::size_t>(num_ranges_), false), std_seen = range_seen;
    std::vector<int> std_column(static_cast<std::size_t>(num_ranges_), 0);
    for (std::size_t c = 0; c < m.cells.size(); ++c) {
      const std::string name(m.cells[c]);
      const int col = static_cast<int>(c) + 1;
      m.names.push_back(name);
      int n = 0, mm = 0;
      const bool is_range = pair_column(name, "range", n, mm);
      if (is_range || pair_column(name, "std", n, mm)) {
        if (!is_range && v1)
          throw InputError(where(path, line_no, col), name,
                           "a version 2 column (per-row range std): write '# relsafe-uwb-log 2' (or no version line)");
        if (n < 1 || n > n1 || mm <= n1 || mm > n1 + n2)
          throw InputError(
              where(path, line_no, col), name,
              fmt::format("a column {0}_n_m with n in 1..{1} (robot 1's tags) and m in {2}..{3} (robot 2's "
                          "tags) of parameter set {4}: the log has more tags than the parameter set",
                          is_range ? "range" : "std", n1, n1 + 1, n1 + n2, ps.source));
        const int k = layout.range_index(n - 1, mm - n1 - 1);
        std::vector<bool>& seen_k = is_range ? range_seen : std_seen;
        if (seen_k[static_cast<std::size_t>(k)])
          throw InputError(where(path, line_no, col), name, "expected each column once");
        seen_k[static_cast<std::size_t>(k)] = true;
        m.roles.push_back(is_range ? range : range_std);
        m.range_index.push_back(k);
        if (is_range) range_columns_.push_back(name);
        else std_column[static_cast<std::size_t>(k)] = col;
        continue;
      }
      const auto it = named.find(name);
      if (it == named.end())
        throw InputError(
            where(path, line_no, col), name,
            "expected a known column: t, range_n_m, std_n_m, v1x, v1y, w1, v2x, v2y, w2, p12x, p12y, psi12, "
            "x1, y1, psi1, x2, y2, psi2, vref1x, vref1y, vref2x, vref2y");
      if (v1 && (it->second == vref2x || it->second == vref2y))
        throw InputError(
            where(path, line_no, col), name,
            "a version 2 column (robot 2's nominal velocity): write '# relsafe-uwb-log 2' (or no version line)");
      if (m.seen[it->second]) throw InputError(where(path, line_no, col), name, "expected each column once");
      m.seen[it->second] = true;
      m.roles.push_back(it->second);
      m.range_index.push_back(-1);
    }
    for (const char* req : {"t", "v1x", "v1y", "w1", "v2x", "v2y", "w2"})
      if (!m.seen[named.at(req)])
        throw InputError(where(path, line_no), req, "expected this column in the column line");
    if (range_columns_.empty())
      throw InputError(where(path, line_no), "range_n_m", "expected at least one range column");
    for (int k = 0; k < num_ranges_; ++k)
      if (std_seen[static_cast<std::size_t>(k)] && !range_seen[static_cast<std::size_t>(k)]) {
        const int col = std_column[static_cast<std::size_t>(k)];
        throw InputError(where(path, line_no, col), m.names[static_cast<std::size_t>(col - 1)],
                         "expected the range column of this std column (range_n_m) too");
      }
    const auto& seen = m.seen;
    const bool rel = seen[p12x] || seen[p12y] || seen[psi12];
    const bool world = seen[x1] || seen[y1] || seen[psi1] || seen[x2] || seen[y2] || seen[psi2];
    if (rel && !(seen[p12x] && seen[p12y] && seen[psi12]))
      throw InputError(where(path, line_no), "p12x", "expected all of p12x, p12y, psi12 for relative ground truth");
    if (world && !(seen[x1] && seen[y1] && seen[psi1] && seen[x2] && seen[y2] && seen[psi2]))
      throw InputError(where(path, line_no), "x1", "expected all of x1, y1, psi1, x2, y2, psi2 for world ground truth");
    if (rel && world)
      throw InputError(where(path, line_no), "x1", "expected one form of ground truth, p12* or world poses");
    if (seen[vref1x] != seen[vref1y])
      throw InputError(where(path, line_no), "vref1x", "expected both vref1x and vref1y");
    if (seen[vref2x] != seen[vref2y])
      throw InputError(where(path, line_no), "vref2x", "expected both vref2x and vref2y");
    columns_.truth =
        rel ? UwbLogColumns::Truth::relative : (world ? UwbLogColumns::Truth::world : UwbLogColumns::Truth::none);
    columns_.range_std = std::find(std_seen.begin(), std_seen.end(), true) != std_seen.end();
    columns_.vref1 = seen[vref1x];
    columns_.vref2 = seen[vref2x];
    m.lines.mark();
  } catch (...) {
    delete impl_;
    throw;
  }
}

UwbLogReader::~UwbLogReader() { delete impl_; }

void UwbLogReader::rewind() {
  if (!impl_->lines.back_to_mark())
    throw InputError(path_, "",
                     "expected a regular file (the log is read more than once: for the calibration or a "
                     "second view, then to replay)");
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
  if (columns_.range_std) row.range_std = RangeVector::Constant(num_ranges_, NAN);
  else row.range_std.resize(0);
  row.truth.reset();
  row.poses.reset();
  row.vref1.reset();
  row.vref2.reset();
  std::array<double, kRoles> v;
  v.fill(NAN);
  bool any_truth_missing = false;
  for (std::size_t c = 0; c < m.cells.size(); ++c) {
    const std::string_view cell = m.cells[c];
    const Role role = m.roles[c];
    const int col = static_cast<int>(c) + 1;
    double x = NAN;
    if (role == range_std) {  // blank: not given; "nan" is not a std
      if (cell.empty()) continue;
      if (!parse_double(cell, x) || !(x > 0.0))
        throw InputError(where(path_, line_no, col), m.names[c],
                         fmt::format("expected a standard deviation > 0 m, finite (or an empty cell), got '{}'", cell));
      row.range_std(m.range_index[c]) = x;
      continue;
    }
    const bool blank = cell.empty() || cell == "nan" || cell == "NaN";
    if (!blank && !parse_double(cell, x))
      throw InputError(where(path_, line_no, col), m.names[c],
                       fmt::format("expected a number, finite (or an empty cell for a missing range), got '{}'", cell));
    if (role == range) {  // a negative range is a measurement too (a calibrated radio near 0 m, or range noise)
      row.ranges(m.range_index[c]) = x;
      continue;
    }
    if (blank && !optional_role(role))
      throw InputError(where(path_, line_no, col), m.names[c], "expected a number in this column");
    if (blank && !vref_role(role)) any_truth_missing = true;
    v[role] = x;
  }
  row.t = v[time];
  if (!(row.t > m.t_prev))
    throw InputError(
        where(path_, line_no, 1), "t",
        fmt::format("expected strictly increasing time stamps (previous {:g}, got {:g})", m.t_prev, row.t));
  m.t_prev = row.t;
  m.any_row = true;
  row.u1 = Twist2{Vec2(v[v1x], v[v1y]), v[w1]};
  row.u2 = Twist2{Vec2(v[v2x], v[v2y]), v[w2]};
  if (columns_.truth != UwbLogColumns::Truth::none && !any_truth_missing) {
    if (columns_.truth == UwbLogColumns::Truth::relative) {
      row.truth = RelState(v[p12x], v[p12y], v[psi12]);
    } else {
      row.poses = std::array<Pose2, 2>{Pose2{Vec2(v[x1], v[y1]), v[psi1]}, Pose2{Vec2(v[x2], v[y2]), v[psi2]}};
      row.truth = relative_state((*row.poses)[0], (*row.poses)[1]);
    }
  }
  if (columns_.vref1 && std::isfinite(v[vref1x]) && std::isfinite(v[vref1y])) row.vref1 = Vec2(v[vref1x], v[vref1y]);
  if (columns_.vref2 && std::isfinite(v[vref2x]) && std::isfinite(v[vref2y])) row.vref2 = Vec2(v[vref2x], v[vref2y]);
  return true;
}

void UwbLogRows::reserve(std::size_t n) {
  fields_.reserve(n);
  ranges_.reserve(n * static_cast<std::size_t>(num_ranges_));
}

void UwbLogRows::push_back(const UwbLogRow& row) {
  const auto nr = static_cast<std::size_t>(row.ranges.size());
  if (fields_.empty() && ranges_.empty()) num_ranges_ = static_cast<int>(nr);
  if (row.ranges.size() != num_ranges_)
    throw std::invalid_argument(fmt::format("UwbLogRows: a row with {} ranges in a log of {}", nr, num_ranges_));
  if (row.range_std.size() != 0 && row.range_std.size() != num_ranges_)
    throw std::invalid_argument(
        fmt::format("UwbLogRows: a row with {} std's in a log of {} ranges", row.range_std.size(), nr));
  if (row.range_std.size() != 0 && !has_std_) {  // the rows before had none: NaN, "not given"
    has_std_ = true;
    range_std_.assign(ranges_.size(), NAN);
  }
  fields_.push_back(row);
  ranges_.insert(ranges_.end(), row.ranges.data(), row.ranges.data() + nr);
  if (has_std_) {
    if (row.range_std.size() != 0) range_std_.insert(range_std_.end(), row.range_std.data(), row.range_std.data() + nr);
    else range_std_.resize(range_std_.size() + nr, NAN);
  }
}

void UwbLogRows::get(std::size_t i, UwbLogRow& row) const {
  static_cast<UwbLogRowFields&>(row) = fields_[i];
  const std::size_t at = i * static_cast<std::size_t>(num_ranges_);
  row.ranges = Eigen::Map<const Eigen::VectorXd>(ranges_.data() + at, num_ranges_);
  if (has_std_) row.range_std = Eigen::Map<const Eigen::VectorXd>(range_std_.data() + at, num_ranges_);
  else row.range_std.resize(0);
}

UwbLog read_uwb_log(const std::string& path, const ParameterSet& ps, const UwbLogLimits& limits) {
  UwbLogReader reader(path, ps, limits);
  UwbLog log;
  log.source = path;
  log.header = reader.header();
  log.range_columns = reader.range_columns();
  log.columns = reader.columns();
  log.has_truth = reader.has_truth();
  log.has_vref = reader.has_vref();
  for (UwbLogRow row; reader.next(row);) log.rows.push_back(row);
  return log;
}

std::string uwb_log_params_file(const std::string& path, const UwbLogLimits& limits) {
  LineReader lines(path, limits);
  UwbLogHeader h;
  std::string_view line;
  read_header(lines, h, path, line, 0);
  return h.params_file;
}

std::string uwb_log_ekf_entries(const EstimatorSpec& e) {
  std::string out;
  auto list = [&](const char* key, const double* x, std::size_t n) {
    out += fmt::format("{}{}=", out.empty() ? "" : " ", key);
    for (std::size_t i = 0; i < n; ++i) out += fmt::format("{}{:.17g}", i ? "," : "", x[i]);
  };
  auto word = [&](const char* key, const char* value) {
    out += fmt::format("{}{}={}", out.empty() ? "" : " ", key, value);
  };
  if (e.prediction) word("prediction", ekf_prediction_name(*e.prediction));
  if (e.process_noise) word("process_noise", process_noise_name(*e.process_noise));
  if (e.Q) {
    const bool same = (e.Q->array() == (*e.Q)(0)).all();
    list("Q", e.Q->data(), same ? 1 : 6);
  }
  if (e.linear) list("linear", e.linear->data(), 2);
  if (e.angular) list("angular", e.angular->data(), 2);
  if (e.V) list("V", &*e.V, 1);
  if (e.common_mode) list("common_mode", &*e.common_mode, 1);
  if (e.update) word("update", ekf_update_name(*e.update));
  if (e.bias) word("bias", range_bias_name(*e.bias));
  if (!e.bias_offset.empty()) list("bias_offset", e.bias_offset.data(), e.bias_offset.size());
  if (!e.bias_slope.empty()) list("bias_slope", e.bias_slope.data(), e.bias_slope.size());
  if (e.P0) {
    const bool same = (e.P0->array() == (*e.P0)(0)).all();
    list("P0", e.P0->data(), same ? 1 : 3);
  }
  if (e.beta) list("beta", &*e.beta, 1);
  return out;
}

std::string uwb_log_header(const ParameterSet& ps, const UwbLogHeader& h, const UwbLogColumns& cols) {
  std::string out = fmt::format("# {} {}\n", kVersionTag, kUwbLogVersion);
  if (!h.params_file.empty()) out += "# params: " + h.params_file + "\n";
  if (h.has_ekf) out += "# ekf: " + uwb_log_ekf_entries(h.ekf) + "\n";
  if (h.init) out += fmt::format("# init: {:.17g},{:.17g},{:.17g}\n", (*h.init)(0), (*h.init)(1), (*h.init)(2));
  if (h.unicycle_offset) out += fmt::format("# unicycle: {}\n", *h.unicycle_offset);  // shortest round trip
  out += "t";
  const int n1 = static_cast<int>(ps.tags1.cols()), n2 = static_cast<int>(ps.tags2.cols());
  for (int m = 0; m < n2; ++m)
    for (int n = 0; n < n1; ++n) out += fmt::format(",range_{}_{}", n + 1, n1 + m + 1);
  out += ",v1x,v1y,w1,v2x,v2y,w2";
  if (cols.range_std)
    for (int m = 0; m < n2; ++m)
      for (int n = 0; n < n1; ++n) out += fmt::format(",std_{}_{}", n + 1, n1 + m + 1);
  if (cols.truth == UwbLogColumns::Truth::relative) out += ",p12x,p12y,psi12";
  if (cols.truth == UwbLogColumns::Truth::world) out += ",x1,y1,psi1,x2,y2,psi2";
  if (cols.vref1) out += ",vref1x,vref1y";
  if (cols.vref2) out += ",vref2x,vref2y";
  return out + "\n";
}

std::string uwb_log_row(const UwbLogRow& row, const UwbLogColumns& cols) {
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
  if (cols.range_std)
    for (Eigen::Index k = 0; k < row.ranges.size(); ++k) put(row.range_std.size() > k ? row.range_std(k) : NAN);
  if (cols.truth == UwbLogColumns::Truth::relative)
    for (int i = 0; i < 3; ++i) put(row.truth ? (*row.truth)(i) : NAN);
  if (cols.truth == UwbLogColumns::Truth::world)
    for (int r = 0; r < 2; ++r) {
      const std::size_t ur = static_cast<std::size_t>(r);
      put(row.poses ? (*row.poses)[ur].p.x() : NAN);
      put(row.poses ? (*row.poses)[ur].p.y() : NAN);
      put(row.poses ? (*row.poses)[ur].psi : NAN);
    }
  for (const auto* vref : {cols.vref1 ? &row.vref1 : nullptr, cols.vref2 ? &row.vref2 : nullptr}) {
    if (!vref) continue;
    put(*vref ? (*vref)->x() : NAN);
    put(*vref ? (*vref)->y() : NAN);
  }
  return std::string(b.data(), b.size()) + "\n";
}

namespace {
constexpr UwbLogColumns kRunColumns{UwbLogColumns::Truth::relative, false, true, true};
}

std::string uwb_log_run_header(const Scenario& sc, const RelState& initial_estimate, const std::string& params_ref) {
  UwbLogHeader h;
  h.params_file = params_ref;
  h.has_ekf = true;
  h.ekf = estimator_spec_of(sc.estimator.ekf, sc.estimator.P0);
  h.init = initial_estimate;
  // The logged pair (robots 1 and 2) as unicycles of one offset, as replay's open-loop analysis models them.
  const RobotModel m1 = robot_model(sc, 0), m2 = robot_model(sc, 1);
  if (m1.kind == RobotModelKind::unicycle && m2.kind == RobotModelKind::unicycle && m1.offset == m2.offset)
    h.unicycle_offset = m1.offset;
  return uwb_log_header(sc.params, h, kRunColumns);
}

std::string uwb_log_step_row(const StepRecord& st, bool final) {
  UwbLogRow row;
  row.t = st.t;
  row.ranges = Eigen::Map<const RangeVector>(st.ranges1.data(), st.num_ranges);
  row.u1 = final ? Twist2{} : st.u_meas[0];  // no input is applied after the final state
  row.u2 = final ? Twist2{} : st.u_meas[1];
  row.truth = st.rel_true[0];
  if (!final) {
    row.vref1 = st.v_ref[0];
    row.vref2 = st.v_ref[1];
  }
  return uwb_log_row(row, kRunColumns);
}

std::string uwb_log_of_run(const Scenario& sc, const RunResult& run, const std::string& params_ref) {
  std::string out = uwb_log_run_header(sc, run.initial_estimate[0], params_ref);
  for (std::size_t k = 0; k < run.steps.size(); ++k) out += uwb_log_step_row(run.steps[k], k + 1 == run.steps.size());
  return out;
}

}  // namespace relsafe

#pragma once
/// @file uwb_log.hpp
/// The UWB log format (docs/replay.md): CSV, one row per time stamp, after `#` header lines.
///
///     # relsafe-uwb-log 2
///     # params: thesis-4.4.yaml                    (optional: parameter set, relative to the log)
///     # ekf: prediction=exact_se2 process_noise=continuous linear=1e-3,1e-3 angular=1e-3,1e-3 V=0.01
///                                                  (optional: estimator settings that produced it)
///     # init: 0.1,-6.0,3.14159                     (optional: robot 1's prior estimate x̂_0)
///     # unicycle: 0.1                              (optional: both robots are unicycles steering the point
///                                                   l = 0.1 m ahead of the wheel axis; replay's default)
///     ## any free comment
///     t,range_1_3,range_2_3,range_1_4,range_2_4,v1x,v1y,w1,v2x,v2y,w2[,std_1_3,...][,p12x,p12y,psi12]
///       [,vref1x,vref1y][,vref2x,vref2y]
///
/// Header lines come before the column line; each is the version line, `# key: value` with a known key
/// (each key once), or a free comment `## ...` (which may also appear among the rows). Units: s, m,
/// m/s, rad/s, rad. `range_n_m` is the range between tag n of robot 1 (n = 1..N1) and tag m of robot 2
/// (m = N1+1..N1+N2), as measured by robot 1 — any layout of the parameter set's tags, up to kMaxTags
/// each; an empty or NaN cell means "not measured". `std_n_m` (version 2, optional, per row) is the
/// standard deviation of that range's error (m, > 0); an empty cell means "use the configured
/// variance". `v1x, v1y, w1` are robot 1's measured body-frame velocity over [t_k, t_{k+1}) (and
/// likewise robot 2's). Ground truth, optional, is either `p12x, p12y, psi12` (robot 2 in robot 1's
/// frame) or both world poses `x1, y1, psi1, x2, y2, psi2`. `vref1x, vref1y` (and, version 2,
/// `vref2x, vref2y`), optional, are the robots' nominal (unfiltered) velocities for the open-loop
/// filter analysis. Version 1 logs (no std, no vref2, the `# ekf:` keys Q, V, P0, beta) read as before.
///
/// A log is read row by row (UwbLogReader): its memory does not grow with its length. Lines longer
/// than UwbLogLimits::max_line_bytes, more lines than max_lines or more bytes than max_bytes are
/// refused, so an endless input (e.g. /dev/zero) ends with an error instead of exhausting memory.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "relsafe/core/range_model.hpp"
#include "relsafe/sim/estimator_options.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/sim/simulator.hpp"

namespace relsafe {

/// A row's values other than its ranges: what a log in memory keeps per row at a fixed size.
struct UwbLogRowFields {
  double t = 0.0;
  Twist2 u1, u2;                              ///< measured velocities held until the next row
  std::optional<RelState> truth;              ///< x₁₂¹ (from p12* or from the world poses)
  std::optional<std::array<Pose2, 2>> poses;  ///< the world poses, when the log gives them
  std::optional<Vec2> vref1, vref2;
};

/// One row as the reader hands it over (room for kMaxRanges pairs: one such row is reused per log).
struct UwbLogRow : UwbLogRowFields {
  RangeVector ranges;     ///< robot 1's view, layout order (index n + N1·m); NaN = missing
  RangeVector range_std;  ///< the std columns in layout order (NaN = not given); empty when the log has none
};

/// The rows of a log in memory: each row's fixed fields, and the ranges (and std's) of all rows in one flat
/// array per log, num_ranges() per row — a row takes the room of the log's pairs, not of kMaxRanges.
class UwbLogRows {
 public:
  std::size_t size() const { return fields_.size(); }
  bool empty() const { return fields_.empty(); }
  void reserve(std::size_t n);
  /// The pairs per row (set by the first row; 0 before it).
  int num_ranges() const { return num_ranges_; }
  /// Appends a copy of `row`. Every row has the first row's number of ranges (std::invalid_argument otherwise) and
  /// a range_std of that size or none (a row without std's among rows with them reads back as NaN std's).
  void push_back(const UwbLogRow& row);
  /// Row i into `row` (its pairs only: no allocation). Precondition: i < size().
  void get(std::size_t i, UwbLogRow& row) const;
  UwbLogRow operator[](std::size_t i) const {
    UwbLogRow row;
    get(i, row);
    return row;
  }
  UwbLogRow front() const { return (*this)[0]; }
  UwbLogRow back() const { return (*this)[size() - 1]; }
  const UwbLogRowFields& fields(std::size_t i) const { return fields_[i]; }

 private:
  int num_ranges_ = 0;
  bool has_std_ = false;
  std::vector<UwbLogRowFields> fields_;
  std::vector<double> ranges_, range_std_;  ///< row i's pairs at [i·num_ranges_, (i + 1)·num_ranges_)
};

inline constexpr int kUwbLogVersion = 2;

struct UwbLogHeader {
  int version = kUwbLogVersion;  ///< the version line's (the current one when the log has none)
  std::string params_file;       ///< as written (empty if absent)
  bool has_ekf = false;          ///< an `# ekf:` line: the settings the log was filtered with
  EstimatorSpec ekf;             ///< its entries (version 1: Q, V, P0, beta only)
  std::optional<RelState> init;
  std::optional<double> unicycle_offset;  ///< `# unicycle: l` (l > 0): the robots are unicycles (replay's --unicycle)
};

/// Which optional columns a log has (the writer's choice, the reader's finding).
struct UwbLogColumns {
  enum class Truth { none, relative, world };
  Truth truth = Truth::none;
  bool range_std = false;
  bool vref1 = false, vref2 = false;
};

struct UwbLog {
  std::string source;
  UwbLogHeader header;
  UwbLogRows rows;
  std::vector<std::string> range_columns;  ///< names present, e.g. range_1_3
  UwbLogColumns columns;
  bool has_truth = false;
  bool has_vref = false;  ///< vref1 columns
};

/// Bounds on what a log may be.
struct UwbLogLimits {
  std::size_t max_line_bytes = 64 * 1024;           ///< one line, without its newline
  std::int64_t max_lines = 100'000'000;             ///< lines of the file (header, rows, blank lines)
  std::int64_t max_bytes = std::int64_t{16} << 30;  ///< 16 GiB
};

/// Reads a log one row at a time, validated against the parameter set's tag counts. Every error is an
/// InputError naming the file, the line and, for a cell, the column (file:line:column), and the key:
/// an unknown, repeated or malformed header line, unordered or duplicate time stamps, a wrong number
/// of cells, a non-numeric or infinite cell (a negative range is read as measured), a std that is not a number > 0 (blank is
/// allowed), an unknown column, a range or std column for a tag the parameter set does not have, a std
/// column without its range column, a version 2 column or header entry in a log that says version 1,
/// a line or file beyond the limits, a directory.
class UwbLogReader {
 public:
  /// Opens `path` and reads its header lines and its column line.
  UwbLogReader(const std::string& path, const ParameterSet& ps, const UwbLogLimits& limits = {});
  ~UwbLogReader();
  UwbLogReader(const UwbLogReader&) = delete;
  UwbLogReader& operator=(const UwbLogReader&) = delete;

  const std::string& source() const { return path_; }
  const UwbLogHeader& header() const { return header_; }
  const std::vector<std::string>& range_columns() const { return range_columns_; }
  const UwbLogColumns& columns() const { return columns_; }
  bool has_truth() const { return columns_.truth != UwbLogColumns::Truth::none; }
  bool has_vref() const { return columns_.vref1; }
  int num_ranges() const { return num_ranges_; }
  /// The next row; false at the end of the log (InputError if it had no row at all).
  bool next(UwbLogRow& row);
  /// Back to the first row (the bias calibration reads the rows twice).
  void rewind();

 private:
  struct Impl;
  std::string path_;
  UwbLogHeader header_;
  std::vector<std::string> range_columns_;
  UwbLogColumns columns_;
  int num_ranges_ = 0;
  Impl* impl_ = nullptr;
};

/// Reads a whole log into memory (UwbLogReader row by row; for tests and small logs).
UwbLog read_uwb_log(const std::string& path, const ParameterSet& ps, const UwbLogLimits& limits = {});
/// The `# params:` line of a log, reading and validating its header lines only (to find the parameter set).
std::string uwb_log_params_file(const std::string& path, const UwbLogLimits& limits = {});

/// The entries of an `# ekf:` line (version 2) from another source, e.g. `relsafe replay --ekf`'s value:
/// each entry validated as in a log, an error naming `source`, the character and the key.
EstimatorSpec parse_uwb_log_ekf_entries(std::string_view entries, const std::string& source, int num_ranges);

/// Writer: the header lines (version 2; the `# ekf:` line when h.has_ekf) and the column line for a log
/// with the given columns.
std::string uwb_log_header(const ParameterSet& ps, const UwbLogHeader& h, const UwbLogColumns& cols);
/// One row in the column order of uwb_log_header (absent values are written as empty cells).
std::string uwb_log_row(const UwbLogRow& row, const UwbLogColumns& cols);
/// The `# ekf:` entries of a spec, as the header line writes them ("prediction=exact_se2 V=0.01 ...").
std::string uwb_log_ekf_entries(const EstimatorSpec& e);

/// The log of a recorded simulation run as robot 1 saw it: its measured ranges, both robots'
/// measured velocities ũ, ground truth, its nominal velocity, and the estimator settings and prior
/// in the header (`params_ref` goes in the `# params:` line). Replaying it reproduces the run's
/// robot-1 estimates.
std::string uwb_log_of_run(const Scenario& sc, const RunResult& run, const std::string& params_ref);
/// The same, streamed: the header lines of a run's log (robot 1's prior `initial_estimate`), then one
/// row per step as simulate_run hands it to a StepSink (`final`: the last step, which has no input).
std::string uwb_log_run_header(const Scenario& sc, const RelState& initial_estimate, const std::string& params_ref);
std::string uwb_log_step_row(const StepRecord& step, bool final);

}  // namespace relsafe

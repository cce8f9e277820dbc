#pragma once
/// @file sweep.hpp
/// Design-space sweeps (docs/sweep.md): one certificate (and optionally QP-feasibility radii and a
/// Monte Carlo campaign) per cell of a grid or of a low-discrepancy sample over parameter keys.
///
/// A cell's result is a function of the spec and the cell index alone: its values come from the index
/// (grid: mixed radix, the first axis slowest; sample: the index-th point), its seeds from the spec's
/// seeds by run_seed(seed, index) (core/random.hpp). Thread counts, ranks and evaluation order never
/// enter, so any schedule writes the same sweep.csv bytes.
///
/// The cell's result travels and is stored as one line of compact JSON (`cell record`); the CSV row,
/// the JSON document and the counts are formatted from the records.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/core/digest.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe::certify {

inline constexpr const char* kSweepSchema = "relsafe.sweep/1";
/// Most cells a spec may have without `--force` (and at most kMaxForcedSweepCells with it).
inline constexpr long long kMaxSweepCells = 100'000;
inline constexpr long long kMaxForcedSweepCells = 100'000'000;

/// One axis of a grid: a key and its values (as listed, or expanded from linspace / logspace).
struct SweepAxis {
  std::string key;
  std::string kind;  ///< "values", "linspace" or "logspace"
  std::vector<double> values;
};

/// A Halton sample over a box (the only sequence implemented; docs/sweep.md): point i (0-based) is
/// the radical inverse of i + 1 in the d-th prime for coordinate d, shifted modulo 1 by a
/// Cranley–Patterson rotation drawn from `seed` (seed 0: no rotation), scaled into [lo, hi].
struct SweepSample {
  std::string method = "halton";
  long long count = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> keys;
  std::vector<std::pair<double, double>> box;  ///< [lo, hi] per key
  std::vector<double> shift;                   ///< the rotation per key (zeros for seed 0)
};

struct SweepMonteCarlo {
  int runs = 0;
  std::uint64_t seed = 1;  ///< cell i runs its campaign with seed run_seed(seed, i)
  double confidence = 0.95;
  BinomialIntervalMethod interval = BinomialIntervalMethod::clopper_pearson;
};

struct SweepSpec {
  std::string spec_file;
  std::string name;
  std::string base;       ///< the base file as written in the spec
  std::string base_path;  ///< resolved against the spec's directory
  bool base_is_scenario = false;
  std::string variant;          ///< a scenario base's variant (empty: the scenario has none)
  std::vector<SweepAxis> axes;  ///< grid (empty when `sample` is set)
  std::optional<SweepSample> sample;
  std::vector<std::string> claims;  ///< certificate claim ids per cell
  bool feasibility = false;         ///< QP infeasibility radii per family
  long max_boxes = 100'000;         ///< prover boxes per pass of a claim, per cell
  long search_budget = 2000;        ///< witness-search evaluations per claim, per cell
  std::uint64_t seed = 1;           ///< cell i's certificate uses seed run_seed(seed, i)
  std::optional<SweepMonteCarlo> monte_carlo;
  std::string hash;  ///< FNV-1a 64 of the spec echo and the base file's bytes (hex)
};

/// Loads and validates a spec (every axis value is tried once through the base file's loader). Refuses
/// with InputError naming the spec file and the key: unknown keys, empty or non-numeric axes, linspace /
/// logspace with n < 1, logspace bounds <= 0, keys the base does not have or values its loader refuses,
/// scenario-only settings on a parameter-set base, more than kMaxSweepCells cells unless `force`.
SweepSpec load_sweep_spec(const std::string& path, bool force = false);

/// The swept keys in column order (the grid's axes, or the sample's box keys).
std::vector<std::string> sweep_keys(const SweepSpec& spec);
long long sweep_cell_count(const SweepSpec& spec);
/// The values of cell `index` for sweep_keys(spec).
std::vector<double> sweep_cell_values(const SweepSpec& spec, long long index);
/// The overrides ("dotted.key=value") that cell `index` applies to the base file.
std::vector<std::string> sweep_cell_overrides(const SweepSpec& spec, long long index);

/// Evaluates cell `index` (single-threaded) and returns its record (one line of compact JSON, no newline).
std::string evaluate_sweep_cell(const SweepSpec& spec, long long index);

/// The spec as JSON (what sweep.json echoes and the hash covers).
nlohmann::json sweep_spec_json(const SweepSpec& spec);

/// The CSV header and a record's CSV row (docs/sweep.md lists the columns), each without a newline.
std::string sweep_csv_header(const SweepSpec& spec);
std::string sweep_csv_row(const SweepSpec& spec, const std::string& record);
/// sweep.csv: the header, then one row per record (records[i] is cell i's).
std::string sweep_csv(const SweepSpec& spec, const std::vector<std::string>& records);
/// sweep.json: the spec echo, the seeds, every cell's record and the counts per claim and verdict.
nlohmann::json sweep_json(const SweepSpec& spec, const std::vector<std::string>& records);

// ---- the resume store: DIR/sweep-spec.json and DIR/cells/<index>.cell ----

/// The manifest written into a sweep directory before any cell: the spec echo and its hash.
std::string sweep_manifest_text(const SweepSpec& spec);
/// The hash recorded in a manifest's text, or nullopt if the text is not a sweep manifest.
std::optional<std::string> sweep_manifest_hash(const std::string& manifest_text);
/// The spec a manifest echoes (for sweep-merge, which has only the directories): formatting works on it,
/// evaluating cells does not (base_path is the base as written). Throws InputError naming `source`.
SweepSpec sweep_spec_from_manifest(const std::string& manifest_text, const std::string& source);
/// The file name of cell `index` under DIR/cells/ ("00000042.cell").
std::string sweep_cell_file_name(long long index);
/// A cell file's text: a header line (format, spec hash, index, FNV-1a 64 of the record) and the record.
std::string encode_sweep_cell(const SweepSpec& spec, long long index, const std::string& record);
/// The record of a cell file's text when it is whole (header, hash, index and checksum agree), else nullopt.
std::optional<std::string> decode_sweep_cell(const SweepSpec& spec, long long index, const std::string& text);

using relsafe::fnv1a64_hex;  // 64-bit FNV-1a of `bytes` as 16 hex digits (relsafe/core/digest.hpp)

/// `--shard i/N`: which cells a process computes (index ≡ i mod N).
struct SweepShard {
  long long index = 0;
  long long count = 1;
  bool owns(long long cell) const { return cell % count == index; }
};
/// Parses "i/N" with 0 <= i < N, 1 <= N <= 1000000; throws InputError naming `option`.
SweepShard parse_sweep_shard(const std::string& text, const std::string& option);

}  // namespace relsafe::certify

namespace relsafe::certify {

/// The data of one heat map: claim `claim` over the swept keys x and y (indices into sweep_keys). CSV
/// columns x, y, verdict (0 proved, 1 unknown, 2 falsified), margin (empty when unknown); one row per
/// distinct (x, y), the worst verdict and the smallest margin over the other keys' values.
struct SweepHeatmap {
  std::string claim;
  std::size_t x = 0, y = 0;
  std::string stem;  ///< "<claim>__<key x>__<key y>"
  std::string csv;
};
/// One heat map per claim and pair of swept keys (none with a single key).
std::vector<SweepHeatmap> sweep_heatmaps(const SweepSpec& spec, const std::vector<std::string>& records);

/// report.md: per claim, the counts, and the region in words — the box spanned by the proved cells'
/// values and whether every cell in it is proved ("prop2.boundary is proved for every cell with
/// safety.gamma <= 0.3 and safety.kb >= 0.8"), the same for falsified, and the smallest proved margin;
/// `figures` are the heat maps' PNG paths relative to the report (listed under their claim).
std::string sweep_report_markdown(const SweepSpec& spec, const std::vector<std::string>& records,
                                  const std::vector<std::pair<std::string, std::string>>& figures);

}  // namespace relsafe::certify

// `relsafe sweep` and `relsafe sweep-merge`: design-space sweeps (docs/sweep.md). Parses, prepares the
// sweep directory, hands the cells to the scheduler (threads or MPI ranks), writes the files; the spec,
// the cells, their records and the outputs' contents are relsafe::certify's (sweep.hpp).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "cell_scheduler.hpp"
#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "progress.hpp"
#include "relsafe/certify/sweep.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/input_text.hpp"
#include "sweep_report.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

using namespace relsafe::certify;

constexpr const char* kManifestName = "sweep-spec.json";

struct SweepCliOptions {
  std::string spec, out = "out/sweep", shard = "0/1";
  int threads = 1;
  bool force = false, no_plots = false, quiet = false;
};

struct MergeCliOptions {
  std::vector<std::string> dirs;
  std::string out;
  bool no_plots = false, quiet = false;
};

/// The text of a file, or nullopt when it cannot be read.
std::optional<std::string> slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Refuses an --out that is not an empty (or absent) directory or a sweep directory of the same spec.
void check_sweep_dir(const fs::path& dir, const SweepSpec& spec) {
  std::error_code ec;
  const auto st = fs::symlink_status(dir, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st))
    throw InputError("--out", "", fmt::format("{} exists and is not a directory", dir.string()));
  const fs::path manifest = dir / kManifestName;
  if (!fs::exists(manifest)) {
    if (!fs::is_empty(dir, ec))
      throw InputError("--out", "",
                       fmt::format("{} is not empty and holds no sweep ({} missing): use a new directory", dir.string(),
                                   kManifestName));
    return;
  }
  const auto text = slurp(manifest);
  const auto hash = text ? sweep_manifest_hash(*text) : std::nullopt;
  if (!hash) throw InputError("--out", "", fmt::format("{} is not a sweep manifest", manifest.string()));
  if (*hash != spec.hash)
    throw InputError("--out", "",
                     fmt::format("{} holds a sweep of another spec (spec hash {}, this spec {}): use a new directory",
                                 dir.string(), *hash, spec.hash));
}

/// The records of the finished cells of `dir` that `wanted` selects; damaged cell files are removed.
std::map<long long, std::string> read_finished_cells(const fs::path& dir, const SweepSpec& spec,
                                                     const std::function<bool(long long)>& wanted, long long* damaged) {
  std::map<long long, std::string> out;
  const long long n = sweep_cell_count(spec);
  const fs::path cells = dir / "cells";
  std::error_code ec;
  if (!fs::is_directory(cells, ec)) return out;
  for (const auto& entry : fs::directory_iterator(cells)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(".") && name.find(".tmp-") != std::string::npos) {  // a killed run's temporary file
      fs::remove(entry.path(), ec);
      continue;
    }
    if (name.size() != 13 || name.compare(8, 5, ".cell") != 0 || name.find_first_not_of("0123456789") < 8) continue;
    const long long index = std::stoll(name.substr(0, 8));
    if (index >= n || !wanted(index)) continue;
    const auto text = slurp(entry.path());
    if (const auto record = text ? decode_sweep_cell(spec, index, *text) : std::nullopt) {
      out.emplace(index, *record);
    } else {
      fs::remove(entry.path(), ec);  // recomputed
      if (damaged != nullptr) ++*damaged;
    }
  }
  return out;
}

std::vector<std::string> in_order(const std::map<long long, std::string>& cells) {
  std::vector<std::string> records;
  for (const auto& [index, record] : cells) records.push_back(record);
  return records;
}

int run_sweep(const SweepCliOptions& o) {
  const std::unique_ptr<CellScheduler> scheduler = make_cell_scheduler();
  if (o.threads < 1 || o.threads > 1024)
    throw InputError("--threads", "", fmt::format("expected 1 to 1024, got {}", o.threads));
  const SweepShard shard = parse_sweep_shard(o.shard, "--shard");
  const SweepSpec spec = load_sweep_spec(o.spec, o.force);
  const fs::path dir(o.out);
  const long long n = sweep_cell_count(spec);

  std::map<long long, std::string> finished;
  std::vector<long long> pending;
  long long damaged = 0;
  if (scheduler->coordinator()) {
    try {
      check_sweep_dir(dir, spec);
      fs::create_directories(dir / "cells");
      if (!fs::exists(dir / kManifestName)) write_file_atomic(dir / kManifestName, sweep_manifest_text(spec));
      finished = read_finished_cells(
          dir, spec, [&](long long i) { return shard.owns(i); }, &damaged);
      for (long long i = shard.index; i < n; i += shard.count)
        if (!finished.contains(i)) pending.push_back(i);
    } catch (...) {
      scheduler->go_ahead(false);
      throw;
    }
    if (!scheduler->go_ahead(true)) return kBadInputStatus;
  } else if (!scheduler->go_ahead(true)) {
    return kBadInputStatus;  // rank 0 refused the output directory and said why
  }

  const long long total = static_cast<long long>(finished.size() + pending.size());
  ProgressBar bar("sweep", scheduler->coordinator() && !o.quiet && stderr_is_terminal());
  const auto store = [&](long long index, const std::string& record) {
    write_file_atomic(dir / "cells" / sweep_cell_file_name(index), encode_sweep_cell(spec, index, record));
    finished.emplace(index, record);
    bar.update(static_cast<int>(finished.size()), static_cast<int>(total));
  };
  if (scheduler->coordinator() && !o.quiet)
    fmt::print("relsafe sweep: {} ({} cells{}), {} finished before, {} damaged and recomputed, {} to compute on {}\n",
               o.spec, n, shard.count > 1 ? fmt::format(", shard {}/{}", shard.index, shard.count) : "",
               finished.size(), damaged, pending.size(), scheduler->describe(o.threads));
  scheduler->run(
      pending, o.threads, spec.hash, [&spec](long long i) { return evaluate_sweep_cell(spec, i); }, store);
  bar.finish();
  if (!scheduler->coordinator()) return 0;

  if (shard.count > 1) {
    if (!o.quiet)
      fmt::print("shard {}/{}: {} cells in {}/cells; combine the shards with relsafe sweep-merge\n", shard.index,
                 shard.count, finished.size(), dir.string());
    return 0;
  }
  write_sweep_outputs(dir, spec, in_order(finished), !o.no_plots);
  if (!o.quiet) print_sweep_summary(dir, spec, in_order(finished));
  return 0;
}

int run_sweep_merge(const MergeCliOptions& o) {
  if (o.dirs.empty()) throw InputError("sweep-merge", "", "expected the shards' sweep directories");
  std::optional<SweepSpec> spec;
  std::string first;
  for (const auto& d : o.dirs) {
    const fs::path manifest = fs::path(d) / kManifestName;
    const auto text = slurp(manifest);
    if (!text) throw InputError(d, "", fmt::format("expected a sweep directory ({} missing)", kManifestName));
    SweepSpec s = sweep_spec_from_manifest(*text, manifest.string());
    if (!spec) {
      spec = std::move(s);
      first = d;
    } else if (s.hash != spec->hash) {
      throw InputError(d, "",
                       fmt::format("is a sweep of another spec (hash {}, {} has {})", s.hash, first, spec->hash));
    }
  }
  std::map<long long, std::string> cells;
  std::map<long long, std::string> from;
  for (const auto& d : o.dirs) {
    long long damaged = 0;
    for (auto& [index, record] : read_finished_cells(
             d, *spec, [](long long) { return true; }, &damaged)) {
      if (cells.contains(index))
        throw InputError(d, "", fmt::format("cell {} is also in {}: the shards overlap", index, from[index]));
      cells.emplace(index, std::move(record));
      from.emplace(index, d);
    }
    if (damaged > 0)
      throw InputError(
          d, "",
          fmt::format("{} damaged cell file(s) (removed): rerun that shard's relsafe sweep to recompute them",
                      damaged));
  }
  const long long n = sweep_cell_count(*spec);
  if (static_cast<long long>(cells.size()) != n) {
    std::vector<long long> missing;
    for (long long i = 0; i < n && missing.size() < 5; ++i)
      if (!cells.contains(i)) missing.push_back(i);
    throw InputError("sweep-merge", "",
                     fmt::format("the shards hold {} of {} cells (missing e.g. {}): a shard is incomplete or absent",
                                 cells.size(), n, fmt::join(missing, ", ")));
  }
  StagedOutputDir staged(o.out, "--out", "sweep-merge");
  write_file_atomic(staged.path() / kManifestName, sweep_manifest_text(*spec));
  for (const auto& [index, record] : cells)
    write_file_atomic(staged.path() / "cells" / sweep_cell_file_name(index), encode_sweep_cell(*spec, index, record));
  write_sweep_outputs(staged.path(), *spec, in_order(cells), !o.no_plots);
  staged.commit();
  if (!o.quiet) print_sweep_summary(staged.target(), *spec, in_order(cells));
  return 0;
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto st = std::make_shared<SweepCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "design-space sweep: a certificate (and QP-feasibility radii, a Monte Carlo campaign) per cell (docs/sweep.md)");
  sub->add_option("spec", st->spec, "sweep spec (YAML), e.g. examples/sweeps/thesis-gamma-kb.yaml")->required();
  sub->add_option(
         "--out", st->out,
         "sweep directory: cells/, sweep.csv, sweep.json, report.md, heatmaps/ (a rerun on it resumes; another "
         "spec's directory is refused)")
      ->capture_default_str();
  sub->add_option("--threads", st->threads, "cells computed in parallel by this process (results do not depend on it)")
      ->capture_default_str();
  sub->add_option("--shard", st->shard, "compute the cells with index = i mod N only (combine with sweep-merge)")
      ->capture_default_str();
  sub->add_flag("--force", st->force, fmt::format("allow more than {} cells", kMaxSweepCells));
  sub->add_flag("--no-plots", st->no_plots, "do not render the heat maps (their CSV and scripts are still written)");
  sub->add_flag("-q,--quiet", st->quiet, "no summary, no progress bar");
  return {sub, [st] { return run_sweep(*st); }};
}

Command add_sweep_merge_command(CLI::App& app) {
  auto st = std::make_shared<MergeCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep-merge", "combine the shards of a sweep (--shard i/N) into one sweep directory (docs/sweep.md)");
  sub->add_option("dirs", st->dirs, "the shards' sweep directories")->required();
  sub->add_option("--out", st->out, output_dir_help("merged sweep directory"))->required();
  sub->add_flag("--no-plots", st->no_plots, "do not render the heat maps");
  sub->add_flag("-q,--quiet", st->quiet, "no summary");
  return {sub, [st] { return run_sweep_merge(*st); }};
}

}  // namespace relsafe::cli

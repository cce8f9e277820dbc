// `relsafe certify`: the certificate of a parameter set — every claim proved, falsified or unknown —
// as JSON, a Markdown report and the QP-feasibility figure (docs/certify.md). Parses, calls
// relsafe::certify, writes files; no math here.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "relsafe/certify/certificate.hpp"
#include "relsafe/certify/measured_errors.hpp"
#include "relsafe/certify/proof_export.hpp"
#include "relsafe/sim/input_text.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/claims.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

using namespace relsafe::certify;

struct CertifyCliOptions {
  std::string params;
  std::string claims;
  double budget = 1200.0;
  long max_boxes = 4'000'000;
  long search_budget = 20000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string shares;
  int joint_k = 8;
  double joint_distance = 0.0;
  bool joint_distance_given = false;
  std::string json, report, out, errors, proof;
  MeasuredErrorOptions measured;
  bool json_given = false, report_given = false, out_given = false,
       proof_given = false;  // an empty value is refused, not a default
  bool no_plots = false, quiet = false;
};

std::vector<std::string> split_claims(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    if (b == std::string::npos) continue;
    const std::string id = item.substr(b, e - b + 1);
    if (std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
  }
  if (!list.empty() && out.empty())
    throw InputError("--claims", "",
                     fmt::format("expected claim ids from: {}", fmt::join(certificate_claim_ids(), ", ")));
  return out;
}

std::vector<double> split_shares(const std::string& list) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double w = 0.0;
    try {
      w = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(' ', used) != std::string::npos)
      throw InputError("--shares", "", fmt::format("expected comma-separated shares w in [0, 1], got '{}'", item));
    out.push_back(w);
  }
  return out;
}

std::string feasibility_csv(const Certificate& c) {
  std::string csv = "radius";
  for (const auto& r : c.feasibility)
    csv += fmt::format(",{0}_r{1}{2}_min,{0}_r{1}{2}_max", family_name(r.family), r.robot,
                       r.share ? fmt::format("_w{}", *r.share) : std::string());
  csv += "\n";
  if (c.feasibility.empty()) return csv;
  for (std::size_t i = 0; i < c.feasibility.front().profile.size(); ++i) {
    csv += fmt::format("{:.6g}", c.feasibility.front().profile[i].radius);
    for (const auto& r : c.feasibility)
      csv += fmt::format(",{:.9g},{:.9g}", r.profile[i].margin_min, r.profile[i].margin_max);
    csv += "\n";
  }
  return csv;
}

std::string feasibility_gnuplot(const Certificate& c, const std::string& csv_name) {
  const auto& f0 = c.feasibility.front();
  std::string gp = "set datafile separator ','\nset key bottom right box opaque\nset grid\n";
  gp += fmt::format(
      "set title {} noenhanced\n",
      gp_quote(fmt::format("{}: QP feasibility margin by |p_hat| (the QP is infeasible below 0)", c.params.name)));
  gp += "set xlabel '|p\\_hat| [m]'\nset ylabel 'b(p\\_hat) - min_{v in U_{ad}} a(p\\_hat)^T v'\n";
  gp += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lc rgb 'black'\n", f0.two_R);
  gp += fmt::format("set label '2R' at {},graph 0.95 offset 0.5,0\n", f0.two_R);
  gp += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 3 lc rgb 'gray40'\n", f0.two_R_minus_gamma);
  gp += fmt::format("set label '2R - {{/Symbol g}}' at {},graph 0.88 offset 0.5,0\n", f0.two_R_minus_gamma);
  gp += fmt::format("set xrange [0:{}]\nset yrange [-1:1]\n", std::min(c.params.rho_max, 3 * f0.two_R));
  gp += "plot 0 with lines lc rgb 'black' lw 1 notitle";
  int col = 2, k = 1;
  for (const auto& r : c.feasibility) {
    const std::string name =
        fmt::format("{}{}{}", family_name(r.family), c.feasibility.size() > 5 ? fmt::format(" r{}", r.robot) : "",
                    r.share ? fmt::format(" w = {}", *r.share) : std::string());
    gp += fmt::format(", {0} using 1:{1} every ::1 with lines lw 2 lc {3} title {2} noenhanced", gp_quote(csv_name),
                      col, gp_quote(name + ", worst direction"), k);
    gp += fmt::format(", {0} using 1:{1} every ::1 with lines lw 1 dt 2 lc {3} title {2} noenhanced",
                      gp_quote(csv_name), col + 1, gp_quote(name + ", best direction"), k);
    col += 2;
    ++k;
  }
  gp += "\n";
  return gp;
}

void print_summary(const Certificate& c) {
  fmt::print("relsafe certify: {} ({}), budget {:g} s, seed {}\n", c.params.name, c.parameter_file,
             c.options.budget_seconds, c.options.seed);
  fmt::print("{:<26} {:<10} {:>12} {:>10} {:>8}\n", "claim", "verdict", "margin", "coverage", "seconds");
  for (const auto& e : c.entries) {
    std::string id = e.robot > 0 && c.entries.size() > 1 && e.robot == 2 ? e.id + " (r2)" : e.id;
    if (e.share) id += fmt::format(" w={}", *e.share);
    std::string margin = "-";
    if (e.margin) {
      const double m = *e.margin + 0.0;  // no "-0"
      margin = e.status == ProofStatus::proved ? fmt::format(">= {:.3g}", m) : fmt::format("{:.3g}", m);
    }
    fmt::print("{:<26} {:<10} {:>12} {:>9.4g}% {:>8.2f}\n", id, proof_status_name(e.status), margin, 100.0 * e.coverage,
               e.seconds);
  }
  for (const auto& r : c.feasibility)
    fmt::print(
        "qp.feasible.{} (robot {}{}): infeasible up to |p_hat| = {:.3g} m in the worst direction, {:.3g} m in every "
        "direction (2R = {:.3g}, 2R - gamma = {:.3g})\n",
        family_name(r.family), r.robot, r.share ? fmt::format(", w = {}", *r.share) : std::string(),
        r.infeasible_radius_worst, r.infeasible_radius_best, r.two_R, r.two_R_minus_gamma);
  for (const auto& r : c.joint)
    fmt::print(
        "qp.joint.{} (robot {}{}): neighbours at >= {:.3g} m: largest k proved {} of {}{}; crowding limit d* = {}\n",
        family_name(r.family), r.robot, r.share ? fmt::format(", w = {}", *r.share) : std::string(), r.distance,
        r.largest_proved_k, r.k_max, r.failing_k ? fmt::format(", fails at k = {}", *r.failing_k) : std::string(),
        r.crowding_limit ? fmt::format("{:.4g} m", *r.crowding_limit) : std::string("beyond rho_max"));
  fmt::print("{} proved, {} falsified, {} unknown in {:.1f} s -> exit status {}\n", c.count(ProofStatus::proved),
             c.count(ProofStatus::falsified), c.count(ProofStatus::unknown), c.seconds, c.exit_status());
  fmt::print(
      "proved: sound proof over the whole domain; falsified: witness checked exactly; unknown: budget ran out.\n");
}

/// The file stem of the figure written beside a --report file.
std::string report_figure_stem(const fs::path& report) { return report.stem().string() + "_qp_feasibility"; }

/// Writes the figure (CSV, gnuplot script, PNG) into `dir` with the file stem `stem`; returns the PNG's name.
std::string write_figure(const Certificate& c, const fs::path& dir, const std::string& stem, bool plots) {
  if (c.feasibility.empty()) return {};
  write_file_atomic(dir / (stem + ".csv"), feasibility_csv(c));
  if (!plots) return {};
  if (!render_gnuplot(dir, stem, feasibility_gnuplot(c, stem + ".csv"), 900, 600)) return {};
  return stem + ".png";
}

int run_certify(const CertifyCliOptions& o) {
  if (!(o.budget > 0 && o.budget <= 86400))
    throw InputError("--budget", "", fmt::format("expected seconds in (0, 86400], got {}", o.budget));
  if (o.max_boxes < 1000 || o.max_boxes > 4'000'000'000L)
    throw InputError("--max-boxes", "",
                     fmt::format("expected an integer from 1000 to 4000000000, got {}", o.max_boxes));
  if (o.search_budget < 100 || o.search_budget > 100000000)
    throw InputError("--search-budget", "",
                     fmt::format("expected an integer from 100 to 100000000, got {}", o.search_budget));
  if (o.threads < 0) throw InputError("--threads", "", fmt::format("expected an integer >= 0, got {}", o.threads));
  if (o.json_given) check_output_file("--json", o.json);
  if (o.report_given) {
    check_output_file("--report", o.report);
    const fs::path dir = fs::path(o.report).parent_path(), stem = report_figure_stem(o.report);
    for (const char* ext : {".csv", ".gp", ".png", ".gp.log"})
      check_output_file("--report", dir / (stem.string() + ext));
  }

  CertifyOptions co;
  co.claims = split_claims(o.claims);
  co.budget_seconds = o.budget;
  co.max_boxes = o.max_boxes;
  co.falsifier_budget = o.search_budget;
  co.seed = o.seed;
  co.threads = o.threads;
  co.shares = split_shares(o.shares);
  co.joint_k_max = o.joint_k;
  if (o.joint_distance_given) co.joint_distance = o.joint_distance;
  // w1 + w2 = 1 is decided as `assumption.weights` rather than rejected
  const ParameterSet loaded =
      verify::load_parameter_set_or_scenario(o.params, ParameterSetChecks{.weights_sum_to_one = false});
  // --errors: certify with the measured gamma and moments in place of the set's (measured_errors.hpp).
  std::optional<MeasuredErrorReport> measured;
  if (!o.errors.empty()) {
    for (const auto& [name, x] :
         {std::pair{"--quantile", o.measured.quantile}, std::pair{"--confidence", o.measured.confidence}})
      if (!(x > 0.0 && x < 1.0)) throw InputError(name, "", fmt::format("expected a number in (0, 1), got {}", x));
    const nlohmann::json replay = nlohmann::json::parse(read_input_file(o.errors, "replay.json"), nullptr, false);
    if (replay.is_discarded())
      throw InputError(o.errors, "", "expected JSON (a replay.json written by relsafe replay)");
    measured =
        report_measured_errors(loaded, measured_errors_from_replay(replay, o.errors, o.measured), o.errors, o.measured);
  }
  const ParameterSet ps = measured ? with_measured_errors(loaded, measured->views, o.errors) : loaded;
  if (co.shares.empty()) co.shares = verify::scenario_pair_shares(o.params);  // a swarm scenario's `shares:`
  // Prepare the output directory before the work, so a refused target costs nothing.
  const bool to_dir = o.out_given || (!o.json_given && !o.report_given);
  std::unique_ptr<StagedOutputDir> staged;
  if (to_dir) staged = std::make_unique<StagedOutputDir>(o.out_given ? o.out : "out/certify", "--out", "certify");
  std::unique_ptr<StagedOutputDir> proofs;
  if (o.proof_given) proofs = std::make_unique<StagedOutputDir>(o.proof, "--proof", "certify");
  co.record_proofs = o.proof_given;

  ProgressBar bar("certify", !o.quiet && stderr_is_terminal());
  co.progress = [&bar](int done, int total) { bar.update(done, total); };
  const Certificate cert = certify_parameter_set(ps, o.params, co);
  bar.finish();

  nlohmann::json cert_json = to_json(cert);
  if (measured) cert_json["measured_errors"] = to_json(*measured);
  const std::string json = cert_json.dump(2) + "\n";
  const auto markdown = [&](const std::string& figure) {
    return to_markdown(cert, figure) + (measured ? to_markdown(*measured) : std::string());
  };
  if (staged) {
    const std::string figure = write_figure(cert, staged->path(), "qp_feasibility", !o.no_plots);
    write_file_atomic(staged->path() / "certificate.json", json);
    write_file_atomic(staged->path() / "report.md", markdown(figure));
    staged->commit();
  }
  if (proofs) {  // one file per proved claim (docs/certify.md, "Proofs anyone can check")
    write_proof_files(cert, [&](const std::string& name, const std::string& bytes) {
      write_file_atomic(proofs->path() / name, bytes);
    });
    proofs->commit();
  }
  if (o.json_given) write_file_atomic(o.json, json);
  if (o.report_given) {
    const fs::path report(o.report);
    fs::create_directories(fs::absolute(report).parent_path());
    const std::string figure =
        write_figure(cert, fs::absolute(report).parent_path(), report_figure_stem(report), !o.no_plots);
    write_file_atomic(report, markdown(figure));
  }
  if (!o.quiet) {
    print_summary(cert);
    if (measured)
      for (const auto& line : measured->sentences) fmt::print("{}\n", line);
    if (staged) fmt::print("report: {}\n", (staged->target() / "report.md").string());
    if (o.report_given) fmt::print("report: {}\n", o.report);
    if (o.json_given) fmt::print("certificate: {}\n", o.json);
  }
  return cert.exit_status();
}

}  // namespace

Command add_certify_command(CLI::App& app) {
  auto st = std::make_shared<CertifyCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "certify",
      "certificate of a parameter set: every claim proved, falsified or unknown (exit 0 / 1 / 3; docs/certify.md)");
  sub->add_option("params", st->params, "parameter set (YAML), e.g. examples/params/thesis-4.4.yaml")->required();
  sub->add_option(
      "--claims", st->claims,
      "comma-separated claim ids (default: all): " + fmt::format("{}", fmt::join(certificate_claim_ids(), ", ")) +
          "; only when named: " + fmt::format("{}", fmt::join(selectable_claim_ids(), ", ")));
  sub->add_option(
      "--shares", st->shares,
      "comma-separated per-pair shares w (e.g. 0.25,0.5,0.75): each claim that depends on the robot's share is "
      "decided once per distinct w, the pair's other robot having 1 - w (default: a swarm scenario's shares:, else safety.w)");
  sub->add_option("--joint-k", st->joint_k, "qp.joint.*: largest number of neighbours asked about")
      ->capture_default_str();
  sub->add_option("--joint-distance", st->joint_distance,
                  "qp.joint.*: the neighbours' smallest estimated distance d in m (default 2R)");
  sub->add_option(
         "--budget", st->budget,
         "wall-clock safety net in seconds for the whole certificate, shared equally by the claims (verdicts are set by --max-boxes unless this binds)")
      ->capture_default_str();
  sub->add_option("--max-boxes", st->max_boxes, "prover boxes per pass of each claim (the deterministic budget)")
      ->capture_default_str();
  sub->add_option("--search-budget", st->search_budget, "claim evaluations of the witness search per claim")
      ->capture_default_str();
  sub->add_option("--seed", st->seed, "seed of the witness search (recorded in the certificate)")
      ->capture_default_str()
      ->check(seed_value());
  sub->add_option("--threads", st->threads, "claims decided in parallel (0: all cores; verdicts do not depend on it)")
      ->capture_default_str()
      ->check(thread_count());
  sub->add_option("--json", st->json, "write the certificate (JSON) to this file");
  sub->add_option("--report", st->report, "write the Markdown report to this file (its figure beside it)");
  sub->add_option("--out", st->out,
                  output_dir_help("output directory: certificate.json, report.md, qp_feasibility.{csv,gp,png} (default "
                                  "out/certify when neither --json nor --report is given)"));
  sub->add_option(
      "--errors", st->errors,
      "a replay.json: certify with the errors it measured (gamma at --quantile with a --confidence bound from "
      "order statistics, E|e| and E|e|^2 upper bounds) in place of the set's, and say what follows");
  sub->add_option("--quantile", st->measured.quantile, "with --errors: the quantile of |e| taken as gamma")
      ->capture_default_str();
  sub->add_option("--confidence", st->measured.confidence, "with --errors: the confidence of every bound")
      ->capture_default_str();
  sub->add_option("--proof", st->proof,
                  output_dir_help("write the proof of every proved claim here, one <claim>.json each, for `relsafe "
                                  "check-proof` (docs/certify.md)"));
  sub->add_flag("--no-plots", st->no_plots, "do not render the figure");
  sub->add_flag("-q,--quiet", st->quiet, "no table, no progress bar");
  return {sub, [st, sub] {
            st->json_given = sub->count("--json") > 0;
            st->report_given = sub->count("--report") > 0;
            st->out_given = sub->count("--out") > 0;
            st->proof_given = sub->count("--proof") > 0;
            st->joint_distance_given = sub->count("--joint-distance") > 0;
            return run_certify(*st);
          }};
}

}  // namespace relsafe::cli

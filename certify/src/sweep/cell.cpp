// A sweep cell: its evaluation (certificate, QP-feasibility radii, Monte Carlo campaign), its record,
// the CSV row and the JSON document formatted from the records, and the cell files of the resume store.
#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "relsafe/certify/certificate.hpp"
#include "relsafe/certify/feasibility.hpp"
#include "relsafe/certify/sweep.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/verify/claims.hpp"
#include "sweep_internal.hpp"

namespace relsafe::certify {
namespace {

constexpr const char* kCellFormat = "relsafe.sweep-cell/1";
constexpr const char* kManifestFormat = "relsafe.sweep-manifest/1";
constexpr const char* kVerdicts[] = {"proved", "falsified", "unknown"};

/// Over a claim's entries (robots, shares): falsified if any is, else unknown if any is, else proved.
int severity(ProofStatus s) { return s == ProofStatus::falsified ? 2 : s == ProofStatus::unknown ? 1 : 0; }

/// A double in its shortest round-trip form; "" for JSON null.
std::string number_text(const nlohmann::json& x) {
  return x.is_null() ? std::string() : fmt::format("{}", x.get<double>() + 0.0);
}

}  // namespace

std::string evaluate_sweep_cell(const SweepSpec& spec, long long index) {
  std::optional<Scenario> scenario;
  const ParameterSet ps =
      detail::load_cell_parameters(spec, sweep_cell_overrides(spec, index), spec.monte_carlo ? &scenario : nullptr);
  nlohmann::json rec;
  rec["index"] = index;
  rec["values"] = sweep_cell_values(spec, index);
  nlohmann::json seeds = nlohmann::json::object();
  if (!spec.claims.empty()) {
    CertifyOptions co;
    co.claims = spec.claims;
    co.budget_seconds = 86400.0;  // never binds: the verdicts follow the deterministic box budget
    co.max_boxes = spec.max_boxes;
    co.falsifier_budget = spec.search_budget;
    co.seed = run_seed(spec.seed, static_cast<std::uint64_t>(index));
    co.threads = 1;
    co.fall_back_to_zero_margin = true;  // fewer boxes; a sweep records no proofs (docs/certify.md, 4.)
    seeds["certificate"] = co.seed;
    const Certificate cert = certify_parameter_set(ps, spec.base_path, co);
    nlohmann::json claims = nlohmann::json::object();
    for (const auto& id : spec.claims) {
      std::optional<ProofStatus> status;
      std::optional<double> margin;
      for (const CertificateEntry& e : cert.entries) {
        if (e.id != id) continue;
        if (!status || severity(e.status) > severity(*status)) status = e.status;
        if (e.margin) margin = margin ? std::min(*margin, *e.margin) : *e.margin;
      }
      claims[id] = {{"verdict", proof_status_name(status.value_or(ProofStatus::unknown))},
                    {"margin", margin ? nlohmann::json(*margin) : nlohmann::json(nullptr)}};
    }
    rec["claims"] = claims;
  }
  if (spec.feasibility) {
    nlohmann::json f = nlohmann::json::object();
    for (Family fam : feasibility_families()) {
      double worst = 0.0, best = 0.0;
      for (int robot : verify::distinct_robots(ps)) {  // the larger radius of the two robots (one when they are alike)
        const FeasibilityRegion r = analyze_qp_feasibility(fam, ps, robot, 720, 400, FeasibilityOutput::radii);
        worst = std::max(worst, r.infeasible_radius_worst);
        best = std::max(best, r.infeasible_radius_best);
      }
      f[std::string(family_name(fam))] = {{"infeasible_radius_worst", worst}, {"infeasible_radius_best", best}};
    }
    rec["feasibility"] = f;
  }
  if (spec.monte_carlo) {
    const SweepMonteCarlo& m = *spec.monte_carlo;
    CampaignOptions co;
    co.runs = m.runs;
    co.seed = run_seed(m.seed, static_cast<std::uint64_t>(index));
    co.threads = 1;
    seeds["monte_carlo"] = co.seed;
    const CampaignResult r = run_campaign(*scenario, co);
    const int k = r.totals.runs_with_collision;
    const ProportionInterval ci = binomial_interval(k, m.runs, m.confidence, m.interval);
    rec["monte_carlo"] = {
        {"runs", m.runs}, {"collisions", k}, {"rate", static_cast<double>(k) / m.runs}, {"lo", ci.lo}, {"hi", ci.hi}};
  }
  rec["seeds"] = seeds;
  return rec.dump();
}

std::string sweep_csv_header(const SweepSpec& spec) {
  std::string h = "index";
  for (const auto& k : sweep_keys(spec)) h += "," + k;
  for (const auto& id : spec.claims) h += fmt::format(",{0}.verdict,{0}.margin", id);
  if (spec.feasibility)
    for (Family f : feasibility_families())
      h += fmt::format(",qp.{0}.infeasible_radius_worst,qp.{0}.infeasible_radius_best", family_name(f));
  if (spec.monte_carlo) h += ",mc.runs,mc.collisions,mc.rate,mc.lo,mc.hi";
  return h;
}

std::string sweep_csv_row(const SweepSpec& spec, const std::string& record) {
  const nlohmann::json rec = nlohmann::json::parse(record);
  std::string row = fmt::format("{}", rec.at("index").get<long long>());
  for (const auto& v : rec.at("values")) {
    row += ',';
    row += number_text(v);  // (not "," + text: GCC 12's -Wrestrict misfires on that in an optimized build)
  }
  for (const auto& id : spec.claims) {
    const auto& c = rec.at("claims").at(id);
    row += fmt::format(",{},{}", c.at("verdict").get<std::string>(), number_text(c.at("margin")));
  }
  if (spec.feasibility)
    for (Family f : feasibility_families()) {
      const auto& r = rec.at("feasibility").at(std::string(family_name(f)));
      row += fmt::format(",{},{}", number_text(r.at("infeasible_radius_worst")),
                         number_text(r.at("infeasible_radius_best")));
    }
  if (spec.monte_carlo) {
    const auto& m = rec.at("monte_carlo");
    row += fmt::format(",{},{},{},{},{}", m.at("runs").get<int>(), m.at("collisions").get<int>(),
                       number_text(m.at("rate")), number_text(m.at("lo")), number_text(m.at("hi")));
  }
  return row;
}

std::string sweep_csv(const SweepSpec& spec, const std::vector<std::string>& records) {
  std::string csv = sweep_csv_header(spec) + "\n";
  for (const auto& r : records) csv += sweep_csv_row(spec, r) + "\n";
  return csv;
}

nlohmann::json sweep_json(const SweepSpec& spec, const std::vector<std::string>& records) {
  nlohmann::json j;
  j["schema"] = kSweepSchema;
  j["spec_file"] = spec.spec_file;
  j["spec"] = sweep_spec_json(spec);
  j["spec_hash"] = spec.hash;
  j["columns"] = sweep_csv_header(spec);
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& id : spec.claims)
    for (const char* v : kVerdicts) counts[id][v] = 0;
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& r : records) {
    nlohmann::json rec = nlohmann::json::parse(r);
    for (const auto& id : spec.claims) {
      auto& n = counts[id][rec.at("claims").at(id).at("verdict").get<std::string>()];
      n = n.get<long long>() + 1;
    }
    cells.push_back(std::move(rec));
  }
  j["counts"] = counts;
  j["cells"] = cells;
  return j;
}

std::string sweep_manifest_text(const SweepSpec& spec) {
  nlohmann::json j;
  j["format"] = kManifestFormat;
  j["spec_hash"] = spec.hash;
  j["spec"] = sweep_spec_json(spec);
  return j.dump(2) + "\n";
}

std::optional<std::string> sweep_manifest_hash(const std::string& manifest_text) {
  const nlohmann::json j = nlohmann::json::parse(manifest_text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != kManifestFormat || !j.contains("spec_hash") ||
      !j["spec_hash"].is_string())
    return std::nullopt;
  return j["spec_hash"].get<std::string>();
}

std::string sweep_cell_file_name(long long index) { return fmt::format("{:08}.cell", index); }

std::string encode_sweep_cell(const SweepSpec& spec, long long index, const std::string& record) {
  return fmt::format("{} {} {} {}\n{}\n", kCellFormat, spec.hash, index, fnv1a64_hex(record), record);
}

std::optional<std::string> decode_sweep_cell(const SweepSpec& spec, long long index, const std::string& text) {
  const auto nl = text.find('\n');
  if (nl == std::string::npos || text.empty() || text.back() != '\n') return std::nullopt;
  const std::string record = text.substr(nl + 1, text.size() - nl - 2);
  if (record.find('\n') != std::string::npos) return std::nullopt;
  if (text.substr(0, nl) != fmt::format("{} {} {} {}", kCellFormat, spec.hash, index, fnv1a64_hex(record)))
    return std::nullopt;
  return record;
}

}  // namespace relsafe::certify

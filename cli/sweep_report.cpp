#include "sweep_report.hpp"

#include <fmt/format.h>

#include "output_dir.hpp"

namespace relsafe::cli {

using namespace relsafe::certify;

void write_sweep_outputs(const std::filesystem::path& dir, const SweepSpec& spec, const std::vector<std::string>& records,
                         bool plots) {
  (void)plots;
  write_file_atomic(dir / "sweep.csv", sweep_csv(spec, records));
  write_file_atomic(dir / "sweep.json", sweep_json(spec, records).dump(2) + "\n");
}

void print_sweep_summary(const std::filesystem::path& dir, const SweepSpec& spec, const std::vector<std::string>& records) {
  const nlohmann::json j = sweep_json(spec, records);
  for (const auto& id : spec.claims) {
    const auto& c = j["counts"][id];
    fmt::print("{:<22} {:>6} proved {:>6} falsified {:>6} unknown\n", id, c["proved"].get<long long>(),
               c["falsified"].get<long long>(), c["unknown"].get<long long>());
  }
  fmt::print("sweep: {}\n", (dir / "sweep.csv").string());
}

}  // namespace relsafe::cli

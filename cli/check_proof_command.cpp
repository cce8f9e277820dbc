// `relsafe check-proof DIR`: re-validates the proof files `relsafe certify --proof DIR` wrote, with the
// independent exact checker relsafe::proofcheck (docs/certify.md, "Proofs anyone can check"). Parses, calls
// the checker, prints; no math here.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "relsafe/proofcheck/proof_check.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/input_text.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

/// Largest proof file read (1 GiB): a proof holds every leaf box of its branch and bound, and the bundled sets'
/// largest, thm6.everywhere's on thesis-4.4, is 120 MiB (docs/security.md, "Inputs and limits").
constexpr std::size_t kMaxProofFileBytes = std::size_t{1} << 30;

/// 0 every proof valid; 1 some proof rejected; 3 none rejected, some not checkable (the method is not exportable).
int run_check_proof(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir, "", "expected a directory of proof files (relsafe certify --proof DIR)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir, "", "expected proof files <claim>.json (relsafe certify --proof DIR)");
  // Every file is read and validated as JSON (without building it) before any is checked: bad input stops the
  // run before a verdict. Then each is parsed and checked in turn, so that only one proof is held in memory.
  for (const fs::path& f : files)
    if (!nlohmann::json::accept(read_input_file(f.string(), "proof file", kMaxProofFileBytes)))
      throw InputError(f.string(), "", "expected JSON (a proof file written by relsafe certify --proof)");
  // A `.sampled` file's sibling lemmas are read from the same directory; each file is checked once.
  proofcheck::ProofDirectory directory(
      [&dir](const std::string& name) -> std::optional<std::string> {
        const fs::path path = fs::path(dir) / name;
        std::error_code missing;
        if (!fs::exists(path, missing)) return std::nullopt;
        return read_input_file(path.string(), "proof file", kMaxProofFileBytes);
      },
      (fs::path(dir) / "").string());
  int valid = 0, rejected = 0, not_checkable = 0;
  for (const fs::path& file : files) {
    const auto t0 = std::chrono::steady_clock::now();
    const proofcheck::ProofCheck c = directory.file(file.filename().string()).check;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string name = file.filename().string();
    switch (c.verdict) {
      case proofcheck::ProofVerdict::valid:
        ++valid;
        fmt::print("{}: {}: valid ({} method{}{}{}, {:.2f} s)\n", name, c.claim, c.method,
                   c.symmetry.empty() ? "" : " " + c.symmetry, c.boxes > 0 ? fmt::format(", {} boxes", c.boxes) : "",
                   c.margin ? ", margin >= " + *c.margin : std::string(), seconds);
        break;
      case proofcheck::ProofVerdict::not_checkable:
        ++not_checkable;
        fmt::print("{}: {}: not checkable: {}\n", name, c.claim, c.method);
        break;
      case proofcheck::ProofVerdict::rejected:
        ++rejected;
        fmt::print("{}: {}: REJECTED{}: {}\n", name, c.claim, c.box ? fmt::format(" at box {}", *c.box) : std::string(),
                   c.reason);
        break;
    }
  }
  fmt::print("{} valid, {} rejected, {} not checkable\n", valid, rejected, not_checkable);
  if (rejected > 0) return 1;
  return not_checkable > 0 ? 3 : 0;
}

}  // namespace

Command add_check_proof_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "check-proof",
      "re-validate the proofs of `relsafe certify --proof DIR` in exact rational arithmetic (exit 0 all valid, 1 a proof "
      "rejected, 2 bad input, 3 some not checkable; docs/certify.md)");
  sub->add_option("dir", *dir, "directory of proof files")->required();
  return {sub, [dir] { return run_check_proof(*dir); }};
}

}  // namespace relsafe::cli

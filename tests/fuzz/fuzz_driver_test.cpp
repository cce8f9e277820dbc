// The fuzz targets (fuzz_targets.hpp) without libFuzzer: each replays its corpus (tests/fuzz/corpus/<target>/)
// and then mutates it for a bounded time with a seeded byte mutator (bit flips, byte edits, cut and
// duplicate ranges, splices, and tokens from a dictionary of YAML syntax, keys, options and hostile
// numbers and bytes). In label `unit`, so CI runs it under ASan + UBSan. An exception other than the
// documented refusals fails the test and writes the input to a file, which becomes a corpus entry once fixed.
//   RELSAFE_FUZZ_SECONDS  mutation time per target (default: the CMake cache variable of the same name)
//   RELSAFE_FUZZ_SEED     seed of the mutator (default 20261214; the same seed mutates the same way)
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "fuzz_targets.hpp"
#include "relsafe/sim/parameter_schema.hpp"
#include "relsafe/testing/source_dir.hpp"

namespace {
namespace fs = std::filesystem;
using Target = int (*)(const std::uint8_t*, std::size_t);

std::vector<std::string> corpus_of(const std::string& target) {
  std::string dir = relsafe::testing::source_dir();
  dir.append("/tests/fuzz/corpus/").append(target);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<std::string> out;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return out;
}

double env_number(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtod(v, nullptr) : fallback;
}

std::vector<std::string> dictionary(bool command_line) {
  std::vector<std::string> d = {
      "\n", ": ", "- ", "[", "]", "{", "}", ", ", "---\n", "...\n", "&a ", "*a", "? ", "!!str ", "!!map ", "\"", "'",
      "#", "~", "null", "|\n", ">\n", "  ", "\t", "0", "-1", "1", "2", "0.5", "1e308", "-1e308", "1e-300", "4.9e-324",
      "nan", ".nan", ".inf", "-.inf", "18446744073709551616", "9007199254740993", "0x10", "1_000", "+1", "true", "\xff",
      "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", std::string(1, '\0'), "\xc3\xa9",
      // scenario keys
      "params", "set", "robots", "start", "goal", "controller", "estimator", "kind", "Ts", "Q", "V", "P0", "beta",
      "init", "twin", "noise", "velocity", "filter", "family", "simulation", "duration", "runs", "seed", "variants",
      "name", "description", "tags1", "tags2", "layouts", "offset", "error", "prop2", "thm6", "none", "uniform",
      "gaussian", "half_width", "sigma"};
  for (const relsafe::ParameterKey& k : relsafe::parameter_schema()) {
    d.emplace_back(k.key);
    for (std::size_t start = 0; start <= k.key.size();) {
      const std::size_t dot = std::min(k.key.find('.', start), k.key.size());
      d.emplace_back(k.key.substr(start, dot - start));
      start = dot + 1;
    }
  }
  if (command_line)
    for (const char* o : {"simulate",
                          "replay",
                          "consistency",
                          "observability",
                          "falsify",
                          "counterexample",
                          "certify",
                          "--seed",
                          "--threads",
                          "--runs",
                          "--set",
                          "--filter",
                          "--variant",
                          "--out",
                          "--budget",
                          "--covariance",
                          "--twin-motion",
                          "--grid",
                          "--calibrate",
                          "--calibration-runs",
                          "--calibration-seed",
                          "--gramian-poor",
                          "--gramian-window",
                          "--duration",
                          "--robot",
                          "--claim",
                          "--claims",
                          "--max-boxes",
                          "--search-budget",
                          "--rank-tol",
                          "--reach",
                          "--margin",
                          "--min-separation",
                          "--starts",
                          "--help",
                          "--version",
                          "-q",
                          "--",
                          "=",
                          ","})
      d.emplace_back(o);
  return d;
}

/// One to four random edits of `x` (the mutator's only state is `rng`).
void mutate(std::string& x, std::mt19937_64& rng, const std::vector<std::string>& dict,
            const std::vector<std::string>& corpus) {
  auto below = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  const std::size_t edits = 1 + below(4);
  for (std::size_t e = 0; e < edits; ++e) {
    const std::size_t at = below(x.size() + 1);
    switch (below(8)) {
      case 0:
        if (!x.empty()) x[std::min(at, x.size() - 1)] ^= static_cast<char>(1u << below(8));
        break;
      case 1:
        if (!x.empty()) x[std::min(at, x.size() - 1)] = static_cast<char>(below(256));
        break;
      case 2: x.insert(at, 1, static_cast<char>(below(256))); break;
      case 3: x.erase(at, 1 + below(16)); break;
      case 4: {  // duplicate a range
        const std::size_t from = below(x.size() + 1);
        x.insert(at, x.substr(from, 1 + below(32)));
        break;
      }
      case 5:
      case 6: x.insert(at, dict[below(dict.size())]); break;
      case 7: {  // splice with another corpus entry
        const std::string& other = corpus[below(corpus.size())];
        x = x.substr(0, at) + other.substr(below(other.size() + 1));
        break;
      }
    }
  }
  if (x.size() > (1u << 16)) x.resize(1u << 16);
}

std::string preview(const std::string& x) {
  std::string out;
  for (const char c : x.substr(0, 400)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7F) || c == '\n' ? std::string(1, c) : "\\x" + std::to_string(u);
  }
  return out;
}

/// Runs `fn` on `x`; on an escaping exception writes the input beside the other temporary files and fails.
bool survives(Target fn, const std::string& target, const std::string& x, const std::string& what) {
  try {
    fn(reinterpret_cast<const std::uint8_t*>(x.data()), x.size());
    return true;
  } catch (const std::exception& e) {
    const fs::path crash = fs::temp_directory_path() / ("relsafe_fuzz_" + target + "_finding.bin");
    std::ofstream(crash, std::ios::binary) << x;
    ADD_FAILURE() << target << ": " << what << ": exception escaped: " << e.what() << "\ninput (written to "
                  << crash.string() << "):\n"
                  << preview(x);
    return false;
  } catch (...) {
    ADD_FAILURE() << target << ": " << what << ": a non-standard exception escaped; input:\n" << preview(x);
    return false;
  }
}

void fuzz(const std::string& target, Target fn) {
  const std::vector<std::string> corpus = corpus_of(target);
  ASSERT_FALSE(corpus.empty()) << "no corpus for " << target;
  for (std::size_t i = 0; i < corpus.size(); ++i)
    if (!survives(fn, target, corpus[i], "corpus entry " + std::to_string(i))) return;
  const double seconds = env_number("RELSAFE_FUZZ_SECONDS", RELSAFE_FUZZ_DEFAULT_SECONDS);
  std::mt19937_64 rng(static_cast<std::uint64_t>(env_number("RELSAFE_FUZZ_SEED", 20261214)));
  const std::vector<std::string> dict = dictionary(target == "cli");
  const auto t0 = std::chrono::steady_clock::now();
  long iterations = 0;
  std::string x;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (iterations % 8 == 0) x = corpus[static_cast<std::size_t>(rng() % corpus.size())];  // else stack edits
    mutate(x, rng, dict, corpus);
    if (!survives(fn, target, x, "mutation " + std::to_string(iterations))) return;
    ++iterations;
  }
  std::printf("%s: %zu corpus entries, %ld mutated inputs in %.0f s\n", target.c_str(), corpus.size(), iterations,
              seconds);
}

TEST(Fuzz, ParameterSetParser) { fuzz("parameter_set", relsafe::fuzz::parameter_set); }
TEST(Fuzz, ScenarioLoader) { fuzz("scenario", relsafe::fuzz::scenario); }
#ifdef RELSAFE_FUZZ_VERIFY
TEST(Fuzz, LayoutParser) { fuzz("layout", relsafe::fuzz::layout); }
#endif
#ifdef RELSAFE_FUZZ_CLI
TEST(Fuzz, CommandLine) { fuzz("cli", relsafe::fuzz::cli); }
#endif

}  // namespace

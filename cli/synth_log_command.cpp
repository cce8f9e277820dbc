// `relsafe synth-log`: a synthetic UWB log with the properties of a real two-robot recording
// (relsafe/sim/synthetic_log.hpp), for trying replay and certify --errors without third-party data
// (docs/bring-your-own-data.md).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/synthetic_log.hpp"
#include "streamed_file.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

struct SynthLogCliOptions {
  std::string spec, out;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

int run_synth_log(const SynthLogCliOptions& o) {
  SyntheticLogSpec spec = load_synthetic_log_spec(o.spec);
  if (o.seed) spec.seed = *o.seed;
  const ParameterSet ps = load_parameter_set(spec.params_file);
  check_output_file("--out", o.out);
  // The `# params:` line is relative to the log's directory.
  const fs::path out_dir = fs::absolute(fs::path(o.out)).parent_path();
  const std::string params_ref = fs::proximate(fs::absolute(spec.params_file), out_dir).generic_string();
  StreamedFile file(o.out);
  const SyntheticLogSummary sum =
      write_synthetic_log(spec, ps, params_ref, [&](const std::string& text) { file.write(text); });
  file.close();
  if (!o.quiet)
    fmt::print(
        "wrote {}: {} rows over {:.0f} s (seed {}), {} ranges per row; closest approach {:.3f} m at t = {:.1f} s; "
        "turn rates up to {:.0f} deg/s\n",
        o.out, sum.rows, spec.duration, spec.seed, ps.layout_for(0).num_ranges(), sum.closest_distance, sum.closest_t,
        sum.max_turn_rate * 180.0 / M_PI);
  return 0;
}

}  // namespace

Command add_synth_log_command(CLI::App& app) {
  auto o = std::make_shared<SynthLogCliOptions>();
  auto seed = std::make_shared<std::uint64_t>();
  CLI::App* sub = app.add_subcommand("synth-log",
                                     "write a synthetic UWB log (two robots, N antennas, biased and "
                                     "correlated window-averaged ranges, mocap truth, odometry)");
  sub->add_option("spec", o->spec, "spec file (YAML, docs/bring-your-own-data.md)")->required();
  sub->add_option("--out", o->out, "the log file to write (CSV)")->required();
  sub->add_option("--seed", *seed, "seed of every random draw (default: the spec's, else 1)")->check(seed_value());
  sub->add_flag("-q,--quiet", o->quiet, "no summary on the terminal");
  return {sub, [=] {
            if (sub->count("--seed")) o->seed = *seed;
            return run_synth_log(*o);
          }};
}

}  // namespace relsafe::cli

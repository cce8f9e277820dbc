// relsafe: the command-line tool. Parses arguments and dispatches to the library; holds no math.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/input_error.hpp"
#include "relsafe/version.hpp"
#include "simulate_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"relsafe — safety filters and their verification for robots under relative state estimation"};
  app.set_version_flag("--version", std::string(relsafe::kVersion));
  app.require_subcommand(1);

  relsafe::cli::SimulateOptions sim;
  int runs = 0;
  std::uint64_t seed = 0;
  bool no_plots = false;
  CLI::App* simulate = app.add_subcommand("simulate", "closed-loop two-robot simulation / Monte Carlo of a scenario");
  simulate->add_option("scenario", sim.scenario, "scenario file (YAML), e.g. examples/scenarios/s442_cor1_vs_prop2.yaml")
      ->required();
  simulate->add_option("--filter", sim.filter,
                       "run only this filter family: " + relsafe::family_list());
  simulate->add_option("--variant", sim.variant, "run only this variant of the scenario");
  simulate->add_option("--runs", runs, "number of Monte Carlo runs (default: the scenario's)");
  simulate->add_option("--seed", seed, "campaign seed (default: the scenario's); run k uses run_seed(seed, k)");
  simulate->add_option("--out", sim.out, "output directory (replaced atomically)")->capture_default_str();
  simulate->add_option("--threads", sim.threads, "worker threads (0: all cores; results do not depend on it)")
      ->capture_default_str();
  simulate->add_option("--set", sim.overrides, "override a scenario key, e.g. --set params.safety.gamma=[0.4,0.4]");
  simulate->add_flag("--no-plots", no_plots, "do not render figures");
  simulate->add_flag("-q,--quiet", sim.quiet, "no table, no progress bar");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (simulate->parsed()) {
      if (simulate->count("--runs")) sim.runs = runs;
      if (simulate->count("--seed")) sim.seed = seed;
      sim.plots = !no_plots;
      return relsafe::cli::run_simulate(sim);
    }
  } catch (const relsafe::InputError& e) {
    fmt::print(stderr, "relsafe: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "relsafe: failed: {}\n", e.what());
    return 1;
  }
  return 0;
}

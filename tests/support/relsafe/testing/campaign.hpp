#pragma once
// A campaign for tests: run_campaign with every run's result collected in run order (a campaign itself
// keeps nothing per run).
#include <cstdint>
#include <vector>

#include "relsafe/sim/simulator.hpp"

namespace relsafe::testing {

struct CollectedCampaign {
  CampaignSummary totals;
  std::vector<double> anees;
  std::vector<RunResult> runs;  ///< in run order, without steps
};

inline CollectedCampaign collect_campaign(const Scenario& sc, CampaignOptions o) {
  CollectedCampaign c;
  o.on_run = [&c](int k, const RunResult& r) {
    EXPECT_EQ(k, static_cast<int>(c.runs.size())) << "runs must arrive in run order";
    c.runs.push_back(r);
  };
  CampaignResult r = run_campaign(sc, o);
  c.totals = r.totals;
  c.anees = std::move(r.anees);
  return c;
}

inline CollectedCampaign collect_campaign(const Scenario& sc, int runs, std::uint64_t seed, int threads = 2) {
  CampaignOptions o;
  o.runs = runs;
  o.seed = seed;
  o.threads = threads;
  return collect_campaign(sc, o);
}

}  // namespace relsafe::testing

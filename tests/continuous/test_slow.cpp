// Statistical checks of the full continuous experiment (defaults, 50 episodes); slow.
#include <doctest/doctest.h>

#include <vector>

#include "subgoal/metrics.hpp"
#include "subgoal/study/continuous_experiment.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

TEST_SUITE("slow") {
  TEST_CASE("model changes concentrate near the doorway relative to area") {
    // The measurement of docs/continuous.md on 4 fresh seeds (100-103, none used for tuning).
    ContinuousExperimentConfig c;
    c.runs = 4;
    c.seed = 100;
    const ContinuousReport rep = run_continuous_experiment(c);
    const CheckpointSummary& last = rep.checkpoints.back();
    REQUIRE(last.episode == 50);
    REQUIRE(rep.runs.size() == 4);
    INFO("mass share within 0.1: " << last.mass_share[0].mean << ", area share " << rep.area_share[0]
                                   << ", visit share " << last.visit_share[0].mean);
    // The paper's Figure 10 claim, against a uniform scatter: at least twice the area share.
    // Visits alone meet this bar (visit share 0.470 = 3.1 x the area share 0.152), so it does not
    // tell a detector from one whose events are just the agent's visits; the check below does.
    CHECK(last.mass_share[0].mean > 2.0 * rep.area_share[0]);
    // Against the visits: per run, the model-change share within R minus the visit share within R
    // (the same run's evaluated states, so the comparison is paired); its Student-t 95% interval
    // over the 4 runs must lie above 0 at every radius. Measured (episode 50, seeds 100-103):
    //   R 0.1: mass 0.497, visits 0.470 (mass / visits 1.06), excess 0.027 [0.001, 0.053]
    //   R 0.2: mass 0.776, visits 0.737 (1.05), excess 0.040 [0.007, 0.072]
    //   R 0.3: mass 0.945, visits 0.915 (1.03), excess 0.029 [0.014, 0.045]
    // The margin over the visits is small (docs/continuous.md: mass / visits 1.04-1.12 over 20
    // runs), but beyond the run-to-run spread at every radius.
    for (std::size_t k = 0; k < c.radii.size(); ++k) {
      std::vector<double> excess;
      for (const ContinuousRunResult& run : rep.runs) {
        const Concentration& x = run.checkpoints.back().concentration[k];
        excess.push_back(x.mass_share - x.visit_share);
      }
      const Interval d = mean_interval(excess);
      CAPTURE(c.radii[k]);
      MESSAGE("R " << c.radii[k] << ": mass share " << last.mass_share[k].mean << ", visit share "
                   << last.visit_share[k].mean << ", area share " << rep.area_share[k] << "; excess over visits "
                   << d.mean << " [" << d.lo << ", " << d.hi << "]");
      CHECK(d.n == 4);
      CHECK(d.lo > 0.0);
    }
    // Not asserted: that every run learns. On these seeds 3 of 4 runs do not reach the goal in
    // episodes 41-50 (docs/continuous.md, "Learning reliability"); the fixed-seed behavioural test
    // in test_dqn.cpp shows that the agent can learn the task.
  }
}

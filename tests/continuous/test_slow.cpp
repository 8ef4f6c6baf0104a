// Statistical checks of the full continuous experiment (defaults, 50 episodes); slow.
#include <doctest/doctest.h>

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
    INFO("mass share within 0.1: " << last.mass_share[0].mean << ", area share " << rep.area_share[0]
                                   << ", visit share " << last.visit_share[0].mean);
    // The paper's Figure 10 claim, against a uniform scatter: at least twice the area share.
    CHECK(last.mass_share[0].mean > 2.0 * rep.area_share[0]);
    // Not asserted: that every run learns. On these seeds 3 of 4 runs do not reach the goal in
    // episodes 41-50 (docs/continuous.md, "Learning reliability"); the fixed-seed behavioural test
    // in test_dqn.cpp shows that the agent can learn the task.
  }
}

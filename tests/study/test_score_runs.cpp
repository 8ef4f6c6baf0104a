// Scoring of sweep runs (score_runs, the rows of run_sweep and of `subgoal compare`): hand-built
// run histories on a corridor against hand-computed metrics. Index 0 of the per-tolerance arrays
// is tolerance 0 (the `_r0` results), index 1 tolerance 1 (`_r1`); the runs are built so that the
// two differ, so a swap of the tolerances fails. Latency is the 1-based episode from which a
// detection within tolerance 1 persists.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "subgoal/grid_world.hpp"
#include "subgoal/study/sweep.hpp"

using namespace subgoal;

namespace {

// 7 free cells in row 1, columns 1..7: the start at (1,1), the doorway at (1,4), the goal at (1,7).
constexpr std::string_view corridor = "#########\n#S..D..G#\n#########\n";

// A run of one source whose subgoals after episode e are the cells `per_episode[e]`.
RunResult run_of(const GridMap& map, const std::vector<std::vector<Cell>>& per_episode) {
  RunResult run;
  run.history.resize(1);
  for (const auto& cells : per_episode) {
    SourceEpisode episode;
    for (Cell c : cells) episode.subgoals.push_back(*map.state_at(c));
    run.history[0].push_back(episode);
  }
  return run;
}

}  // namespace

TEST_CASE("score_runs: hand-built runs give hand-computed metrics at tolerance 0 and 1") {
  const GridMap map = GridMap::parse(corridor, "corridor");
  const GroundTruth truth = GroundTruth::from(GridWorld(map, GridWorldConfig{}));
  REQUIRE(truth.doorways.size() == 1);
  REQUIRE(truth.doorways[0] == std::vector<Cell>{{1, 4}});
  REQUIRE(truth.on_shortest_path[0]);
  const TruthIndex index(truth);
  const Cell door{1, 4}, beside{1, 3}, far{1, 6}, start{1, 1}, goal{1, 7};
  // Three runs, three episodes each; scored at checkpoint 3 (the last episode).
  // A: nothing, then the cell beside the doorway, then that cell and one 2 cells away.
  //    At episode 3: tolerance 0: P 0, R 0, F1 0; tolerance 1: P 1/2, R 1, F1 2/3. A detection
  //    within 1 cell first appears at episode 2 and persists: latency 2. Both pairs change: 1.
  // B: the doorway cell, the same, then the doorway and the goal (never correct).
  //    Tolerance 0 and 1: P 1/2, R 1, F1 2/3. Latency 1 (from the first episode). Change 1/2.
  // C: the doorway twice, then only the start cell (3 cells away): nothing correct at the
  //    checkpoint, so no latency (left out of the mean) and no hit. Change 1/2.
  const RunResult a = run_of(map, {{}, {beside}, {beside, far}});
  const RunResult b = run_of(map, {{door}, {door}, {door, goal}});
  const RunResult c = run_of(map, {{door}, {door}, {start}});
  const RunResult* runs[] = {&a, &b, &c};
  const MetricRow row = score_runs(map, index, runs, 0, 3);
  CHECK(row.source_index == 0);
  CHECK(row.checkpoint == 3);

  // Means over the three runs: tolerance 0 (`_r0`) ...
  CHECK(row.precision[0].mean == doctest::Approx((0.0 + 0.5 + 0.0) / 3.0));
  CHECK(row.recall[0].mean == doctest::Approx((0.0 + 1.0 + 0.0) / 3.0));
  CHECK(row.f1[0].mean == doctest::Approx((0.0 + 2.0 / 3.0 + 0.0) / 3.0));
  CHECK(row.path_recall[0].mean == doctest::Approx(1.0 / 3.0));
  // ... and tolerance 1 (`_r1`).
  CHECK(row.precision[1].mean == doctest::Approx((0.5 + 0.5 + 0.0) / 3.0));
  CHECK(row.recall[1].mean == doctest::Approx((1.0 + 1.0 + 0.0) / 3.0));
  CHECK(row.f1[1].mean == doctest::Approx((2.0 / 3.0 + 2.0 / 3.0 + 0.0) / 3.0));
  CHECK(row.path_recall[1].mean == doctest::Approx(2.0 / 3.0));
  for (int tol = 0; tol < 2; ++tol) {
    CAPTURE(tol);
    CHECK(row.precision[tol].n == 3);
    CHECK(row.f1[tol].n == 3);
  }
  // The Student-t interval of precision at tolerance 0: values {0, 1/2, 0}, mean 1/6, sd
  // sqrt(1/12), so sd / sqrt(3) = 1/6 and the interval is 1/6 +- t(0.975; 2) / 6, t = 4.302653,
  // clipped to [0, 1] below.
  CHECK(row.precision[0].lo == 0.0);
  CHECK(row.precision[0].hi == doctest::Approx((1.0 + 4.302653) / 6.0).epsilon(1e-6));

  CHECK(row.detected.mean == doctest::Approx((2.0 + 2.0 + 1.0) / 3.0));
  // Latency: 1-based episodes 2 (A) and 1 (B); C has none. The interval (1.5 +- 12.706 * 0.5)
  // is clipped to [1, checkpoint].
  CHECK(row.latency.mean == doctest::Approx(1.5));
  CHECK(row.latency.n == 2);
  CHECK(row.latency.lo == 1.0);
  CHECK(row.latency.hi == 3.0);
  CHECK(row.latency_defined == doctest::Approx(2.0 / 3.0));
  CHECK(row.change_rate.mean == doctest::Approx((1.0 + 0.5 + 0.5) / 3.0));
  // A doorway hit (tolerance 1) in A and B, not C: 2 of 3, with its Wilson 95% interval.
  CHECK(row.hit.mean == doctest::Approx(2.0 / 3.0));
  CHECK(row.hit.n == 3);
  CHECK(row.hit.lo == doctest::Approx(0.2076596008));
  CHECK(row.hit.hi == doctest::Approx(0.9385080553));

  // At an earlier checkpoint only the episodes up to it count: after episode 1, A has nothing
  // (no hit, no latency), B and C the doorway cell (latency 1, P = R = 1 at both tolerances).
  const MetricRow first = score_runs(map, index, runs, 0, 1);
  CHECK(first.checkpoint == 1);
  CHECK(first.precision[0].mean == doctest::Approx(2.0 / 3.0));
  CHECK(first.recall[1].mean == doctest::Approx(2.0 / 3.0));
  CHECK(first.latency.mean == doctest::Approx(1.0));
  CHECK(first.latency_defined == doctest::Approx(2.0 / 3.0));
  CHECK(first.hit.mean == doctest::Approx(2.0 / 3.0));
  CHECK(first.change_rate.mean == 0.0);
  CHECK(first.detected.mean == doctest::Approx(2.0 / 3.0));
}

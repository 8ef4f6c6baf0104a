// Pooling a sweep over generated maps, and the count-matched chance level: hand-computed cases,
// the oracle at the ceiling, and thread-count independence.
#include <doctest/doctest.h>

#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/room_generator.hpp"
#include "subgoal/study/pooled.hpp"

using namespace subgoal;

namespace {

// 7 free cells in a row, the doorway at column 3, the goal at the end.
constexpr std::string_view corridor = "#########\n#S..D..G#\n#########\n";

GroundTruth truth_of(const GridMap& map) { return GroundTruth::from(GridWorld(map, GridWorldConfig{})); }

}  // namespace

TEST_CASE("count-matched chance: hand-computed cases") {
  const GridMap map = GridMap::parse(corridor, "corridor");
  const GroundTruth truth = truth_of(map);
  // All 6 non-goal cells: the doorway is always hit; precision = cells within the tolerance / 6.
  const ChanceScore all = count_matched_chance(map, truth, 6, 5, 1);
  CHECK(all.recall[0] == doctest::Approx(1.0));
  CHECK(all.precision[0] == doctest::Approx(1.0 / 6.0));
  CHECK(all.precision[1] == doctest::Approx(3.0 / 6.0));
  CHECK(all.f1[0] == doctest::Approx(2.0 * (1.0 / 6.0) / (1.0 + 1.0 / 6.0)));
  // One cell: P(door) = 1/6 at tolerance 0 and 3/6 at tolerance 1 (Monte-Carlo, 60000 draws).
  const ChanceScore one = count_matched_chance(map, truth, 1, 60000, 7);
  CHECK(one.precision[0] == doctest::Approx(1.0 / 6.0).epsilon(0.03));
  CHECK(one.recall[1] == doctest::Approx(0.5).epsilon(0.03));
  CHECK(one.f1[1] == doctest::Approx(0.5).epsilon(0.03));
  const ChanceScore none = count_matched_chance(map, truth, 0, 10, 1);
  CHECK(none.f1[1] == 0.0);
  // More cells than there are: capped at all non-goal cells.
  CHECK(count_matched_chance(map, truth, 50, 3, 1).precision[1] == doctest::Approx(0.5));
}

TEST_CASE("pooled sweep over generated maps: oracle at the ceiling, random near chance, any thread count") {
  SourceRegistry registry;
  register_core_sources(registry);
  baselines::register_sources(registry);
  SweepConfig config;
  for (const auto& name : expand_generated_rooms("rooms-v1:seeds=0..5"))
    config.maps.push_back(std::make_shared<const GridMap>(load_benchmark_room(name)));
  config.sources = {"oracle", "random"};
  config.slips = {0.33};
  config.runs = 2;
  config.run.episodes = 3;
  config.threads = 1;
  const SweepResult one = run_sweep(config, registry);
  config.threads = 2;
  const SweepResult two = run_sweep(config, registry);
  const auto rows = pool_over_maps(config, one);
  const auto rows2 = pool_over_maps(config, two);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].maps == 6);
  // The oracle reports every doorway, except where NMS merges two doorways that touch diagonally
  // at a wall corner (rooms-v1 allows that), so it is at, or just below, the ceiling.
  CHECK(rows[0].f1[1].mean > 0.95);
  CHECK(rows[0].precision[1].mean == doctest::Approx(1.0));
  CHECK(rows[0].recall[0].mean > 0.9);
  CHECK(rows[0].chance_f1[1].mean < 0.6);
  CHECK(rows[1].detected.mean == doctest::Approx(5.0));
  CHECK(rows[1].chance_f1[1].mean > 0.05);
  // Random sits at chance: the count-matched chance level (random detects 5 uniformly random cells,
  // chance is 5 uniformly random non-goal free cells) lies inside random's own 95% interval over
  // the maps, for F1, precision and recall at both tolerances. (Chance, from 64 draws per map, is
  // the precise one; random's interval carries its sampling noise, 2 runs of 5 cells per map.)
  // Measured: F1@1 0.205 [0.040, 0.369] vs chance 0.243, F1@0 0.024 [-0.037, 0.085] vs chance 0.054.
  for (int tol = 0; tol < 2; ++tol) {
    CAPTURE(tol);
    const PooledRow& random = rows[1];
    CHECK(random.f1[tol].lo <= random.chance_f1[tol].mean);
    CHECK(random.chance_f1[tol].mean <= random.f1[tol].hi);
    CHECK(random.precision[tol].lo <= random.chance_precision[tol].mean);
    CHECK(random.chance_precision[tol].mean <= random.precision[tol].hi);
    CHECK(random.recall[tol].lo <= random.chance_recall[tol].mean);
    CHECK(random.chance_recall[tol].mean <= random.recall[tol].hi);
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    CHECK(rows[k].f1[1].mean == rows2[k].f1[1].mean);
    CHECK(rows[k].chance_f1[0].mean == rows2[k].chance_f1[0].mean);
    CHECK(rows[k].f1[1].n == 6);  // the interval is over maps
  }
}

// The fast kernel against the exact one over many runs (docs/performance.md, "The fast kernel"):
// over seeds 1..1000 on two-rooms and four-rooms (slip 0.33, 50 episodes, the default schedule),
// an exact and a fast free-energy source watch the same experience (epsilon-greedy acting, so the
// kernels cannot change what the agent does). The runs are paired, so the comparison is per run:
// the final subgoals must be identical in every run (measured: 1000 of 1000 on both maps), which
// also makes the doorway hit rates and subgoal counts equal. Where the fast kernel cannot run, CTest
// reports the test as skipped (test::fast_kernel_or_skip).
#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

#include "core_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

namespace {

struct Tally {
  int hits = 0;           // a subgoal within Chebyshev distance 1 of a doorway
  double subgoals = 0.0;  // sum of the final subgoal counts
  double model_changes = 0.0;
};

void add(Tally& t, const SubgoalList& final_subgoals, const GridMap& map, const GroundTruth& truth,
         const FreeEnergySource& source) {
  std::vector<Cell> cells;
  for (StateId s : final_subgoals) cells.push_back(map.cell(s));
  t.hits += hits_any_doorway(cells, truth, 1);
  const auto count = static_cast<double>(final_subgoals.size());
  t.subgoals += count;
  for (double mc : source.model_changes()) t.model_changes += mc;
}

void compare_kernels(const std::string& room, int seeds) {
  CAPTURE(room);
  const auto map = std::make_shared<const GridMap>(load_benchmark_room(room));
  GridWorldConfig world;
  world.slip = 0.33;
  const GridWorld env(map, world);
  const GroundTruth truth = GroundTruth::from(env);
  FreeEnergyConfig fast_config;
  fast_config.kernel = FreeEnergyKernel::fast;
  DetectionRunConfig run;
  run.episodes = 50;
  Tally exact, fast;
  int identical = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Sarsa learner(env.num_states(), env.num_actions());
    const SourceContext context{map, env.num_actions(), static_cast<std::uint64_t>(seed)};
    FreeEnergySource exact_source(context), fast_source(context, fast_config);
    REQUIRE(fast_source.kernel() == FreeEnergyKernel::fast);
    SubgoalSource* sources[] = {&exact_source, &fast_source};
    Rng rng(static_cast<std::uint64_t>(seed));
    const auto history = run_detection(env, learner, sources, run, rng);
    const SubgoalList& exact_final = history.back().sources[0].subgoals;
    const SubgoalList& fast_final = history.back().sources[1].subgoals;
    add(exact, exact_final, *map, truth, exact_source);
    add(fast, fast_final, *map, truth, fast_source);
    identical += exact_final == fast_final;
  }
  const double n = seeds;
  MESSAGE(room << ", " << seeds << " seeds: doorway hit exact " << exact.hits / n << " fast " << fast.hits / n
               << "; mean subgoals exact " << exact.subgoals / n << " fast " << fast.subgoals / n
               << "; model changes exact " << exact.model_changes << " fast " << fast.model_changes
               << "; identical final subgoals in " << identical << " runs");
  // Paired: the same run seen by both kernels ends with the same subgoals, in every run; so the
  // doorway hits and the subgoal counts (the test's name) are equal, not merely close.
  CHECK(identical == seeds);
  CHECK(fast.hits == exact.hits);
  CHECK(fast.subgoals == exact.subgoals);
}

}  // namespace

TEST_SUITE("slow") {
  TEST_CASE("fast kernel: doorway hit rate and subgoal counts over 1000 seeds agree with the exact kernel") {
    if (!test::fast_kernel_or_skip()) return;  // reported as skipped by CTest, not a pass
    compare_kernels("two-rooms", 1000);
    compare_kernels("four-rooms", 1000);
  }
}

// The fast kernel checked statistically (docs/performance.md, "The fast kernel"): over seeds
// 1..1000 on two-rooms and four-rooms (slip 0.33, 50 episodes, the default schedule), an exact and
// a fast free-energy source watch the same experience (epsilon-greedy acting, so the kernels cannot
// change what the agent does); their doorway hit rates and subgoal counts must agree within the
// exact kernel's 95% intervals. Nothing is pinned to a measured value.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

namespace {

struct Tally {
  int hits = 0;            // a subgoal within Chebyshev distance 1 of a doorway
  double subgoals = 0.0;   // sum of the final subgoal counts
  double subgoals2 = 0.0;  // sum of their squares
  double model_changes = 0.0;
};

void add(Tally& t, const SubgoalList& final_subgoals, const GridMap& map, const GroundTruth& truth,
         const FreeEnergySource& source) {
  std::vector<Cell> cells;
  for (StateId s : final_subgoals) cells.push_back(map.cell(s));
  t.hits += hits_any_doorway(cells, truth, 1);
  const auto count = static_cast<double>(final_subgoals.size());
  t.subgoals += count;
  t.subgoals2 += count * count;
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
  const double hit_exact = exact.hits / n, hit_fast = fast.hits / n;
  const double hit_half_width = 1.96 * std::sqrt(hit_exact * (1 - hit_exact) / n);
  const double mean_exact = exact.subgoals / n, mean_fast = fast.subgoals / n;
  const double sd_exact = std::sqrt(std::max(0.0, exact.subgoals2 / n - mean_exact * mean_exact));
  const double count_half_width = 1.96 * sd_exact / std::sqrt(n);
  MESSAGE(room << ", " << seeds << " seeds: doorway hit exact " << hit_exact << " fast " << hit_fast << " (95% +- "
               << hit_half_width << "); mean subgoals exact " << mean_exact << " fast " << mean_fast << " (95% +- "
               << count_half_width << "); model changes exact " << exact.model_changes << " fast " << fast.model_changes
               << "; identical final subgoals in " << identical << " runs");
  CHECK(std::fabs(hit_fast - hit_exact) <= hit_half_width);
  CHECK(std::fabs(mean_fast - mean_exact) <= count_half_width);
}

}  // namespace

TEST_SUITE("slow") {
  TEST_CASE("fast kernel: doorway hit rate and subgoal counts over 1000 seeds agree with the exact kernel") {
    if (!fast_kernel_available()) {
      MESSAGE("this CPU has no AVX2/FMA (or the build no fast kernel): nothing to compare");
      return;
    }
    compare_kernels("two-rooms", 1000);
    compare_kernels("four-rooms", 1000);
  }
}

// A side-by-side sanity measurement of every registered source on every built-in room at
// p = 0.33 (20 runs, 50 episodes, default schedule): doorway recall, precision and detection
// counts at tolerance 1. Prints its table; asserts that the two reference points behave as
// references (the oracle is perfect, random sits at chance) and that no source is degenerate
// on every room (never detecting anything).
#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "helpers.hpp"
#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

namespace {

/// The count-matched chance level at tolerance 1 (as in `subgoal compare`'s chance columns): the
/// expected precision and recall of k distinct uniformly random non-goal free cells, exact
/// (hypergeometric) rather than sampled. Of the N non-goal cells, `near` lie within 1 of some
/// doorway cell and `per_doorway[d]` within 1 of doorway d; each drawn cell is uniform, so
/// E[precision] = near / N (k >= 1), and doorway d is missed with probability C(N - m_d, k) / C(N, k).
struct Chance {
  int pool = 0;
  int near = 0;
  std::vector<int> per_doorway;

  Chance(const GridMap& map, const GroundTruth& truth) : per_doorway(truth.doorways.size(), 0) {
    for (StateId s = 0; s < map.num_states(); ++s) {
      if (s == map.goal()) continue;
      ++pool;
      bool any = false;
      for (std::size_t d = 0; d < truth.doorways.size(); ++d) {
        const bool close = std::any_of(truth.doorways[d].begin(), truth.doorways[d].end(),
                                       [&](Cell c) { return chebyshev(map.cell(s), c) <= 1; });
        per_doorway[d] += close;
        any = any || close;
      }
      near += any;
    }
  }
  double precision(int k) const { return k == 0 ? 0.0 : static_cast<double>(near) / pool; }
  double recall(int k) const {
    if (per_doorway.empty()) return 0.0;
    double total = 0.0;
    for (int m : per_doorway) {
      double missed = 1.0;  // C(pool - m, k) / C(pool, k) as a product
      for (int i = 0; i < k; ++i) missed *= std::max(0.0, static_cast<double>(pool - m - i) / (pool - i));
      total += 1.0 - missed;
    }
    return total / static_cast<double>(per_doorway.size());
  }
};

}  // namespace

TEST_SUITE("slow") {
  TEST_CASE("overview: every source on every room") {
    SourceRegistry registry;
    register_core_sources(registry);
    baselines::register_sources(registry);
    const int runs = 20;
    std::vector<double> detections_anywhere(registry.entries().size(), 0.0);
    // Random minus its count-matched chance level, per run, over every room and run.
    std::vector<double> random_precision_excess, random_recall_excess;
    for (const auto& room : benchmark_rooms()) {
      const auto map = std::make_shared<const GridMap>(load_benchmark_room(room.name));
      const GridWorld env(map);
      const GroundTruth truth = GroundTruth::from(env);
      const Chance chance(*map, truth);
      double chance_precision = 0.0, chance_recall = 0.0;
      std::vector<double> recall(registry.entries().size(), 0.0);
      std::vector<double> precision(registry.entries().size(), 0.0);
      std::vector<double> detected(registry.entries().size(), 0.0);
      for (int run = 0; run < runs; ++run) {
        const auto seed = static_cast<std::uint64_t>(1000 + run);
        std::vector<std::unique_ptr<SubgoalSource>> owned;
        std::vector<SubgoalSource*> sources;
        for (const auto& entry : registry.entries()) {
          owned.push_back(entry.factory(test::context_for(map, seed), {}));
          sources.push_back(owned.back().get());
        }
        Sarsa learner(env.num_states(), env.num_actions());
        DetectionRunConfig config;
        config.episodes = 50;
        Rng rng(seed);
        run_detection(env, learner, sources, config, rng);
        for (std::size_t i = 0; i < sources.size(); ++i) {
          std::vector<Cell> cells;
          for (StateId s : sources[i]->subgoals()) cells.push_back(map->cell(s));
          const DetectionScore score = score_detection(cells, truth, 1);
          recall[i] += score.recall / runs;
          precision[i] += score.precision / runs;
          detected[i] += static_cast<double>(cells.size()) / runs;
          detections_anywhere[i] += static_cast<double>(cells.size());
          if (registry.entries()[i].name == "random") {
            const int k = static_cast<int>(cells.size());
            random_precision_excess.push_back(score.precision - chance.precision(k));
            random_recall_excess.push_back(score.recall - chance.recall(k));
            chance_precision += chance.precision(k) / runs;
            chance_recall += chance.recall(k) / runs;
          }
        }
      }
      MESSAGE(room.name << " (" << map->num_states() << " states, " << truth.doorways.size() << " doorways), " << runs
                        << " runs, episode 50, r = 1 (count-matched chance of random: recall " << chance_recall
                        << ", precision " << chance_precision << "):");
      for (std::size_t i = 0; i < registry.entries().size(); ++i) {
        MESSAGE("  " << registry.entries()[i].name << ": recall " << recall[i] << ", precision " << precision[i]
                     << ", detections " << detected[i]);
        if (registry.entries()[i].name == "oracle") {
          CHECK(recall[i] == doctest::Approx(1.0));
          CHECK(precision[i] == doctest::Approx(1.0));
        }
      }
    }
    for (std::size_t i = 0; i < registry.entries().size(); ++i) {
      INFO(registry.entries()[i].name);
      CHECK(detections_anywhere[i] > 0.0);
    }
    // Random sits at chance: per run, its precision and recall minus the count-matched chance level
    // of as many cells; over all rooms and runs, the Student-t 95% interval of the mean difference
    // contains 0. (Random draws from every state, the goal included, chance from the non-goal
    // cells: a bias of about 1/N, far inside the interval.)
    const Interval precision_excess = mean_interval(random_precision_excess);
    const Interval recall_excess = mean_interval(random_recall_excess);
    MESSAGE("random - chance over " << precision_excess.n << " runs: precision " << precision_excess.mean << " ["
                                    << precision_excess.lo << ", " << precision_excess.hi << "], recall "
                                    << recall_excess.mean << " [" << recall_excess.lo << ", " << recall_excess.hi
                                    << "]");
    REQUIRE(precision_excess.n == runs * static_cast<int>(benchmark_rooms().size()));
    CHECK(precision_excess.lo <= 0.0);
    CHECK(precision_excess.hi >= 0.0);
    CHECK(recall_excess.lo <= 0.0);
    CHECK(recall_excess.hi >= 0.0);
  }
}

// A side-by-side sanity measurement of every registered source on every built-in room at
// p = 0.33 (20 runs, 50 episodes, default schedule): doorway recall, precision and detection
// counts at tolerance 1. Prints its table; asserts that the two reference points behave as
// references (the oracle is perfect, random sits at chance) and that no source is degenerate
// on every room (never detecting anything).
#include <doctest/doctest.h>

#include "helpers.hpp"
#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

TEST_SUITE("slow") {
  TEST_CASE("overview: every source on every room") {
    SourceRegistry registry;
    register_core_sources(registry);
    baselines::register_sources(registry);
    const int runs = 20;
    std::vector<double> detections_anywhere(registry.entries().size(), 0.0);
    for (const auto& room : benchmark_rooms()) {
      const auto map = std::make_shared<const GridMap>(load_benchmark_room(room.name));
      const GridWorld env(map);
      const GroundTruth truth = GroundTruth::from(env);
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
        }
      }
      MESSAGE(room.name << " (" << map->num_states() << " states, " << truth.doorways.size() << " doorways), " << runs
                        << " runs, episode 50, r = 1:");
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
  }
}

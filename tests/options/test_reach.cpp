// Reach rates of options (the share of starts that end at the subgoal, exact on the model) and the
// learned-policy wall-bump fix: the hallway (10,6) case of four-rooms and the bar "every option
// `subgoal options` exports for four-rooms reaches its subgoal from >= 99% of starts at slip 0".
#include <memory>

#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/option_policy.hpp"

using namespace subgoal;
using namespace subgoal::options;

namespace {

/// What `subgoal options --env four-rooms --source ground-truth` does with its defaults: a
/// 50-episode detection run (discount 0.9, the default schedule, seed 1) at slip 0.33 recorded,
/// the ground-truth options built on the recorded graph, policies learned from the transitions.
struct RecordedFourRoomsOptions {
  explicit RecordedFourRoomsOptions(OptionConstruction construction, std::uint64_t seed = 1) {
    DetectionRunConfig detection;
    detection.episodes = 50;
    detection.sarsa.discount = 0.9;
    detection.sarsa.schedule = Schedule::preset("default");
    TransitionObserver* observers[] = {&recorder};
    const SourceRegistry no_sources;
    run_named_detection(env, no_sources, {}, {}, detection, seed, observers);
    OptionBuildConfig build;
    build.construction = construction;
    built = build_options(oracle_subgoals(env), recorder.counts(), map->goal(), 4, build);
    learn_option_policies(built.options, recorder.transitions());
  }
  std::shared_ptr<const GridMap> map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
  GridWorld env{map, GridWorldConfig{.slip = 0.33}};
  GridWorld slip_free{map, GridWorldConfig{.slip = 0.0}};
  ExperienceRecorder recorder{map->num_states()};
  BuiltOptions built{OptionSet(1, 1), {}, {}, {}};
};

}  // namespace

TEST_CASE("reach probabilities: hand-checked on the corridor, 0 for a policy that bumps forever") {
  // 0 S, 1, 2, 3, 4 G, slip-free; the option to 2 from {0, 1, 3}.
  const GridWorld env = testing::deterministic_corridor();
  OptionSet set(env.num_states(), 4);
  const StateId init[] = {0, 1, 3};
  set.add(Option::to_subgoal(2, init, env.num_states(), 4));
  plan_option_policies(env, set);
  const std::vector<double> planned = option_reach_probabilities(env, set[4]);
  for (StateId s : init) CHECK(planned[static_cast<std::size_t>(s)] == doctest::Approx(1.0));
  CHECK(option_reach_rate(env, set[4]) == doctest::Approx(1.0));
  // A policy that goes up (a wall everywhere in a corridor) at 1 never arrives: 0 from 1 and from 0.
  const double up[4] = {1.0, 0.0, 0.0, 0.0};
  set[4].set_policy_row(1, up);
  const std::vector<double> stuck = option_reach_probabilities(env, set[4]);
  CHECK(stuck[1] == 0.0);
  CHECK(stuck[0] == 0.0);
  CHECK(stuck[3] == doctest::Approx(1.0));
  CHECK(option_reach_rate(env, set[4]) == doctest::Approx(1.0 / 3.0));
}

TEST_CASE("learned policies never keep a wall bump at the hallway (10,6) (regression)") {
  for (OptionConstruction construction : {OptionConstruction::sutton_1999, OptionConstruction::goal_excluding}) {
    const RecordedFourRoomsOptions run(construction);
    const StateId hallway = *run.map->state_at({10, 6});
    int checked = 0;
    for (OptionId o = 4; o < run.built.options.size(); ++o) {
      const Option& option = run.built.options[o];
      if (!option.can_start(hallway) || option.subgoal() == hallway) continue;
      ++checked;
      // Up and down are walls at (10,6): the greedy policy there must move.
      for (ActionId a : option.greedy_actions(hallway)) {
        CAPTURE(a);
        CHECK(run.slip_free.deterministic_step(hallway, a).next_state != hallway);
      }
      CHECK(option_reach_probabilities(run.slip_free, option)[static_cast<std::size_t>(hallway)] ==
            doctest::Approx(1.0));
    }
    CHECK(checked == 2);  // the options to (6,2) and to (7,9) start at (10,6)
  }
}

TEST_CASE("every ground-truth option of four-rooms reaches its subgoal from >= 99% of starts at slip 0") {
  for (std::uint64_t seed : {1, 2, 3}) {
    for (OptionConstruction construction : {OptionConstruction::sutton_1999, OptionConstruction::goal_excluding}) {
      const RecordedFourRoomsOptions run(construction, seed);
      CHECK(run.built.options.num_extended() == 4);
      for (OptionId o = 4; o < run.built.options.size(); ++o) {
        const Option& option = run.built.options[o];
        CAPTURE(seed);
        CAPTURE(option.name());
        CHECK(option_reach_rate(run.slip_free, option) >= 0.99);
        CHECK(option_reach_rate(run.env, option) > 0.9);
      }
    }
  }
}

// Option policies from the pseudo-reward: single hand-computed updates, exact planning, and
// learning from a detection run's experience against the planned optimum.
#include <algorithm>

#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/option_policy.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

TEST_CASE("pseudo-reward Q-learning: hand-computed updates for reaching, continuing and leaving") {
  OptionSet set(5, 4);
  const StateId init[] = {0, 1, 3};
  set.add(Option::to_subgoal(2, init, 5, 4));  // option 4: to state 2 from {0, 1, 3}
  OptionPolicyConfig config;
  config.discount = 0.9;
  config.learning_rate = 0.5;
  OptionPolicyLearner learner(set, config);

  // 1 -> 2 with "right": the subgoal is reached, pseudo-reward 1: Q = 0 + 0.5 (1 - 0) = 0.5.
  learner.learn(Transition{1, 3, -1.0, 2, false, false}, set);
  CHECK(learner.q(4, 1, 3) == 0.5);
  CHECK(set[4].greedy_actions(1) == std::vector<ActionId>{3});
  CHECK(set[4].probability(1, 3) == 1.0);

  // 0 -> 1 with "right": continue inside I: target 0.9 * max_a Q(1, a) = 0.45, Q = 0.225.
  learner.learn(Transition{0, 3, -1.0, 1, false, false}, set);
  CHECK(learner.q(4, 0, 3) == doctest::Approx(0.225).epsilon(1e-15));

  // A wall bump at 0 ("up"): s' = s, bootstrap on itself: 0.5 * (0.9 * 0.225) = 0.10125.
  learner.learn(Transition{0, 0, -10.0, 0, false, false}, set);
  CHECK(learner.q(4, 0, 0) == doctest::Approx(0.10125).epsilon(1e-15));
  CHECK(set[4].greedy_actions(0) == std::vector<ActionId>{3});

  // 3 -> 4 with "right": leaves I (4 is not in it): pseudo-reward 0 and stop, Q stays 0;
  // all values at 3 tie, so the policy at 3 is uniform.
  learner.learn(Transition{3, 3, -1.0, 4, true, false}, set);
  CHECK(learner.q(4, 3, 3) == 0.0);
  CHECK(set[4].greedy_actions(3).size() == 4);

  // A state outside I (state 4 is the goal; state 2 the subgoal) teaches nothing.
  learner.learn(Transition{2, 2, -1.0, 1, false, false}, set);
  CHECK(learner.q(4, 2, 2) == 0.0);
  // Primitives keep their fixed policies.
  CHECK(set[2].probability(2, 2) == 1.0);
}

TEST_CASE("planning on the slip-free corridor gives 'right' with value gamma^(d-1)") {
  const GridWorld env = deterministic_corridor();
  OptionSet set(5, 4);
  const StateId init[] = {0, 1};
  set.add(Option::to_subgoal(2, init, 5, 4));
  OptionPolicyConfig config;
  config.discount = 0.9;
  const auto values = plan_option_policies(env, set, config);
  REQUIRE(values.size() == 1);
  CHECK(values[0][1] == doctest::Approx(1.0));
  CHECK(values[0][0] == doctest::Approx(0.9));
  CHECK(set[4].greedy_actions(0) == std::vector<ActionId>{3});
  CHECK(set[4].greedy_actions(1) == std::vector<ActionId>{3});
  GridWorldConfig other;
  CHECK_THROWS_AS(plan_option_policies(GridWorld(load_benchmark_room("two-rooms"), other), set), ConfigError);
}

TEST_CASE("planned doorway options on two-rooms agree with the value of their own policy") {
  const GridWorld env(load_benchmark_room("two-rooms"));
  const SubgoalList doorway = oracle_subgoals(env);
  BuiltOptions built = build_options(doorway, model_transition_counts(env), env.map().goal(), 4);
  const auto values = plan_option_policies(env, built.options);
  // The slip-free neighbours of the doorway reach it in one step with probability
  // 1 - p + p/4 (the intended move, or the slip that draws it), so their value exceeds 0.75.
  const StateId d = doorway[0];
  const Cell dc = env.map().cell(d);
  const StateId left = *env.map().state_at({dc.row, dc.col - 1});
  CHECK(built.options[4].greedy_actions(left) == std::vector<ActionId>{3});
  CHECK(values[0][static_cast<std::size_t>(left)] > 0.75);
  CHECK(values[0][static_cast<std::size_t>(left)] < 1.0);
}

TEST_CASE("policies learned from a detection run's experience approach the planned ones") {
  const testing::RecordedTwoRoomsRun run(50);
  const auto& map = run.map;
  const GridWorld& env = run.env;
  const ExperienceRecorder& recorder = run.recorder;

  const SubgoalList doorway = oracle_subgoals(env);
  BuiltOptions learned = build_options(doorway, recorder.counts(), map->goal(), 4);
  BuiltOptions planned = learned;
  learn_option_policies(learned.options, recorder.transitions());
  const Option& a = learned.options[4];
  const auto optimum = plan_option_policies(env, planned.options)[0];
  const auto achieved = option_policy_values(env, a);
  double ratio = 0.0;
  for (StateId s : a.initiation_set())
    ratio += achieved[static_cast<std::size_t>(s)] / optimum[static_cast<std::size_t>(s)];
  ratio /= static_cast<double>(a.initiation_set().size());
  MESSAGE("learned doorway policy on ", a.initiation_set().size(), " states: ", ratio, " of the planned value");
  CHECK(ratio > 0.9);
  // The planned policy evaluates to its own planned values.
  const auto self = option_policy_values(env, planned.options[4]);
  for (StateId s : a.initiation_set())
    CHECK(self[static_cast<std::size_t>(s)] == doctest::Approx(optimum[static_cast<std::size_t>(s)]).epsilon(1e-9));
}

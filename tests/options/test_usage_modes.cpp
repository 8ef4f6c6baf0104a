// What makes options help a learner that was not tuned for them: the paper's room construction
// (two options per room on four-rooms), task-independent policies (planned on the dynamics, blind to
// the goal), and the three usage modes of OptionLearner (options as actions, in exploration only,
// options only) with interruption. Hand-built cases on the corridor fixtures.
#include <algorithm>
#include <map>
#include <set>
#include <string>

#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option_policy.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

namespace {

OptionBuildConfig room_config(OptionConstruction construction = OptionConstruction::sutton_1999) {
  OptionBuildConfig config;
  config.initiation = InitiationKind::room;
  config.construction = construction;
  return config;
}

OptionLearnerConfig fixed_config(OptionUse use, bool interrupt, double epsilon = 0.0) {
  OptionLearnerConfig c = hand_config(LearnerKind::intra_option_q_learning, epsilon);
  c.use = use;
  c.interrupt = interrupt;
  return c;
}

}  // namespace

TEST_CASE("room initiation sets: one option per room and subgoal, by hand on the doorway corridor") {
  // 0 S, 1, 2 D, 3, 4 D, 5, 6 G: rooms {0, 1} (room 0), {3} (room 1), {5, 6} (room 2).
  const GridWorld env(doorway_corridor_map());
  const TransitionCounts g = model_transition_counts(env);
  CHECK(parse_initiation_kind("room") == InitiationKind::room);
  CHECK(initiation_kind_name(InitiationKind::room) == "room");
  const BuiltOptions built = build_options({4, 2}, g, 6, 4, room_config());
  REQUIRE(built.options.num_extended() == 4);
  CHECK(built.built == SubgoalList{2, 4});
  CHECK(built.options[4].name() == "room-0-to-2");
  CHECK(built.options[4].initiation_set() == std::vector<StateId>{0, 1});
  CHECK(built.options[5].name() == "room-1-to-2");  // room 1 and the other doorway 4, which enters it
  CHECK(built.options[5].initiation_set() == std::vector<StateId>{3, 4});
  CHECK(built.options[6].name() == "room-1-to-4");
  CHECK(built.options[6].initiation_set() == std::vector<StateId>{2, 3});
  CHECK(built.options[7].name() == "room-2-to-4");  // the goal is an ordinary cell of room 2
  CHECK(built.options[7].initiation_set() == std::vector<StateId>{5, 6});
  for (OptionId o = 4; o < 8; ++o) {
    const Option& option = built.options[o];
    CHECK(option.termination(option.subgoal()) == 1.0);
    for (StateId s : option.initiation_set()) CHECK(option.termination(s) == 0.0);
  }
  // Goal-excluding: the goal leaves room 2, and a subgoal at the goal gets no option.
  const BuiltOptions excluded = build_options({4, 2, 6}, g, 6, 4, room_config(OptionConstruction::goal_excluding));
  REQUIRE(excluded.options.num_extended() == 4);
  CHECK(excluded.skipped_goal == SubgoalList{6});
  CHECK(excluded.options[7].initiation_set() == std::vector<StateId>{5});
}

TEST_CASE("room initiation sets on four-rooms give the paper's eight hallway options, two per room") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  const SubgoalList hallways = oracle_subgoals(env);
  REQUIRE(hallways.size() == 4);
  const BuiltOptions built = build_options(hallways, model_transition_counts(env), env.map().goal(), 4, room_config());
  REQUIRE(built.options.num_extended() == 8);
  std::map<std::string, int> per_room;
  std::set<StateId> covered;
  for (OptionId o = 4; o < built.options.size(); ++o) {
    const Option& option = built.options[o];
    const std::string name = option.name();
    ++per_room[name.substr(0, name.find("-to-"))];
    // The room plus exactly one other hallway: the room's second one.
    int other_hallways = 0;
    for (StateId s : option.initiation_set()) {
      covered.insert(s);
      if (std::find(hallways.begin(), hallways.end(), s) != hallways.end()) ++other_hallways;
    }
    CHECK(other_hallways == 1);
  }
  CHECK(per_room.size() == 4);
  for (const auto& [room, count] : per_room) CHECK(count == 2);
  CHECK(static_cast<int>(covered.size()) == env.num_states());  // every cell can start some option
}

TEST_CASE("task-independent policies walk through the goal, task-planned ones steer around it") {
  // 0 S 1 2 G 3 4 / 5..9 below; the subgoal is 4, the goal 2 lies on the straight way there.
  GridWorldConfig deterministic;
  deterministic.slip = 0.0;
  const GridWorld env(GridMap::parse("name pass\n#######\n#S.G.D#\n#.....#\n#######\n", "<pass>"), deterministic);
  const StateId subgoal = *env.map().state_at({1, 5});
  const StateId before_goal = *env.map().state_at({1, 2});
  REQUIRE(env.map().goal() == *env.map().state_at({1, 3}));
  std::vector<StateId> all;
  for (StateId s = 0; s < env.num_states(); ++s) all.push_back(s);
  OptionSet task(env.num_states(), 4);
  task.add(Option::to_subgoal(subgoal, all, env.num_states(), 4));
  OptionSet blind = task;
  plan_option_policies(env, task);
  plan_option_policies(TaskIndependentModel(env), blind);
  constexpr ActionId down = 1, right = 3;
  CHECK(task[4].greedy_actions(before_goal) == std::vector<ActionId>{down});  // entering G ends the option's task
  CHECK(blind[4].greedy_actions(before_goal) == std::vector<ActionId>{right});
  // The view clears every terminal flag and keeps the probabilities.
  const TaskIndependentModel view(env);
  const std::vector<Outcome> into_goal = view.outcomes(before_goal, right);
  REQUIRE(into_goal.size() == 1);
  CHECK(into_goal[0].next_state == env.map().goal());
  CHECK_FALSE(into_goal[0].terminated);
  CHECK(env.outcomes(before_goal, right)[0].terminated);
  CHECK(parse_policy_mode("task-independent") == PolicyMode::task_independent);
  CHECK(policy_mode_name(PolicyMode::task_independent) == "task-independent");
  CHECK_THROWS_AS(parse_policy_mode("blind"), ConfigError);
}

TEST_CASE("options-only: the primitives are offered only where no subgoal option can start") {
  // Corridor: option 4 starts in {0, 1}, option 5 in {0, 1, 2, 3}; state 4 is the goal.
  const OptionLearner h(corridor_options(), fixed_config(OptionUse::options_only, false));
  CHECK(std::vector<OptionId>(h.available(0).begin(), h.available(0).end()) == std::vector<OptionId>{4, 5});
  CHECK(std::vector<OptionId>(h.available(3).begin(), h.available(3).end()) == std::vector<OptionId>{5});
  CHECK(std::vector<OptionId>(h.available(4).begin(), h.available(4).end()) == std::vector<OptionId>{0, 1, 2, 3});
  const OptionLearner a(corridor_options(), fixed_config(OptionUse::actions, false));
  CHECK(a.available(3).size() == 5);
  CHECK(parse_option_use("options-only") == OptionUse::options_only);
  CHECK(option_use_name(OptionUse::exploration) == "exploration");
  CHECK_THROWS_AS(parse_option_use("only"), ConfigError);
}

TEST_CASE("exploration-only options: the greedy pick is a primitive, an exploratory pick may be an option") {
  OptionLearner greedy(corridor_options(), fixed_config(OptionUse::exploration, false, 0.0));
  greedy.set_q(0, 4, 5.0);  // the option is worth most, but the greedy choice ranges over primitives
  greedy.set_q(0, 3, 1.0);
  Rng rng(1);
  greedy.begin_episode(0);
  CHECK(greedy.act(0, rng) == 3);
  CHECK(greedy.current_option() == 3);
  // With epsilon = 1 the pick is uniform over the six available options: some seed starts option 4.
  bool option_started = false;
  for (std::uint64_t seed = 1; seed <= 50 && !option_started; ++seed) {
    OptionLearner explorer(corridor_options(), fixed_config(OptionUse::exploration, false, 1.0));
    Rng r(seed);
    explorer.begin_episode(0);
    explorer.act(0, r);
    option_started = explorer.current_option() >= 4;
  }
  CHECK(option_started);
  // As actions, the same values make the option the greedy pick.
  OptionLearner actions(corridor_options(), fixed_config(OptionUse::actions, false, 0.0));
  actions.set_q(0, 4, 5.0);
  Rng r2(1);
  actions.begin_episode(0);
  actions.act(0, r2);
  CHECK(actions.current_option() == 4);
}

TEST_CASE("interruption stops an option whose value falls below choosing afresh") {
  for (const bool interrupt : {false, true}) {
    CAPTURE(interrupt);
    OptionLearner l(corridor_options(), fixed_config(OptionUse::actions, interrupt));
    l.set_q(0, 4, 5.0);  // option 4 ("to-2", right) starts at 0
    l.set_q(1, 4, 0.0);  // at 1 it is worth less than "up" (a bump, but valued 1 here)
    l.set_q(1, 0, 1.0);
    Rng rng(1);
    l.begin_episode(0);
    REQUIRE(l.act(0, rng) == 3);
    REQUIRE(l.current_option() == 4);
    const ActionId next = l.act(1, rng);  // option 4 does not terminate at 1 (beta = 0)
    l.learn(Transition{0, 3, 0.0, 1, false, false}, next);
    CHECK(next == (interrupt ? 0 : 3));
    CHECK(l.current_option() == (interrupt ? 0 : 4));
  }
  // The decision-level interface cannot interrupt: it refuses rather than silently not doing it.
  OptionLearner caller(corridor_options(), fixed_config(OptionUse::actions, true));
  Rng rng(1);
  caller.begin_episode(0);
  CHECK_THROWS_AS(caller.choose_option(0, rng), Error);
}

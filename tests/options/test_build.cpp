// Building options from subgoal lists: hop distances on the observed graph, the recorder, both initiation-set
// constructions, the skipped subgoals, and the ground-truth subgoals of the benchmark rooms.
#include <algorithm>

#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/options/build.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

namespace {
StateId id(const GridMap& map, int row, int col) { return *map.state_at({row, col}); }
}  // namespace

TEST_CASE("hop distances to a state follow observed arcs backwards and stop at blocked states") {
  TransitionCounts counts(4);
  counts.add(2, 1);
  counts.add(0, 1);
  counts.add(2, 1);
  counts.add(3, 3);  // a bump: no arc, but the state is visited
  CHECK(counts.num_arcs() == 2);
  CHECK(counts.visited(3));
  const CompactGraph backward = reversed(compact_graph(counts, GraphKind::directed));
  CHECK(hops_to(backward, 1) == std::vector<int>{1, 0, 1, -1});
  const StateId blocked[] = {2};
  CHECK(hops_to(backward, 1, blocked) == std::vector<int>{1, 0, -1, -1});
  CHECK(hops_to(backward, 3) == std::vector<int>{-1, -1, -1, 0});
  TransitionCounts empty(3);  // the target is at distance 0 even when never visited
  CHECK(hops_to(reversed(compact_graph(empty, GraphKind::directed)), 2) == std::vector<int>{-1, -1, 0});
  CHECK_THROWS_AS(hops_to(backward, 4), std::out_of_range);
}

TEST_CASE("the model graph of the corridor links neighbours and nothing leaves the goal") {
  const GridWorld env = deterministic_corridor();
  const TransitionCounts g = model_transition_counts(env);
  const auto targets = [&](StateId s) {
    std::vector<StateId> out;
    for (const auto& arc : g.arcs(s)) out.push_back(arc.to);
    std::sort(out.begin(), out.end());
    return out;
  };
  CHECK(targets(0) == std::vector<StateId>{1});
  CHECK(targets(2) == std::vector<StateId>{1, 3});
  CHECK(targets(4).empty());
  CHECK(g.count(3, 4) > 0.0);
}

namespace {
OptionBuildConfig goal_excluding() {
  OptionBuildConfig config;
  config.construction = OptionConstruction::goal_excluding;
  return config;
}
}  // namespace

TEST_CASE("construction presets parse by name and the default is Sutton, Precup and Singh's") {
  CHECK(parse_option_construction("sutton-1999") == OptionConstruction::sutton_1999);
  CHECK(parse_option_construction("goal-excluding") == OptionConstruction::goal_excluding);
  CHECK(option_construction_name(OptionConstruction::goal_excluding) == "goal-excluding");
  CHECK(OptionBuildConfig{}.construction == OptionConstruction::sutton_1999);
  CHECK_THROWS_AS(parse_option_construction("paper"), ConfigError);
}

TEST_CASE("region initiation sets stop at the other subgoals and at the goal") {
  // 0 S, 1, 2 D, 3, 4 D, 5, 6 G
  const GridWorld env(doorway_corridor_map());
  const TransitionCounts g = model_transition_counts(env);
  const BuiltOptions built = build_options({4, 2}, g, 6, 4, goal_excluding());
  REQUIRE(built.options.num_extended() == 2);
  CHECK(built.built == SubgoalList{2, 4});
  // To 2: its own rooms {0, 1} and {3}, plus the other doorway 4 (it borders 3), never 5 or 6.
  CHECK(built.options[4].initiation_set() == std::vector<StateId>{0, 1, 3, 4});
  // To 4: {3} and {5}, plus doorway 2; not the goal 6.
  CHECK(built.options[5].initiation_set() == std::vector<StateId>{2, 3, 5});
  CHECK(built.options[5].termination(6) == 1.0);
  CHECK(built.options[5].termination(1) == 1.0);  // leaving the set ends the option
  CHECK(built.options[5].termination(5) == 0.0);
}

TEST_CASE("sutton-1999: the goal does not stop the search and a subgoal at the goal gets its option") {
  // 0 S, 1, 2 D, 3, 4 D, 5, 6 G; on an observed graph where the agent also walked out of 6.
  TransitionCounts g(7);
  for (StateId s = 0; s < 6; ++s) {
    g.add(s, s + 1);
    g.add(s + 1, s);
  }
  const BuiltOptions built = build_options({4, 2, 6}, g, 6, 4);
  CHECK(built.built == SubgoalList{2, 4, 6});
  CHECK(built.skipped_goal.empty());
  // To 4: {3}, {5} and the goal cell 6 beyond it, plus the doorways 2 and 6 as starting points.
  CHECK(built.options[5].initiation_set() == std::vector<StateId>{2, 3, 5, 6});
  // The option to the goal itself: the room {5} and the doorway 4.
  CHECK(built.options[6].subgoal() == 6);
  CHECK(built.options[6].initiation_set() == std::vector<StateId>{4, 5});
  // The same graph, goal excluded: 6 blocks, and gets no option.
  const BuiltOptions excluded = build_options({4, 2, 6}, g, 6, 4, goal_excluding());
  CHECK(excluded.built == SubgoalList{2, 4});
  CHECK(excluded.options[5].initiation_set() == std::vector<StateId>{2, 3, 5});
  // A logged task's graph has no arc out of its goal (episodes end there): sutton-1999 gives the
  // goal the way back, so the options are those of the graph walked both ways.
  const TransitionCounts logged = model_transition_counts(GridWorld(doorway_corridor_map()));
  REQUIRE(logged.arcs(6).empty());
  const BuiltOptions from_log = build_options({4, 2, 6}, logged, 6, 4);
  REQUIRE(from_log.options.size() == built.options.size());
  for (OptionId id = 4; id < built.options.size(); ++id)
    CHECK(from_log.options[id].initiation_set() == built.options[id].initiation_set());
}

TEST_CASE("goal-excluding with a goal set: every goal state is skipped and blocks - with none nothing is") {
  // 0 S, 1, 2 D, 3, 4 D, 5, 6 G, walked both ways: the goal set {4, 6} (a goal of two states).
  TransitionCounts g(7);
  for (StateId s = 0; s < 6; ++s) {
    g.add(s, s + 1);
    g.add(s + 1, s);
  }
  const StateId goals[] = {4, 6};
  const BuiltOptions two = build_options({4, 2, 6}, g, std::span<const StateId>(goals), 4, goal_excluding());
  CHECK(two.built == SubgoalList{2});
  CHECK(two.skipped_goal == SubgoalList{4, 6});
  // To 2: {0, 1} and {3}; the goal state 4 blocks the search and is never a starting state.
  CHECK(two.options[4].initiation_set() == std::vector<StateId>{0, 1, 3});
  // No goal (a task not known yet): nothing is excluded, the same options as sutton-1999.
  const BuiltOptions none = build_options({4, 2, 6}, g, std::span<const StateId>(), 4, goal_excluding());
  const BuiltOptions sutton = build_options({4, 2, 6}, g, 6, 4);
  CHECK(none.built == sutton.built);
  for (OptionId id = 4; id < sutton.options.size(); ++id)
    CHECK(none.options[id].initiation_set() == sutton.options[id].initiation_set());
  // One goal state as a set of one is the single-goal call.
  const StateId one[] = {6};
  const BuiltOptions single = build_options({4, 2, 6}, g, 6, 4, goal_excluding());
  const BuiltOptions set_of_one = build_options({4, 2, 6}, g, std::span<const StateId>(one), 4, goal_excluding());
  CHECK(set_of_one.built == single.built);
  for (OptionId id = 4; id < single.options.size(); ++id)
    CHECK(set_of_one.options[id].initiation_set() == single.options[id].initiation_set());
  const StateId outside[] = {7};
  CHECK_THROWS_AS(build_options({2}, g, std::span<const StateId>(outside), 4), std::out_of_range);
}

TEST_CASE("nearest initiation sets take the k closest states, ties to the lower id") {
  const GridWorld env(doorway_corridor_map());
  const TransitionCounts g = model_transition_counts(env);
  OptionBuildConfig config;
  config.initiation = InitiationKind::nearest;
  config.nearest_k = 2;
  CHECK(build_options({2}, g, 6, 4, config).options[4].initiation_set() == std::vector<StateId>{1, 3});
  config.nearest_k = 3;  // 0 and 4 are both two steps away: the lower id wins
  CHECK(build_options({2}, g, 6, 4, config).options[4].initiation_set() == std::vector<StateId>{0, 1, 3});
  config.nearest_k = 100;  // everything that reaches 2: with sutton-1999 the goal too (the way back from it)
  CHECK(build_options({2}, g, 6, 4, config).options[4].initiation_set() == std::vector<StateId>{0, 1, 3, 4, 5, 6});
  config.construction = OptionConstruction::goal_excluding;  // never the goal
  CHECK(build_options({2}, g, 6, 4, config).options[4].initiation_set() == std::vector<StateId>{0, 1, 3, 4, 5});
  config.construction = OptionConstruction::sutton_1999;
  config.nearest_k = 0;
  CHECK_THROWS_AS(build_options({2}, g, 6, 4, config), ConfigError);
}

TEST_CASE("no option is built for the task's goal or for a subgoal nobody reaches") {
  const GridWorld env(doorway_corridor_map());
  TransitionCounts observed(env.num_states());
  observed.add(0, 1);
  observed.add(1, 2);
  const BuiltOptions built = build_options({6, 2, 5, 2}, observed, 6, 4, goal_excluding());
  CHECK(built.built == SubgoalList{2});
  CHECK(built.skipped_goal == SubgoalList{6});
  CHECK(built.skipped_empty == SubgoalList{5});
  CHECK(built.options.num_extended() == 1);
  CHECK(built.options[4].initiation_set() == std::vector<StateId>{0, 1});  // the observed graph only
  CHECK_THROWS_AS(build_options({9}, observed, 6, 4), std::out_of_range);
}

TEST_CASE("with the four-rooms hallways, region options are Sutton, Precup and Singh's hallway options") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  const GridMap& map = env.map();
  const SubgoalList hallways = oracle_subgoals(env);
  REQUIRE(hallways == SubgoalList{id(map, 3, 6), id(map, 6, 2), id(map, 7, 9), id(map, 10, 6)});
  const BuiltOptions built = build_options(hallways, model_transition_counts(env), map.goal(), 4, goal_excluding());
  REQUIRE(built.options.num_extended() == 4);
  // The option to the top hallway (3,6): the top-left room (rows 1-5, cols 1-5), the top-right
  // room (rows 1-6, cols 7-11), and the other hallways of those rooms, (6,2) and (7,9).
  const Option& top = built.options[4];
  CHECK(top.subgoal() == id(map, 3, 6));
  std::vector<StateId> expected;
  for (StateId s = 0; s < map.num_states(); ++s) {
    const Cell c = map.cell(s);
    const bool top_left = c.row >= 1 && c.row <= 5 && c.col >= 1 && c.col <= 5;
    const bool top_right = c.row >= 1 && c.row <= 6 && c.col >= 7 && c.col <= 11;
    if (top_left || top_right || s == id(map, 6, 2) || s == id(map, 7, 9)) expected.push_back(s);
  }
  CHECK(expected.size() == 57);
  CHECK(top.initiation_set() == expected);
  // The option to the bottom hallway (10,6) never contains the goal (11,11).
  CHECK_FALSE(built.options[7].can_start(map.goal()));
}

TEST_CASE("ground-truth subgoals: one occupiable cell per bottleneck group") {
  SUBCASE("teleport rooms: the doorway, and the teleport's exit (its entrance never holds the agent)") {
    const GridWorld env(load_benchmark_room("teleport-rooms"));
    CHECK(oracle_subgoals(env) == SubgoalList{id(env.map(), 5, 6), id(env.map(), 8, 8)});
  }
  SUBCASE("transfer rooms: the doorway and the transfer action's source cell") {
    const GridWorld env(load_benchmark_room("transfer-rooms"));
    CHECK(oracle_subgoals(env) == SubgoalList{id(env.map(), 4, 4), id(env.map(), 5, 6)});
  }
  SUBCASE("hallway: the hallway's first cell") {
    const GridWorld env(load_benchmark_room("hallway"));
    CHECK(oracle_subgoals(env) == SubgoalList{id(env.map(), 9, 8)});
  }
  SUBCASE("nine rooms: twelve doorways") {
    const GridWorld env(load_benchmark_room("nine-rooms"));
    CHECK(oracle_subgoals(env).size() == 12);
  }
}

TEST_CASE("the experience recorder sees what the detection run's learner saw") {
  testing::RecordedTwoRoomsRun run(5);
  const auto& map = run.map;
  const auto& history = run.history;
  ExperienceRecorder& recorder = run.recorder;
  long long steps = 0;
  for (const auto& record : history) steps += record.summary.steps;
  CHECK(static_cast<long long>(recorder.transitions().size()) == steps);
  CHECK(recorder.transitions().front().state == map->start());
  for (const Transition& t : recorder.transitions()) CHECK(recorder.counts().visited(t.next_state));
  double total = 0.0;
  for (StateId s = 0; s < map->num_states(); ++s) total += recorder.counts().out_total(s);
  CHECK(total == static_cast<double>(steps));
}

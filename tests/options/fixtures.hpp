#pragma once
// Shared fixtures of the options tests: tiny maps whose every number can be worked out by hand.

#include <memory>
#include <string>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::options::testing {

/// States 0 (S) 1 2 3 4 (G) in a row; actions 0 up, 1 down (walls), 2 left, 3 right.
inline GridMap corridor_map() { return GridMap::parse("name corridor\n#######\n#S...G#\n#######\n", "<corridor>"); }

/// The corridor without slips: every step is deterministic.
inline GridWorld deterministic_corridor() {
  GridWorldConfig config;
  config.slip = 0.0;
  return GridWorld(corridor_map(), config);
}

/// Three cells, two doorways: 0 S, 1, 2 D, 3, 4 D, 5, 6 G.
inline GridMap doorway_corridor_map() {
  return GridMap::parse("name doorways\n#########\n#S.D.D.G#\n#########\n", "<doorways>");
}

/// A deterministic policy row: all mass on `a`.
inline std::vector<double> one_hot(int num_actions, ActionId a) {
  std::vector<double> row(static_cast<std::size_t>(num_actions), 0.0);
  row[static_cast<std::size_t>(a)] = 1.0;
  return row;
}

/// "to-2": subgoal 2 of the corridor, initiation {0, 1}, policy "right" there.
inline Option corridor_to_two() {
  const StateId init[] = {0, 1};
  Option o = Option::to_subgoal(2, init, 5, 4);
  o.set_policy_row(0, one_hot(4, 3));
  o.set_policy_row(1, one_hot(4, 3));
  return o;
}

/// "east": a custom option, initiation {0, 1, 2, 3}, "right" there (uniform at the goal, where it
/// never acts), beta = (0, 0, 0.5, 0, 1): it may stop half-way, and surely at the goal.
inline Option corridor_east() {
  const StateId init[] = {0, 1, 2, 3};
  std::vector<double> policy;
  for (int s = 0; s < 5; ++s)
    for (int a = 0; a < 4; ++a) policy.push_back(s == 4 ? 0.25 : (a == 3 ? 1.0 : 0.0));
  return Option("east", init, {0.0, 0.0, 0.5, 0.0, 1.0}, policy, 5, 4);
}

/// The corridor's option set: primitives 0..3, then 4 = to-2, 5 = east.
inline OptionSet corridor_options() {
  OptionSet set(5, 4);
  set.add(corridor_to_two());
  set.add(corridor_east());
  return set;
}

/// The hand-computed learner tests' settings: gamma 0.9, constant step size 0.5 and epsilon, option
/// policies fixed.
inline OptionLearnerConfig hand_config(LearnerKind kind, double epsilon) {
  OptionLearnerConfig c;
  c.kind = kind;
  c.sarsa.discount = 0.9;
  c.sarsa.schedule.epsilon0 = epsilon;
  c.sarsa.schedule.epsilon_decay = 0.0;
  c.sarsa.schedule.min_epsilon = 0.0;
  c.sarsa.schedule.learning_rate0 = 0.5;
  c.sarsa.schedule.learning_rate_decay = 0.0;
  c.learn_option_policies = false;
  return c;
}

/// A detection run on the built-in two-rooms map (default SARSA, seed 1) with no source, watched by
/// an ExperienceRecorder: the experience options are built and learned from.
struct RecordedTwoRoomsRun {
  explicit RecordedTwoRoomsRun(int episodes) {
    Sarsa learner(env.num_states(), 4);
    DetectionRunConfig config;
    config.episodes = episodes;
    Rng rng(1);
    TransitionObserver* observers[] = {&recorder};
    history = run_detection(env, learner, {}, config, rng, {{}, observers, {}});
  }
  std::shared_ptr<const GridMap> map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms"));
  GridWorld env{map};
  ExperienceRecorder recorder{map->num_states()};
  std::vector<EpisodeRecord> history;
};

}  // namespace subgoal::options::testing

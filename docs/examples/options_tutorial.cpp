// Tutorial: options from subgoals (docs/options.md).
//   1. detect subgoals and record the agent's experience in one detection run;
//   2. build options from any subgoal list (a source's, or the ground truth);
//   3. learn their policies from the recorded experience, and compare with the planned optimum;
//   4. train an intra-option SARSA agent with them through run_episode;
//   5. export them to JSON and use them from your own agent, SMDP style, with execute_option.
// Everything is seeded: the output is the same on every run.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/options.hpp"
#include "subgoal/study/downstream.hpp"

using namespace subgoal;
using namespace subgoal::options;

namespace {

std::string cells(const GridMap& map, const SubgoalList& list) {
  std::string out;
  for (StateId s : list)
    out += (out.empty() ? "(" : " (") + std::to_string(map.cell(s).row) + "," + std::to_string(map.cell(s).col) + ")";
  return out.empty() ? "-" : out;
}

/// Mean steps per episode of `episodes` episodes of a fresh intra-option SARSA learner over
/// `options`, with the settings of Sutton, Precup & Singh (1999): gamma 0.9, step size 1/8,
/// epsilon 0.1. `values` are the option-policy values to keep learning from.
double train(const GridWorld& env, const OptionSet& options, const OptionPolicyLearner& values, int episodes,
             std::uint64_t seed) {
  OptionLearnerConfig config;  // intra-option SARSA by default
  config.sarsa.discount = 0.9;
  config.sarsa.schedule.learning_rate0 = 0.125;
  config.sarsa.schedule.learning_rate_decay = 0.0;
  config.sarsa.schedule.epsilon0 = 0.1;
  OptionLearner agent(options, config, values);
  Rng rng(seed);
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) total += run_episode(env, agent, rng, env.map().episode_cap()).steps;
  return total / episodes;
}

}  // namespace

int main() {
  // --- 1. One detection run: the free-energy source and an experience recorder watch it. ---
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
  const GridWorld env(map);
  const SourceContext context{map, env.num_actions(), /*seed=*/1};
  FreeEnergySource free_energy(context);
  ExperienceRecorder recorder(env.num_states());
  SubgoalSource* sources[] = {&free_energy};
  TransitionObserver* observers[] = {&recorder};
  Sarsa learner(env.num_states(), env.num_actions());
  DetectionRunConfig detection;  // 50 episodes, the paper's SARSA settings
  Rng rng(1);
  run_detection(env, learner, sources, detection, rng, {.behaviour = {}, .observers = observers, .progress = {}});
  std::printf("four-rooms: %zu transitions recorded, %d edges in the observed graph\n", recorder.transitions().size(),
              recorder.counts().num_arcs());
  std::printf("free-energy subgoals: %s\n", cells(*map, free_energy.subgoals()).c_str());
  const SubgoalList hallways = oracle_subgoals(env);
  std::printf("ground-truth subgoals: %s\n", cells(*map, hallways).c_str());

  // --- 2. Options from a plain subgoal list; the source does not matter. ---
  BuiltOptions built = build_options(hallways, recorder.counts(), map->goal(), env.num_actions());
  for (OptionId o = env.num_actions(); o < built.options.size(); ++o)
    std::printf("  %s: to %s, |I| = %zu\n", built.options[o].name().c_str(),
                cells(*map, {built.options[o].subgoal()}).c_str(), built.options[o].initiation_set().size());

  // --- 3. Policies from the agent's experience (pseudo-reward Q-learning), vs the planned optimum. ---
  OptionSet planned = built.options;
  const auto optimum = plan_option_policies(env, planned);
  learn_option_policies(built.options, recorder.transitions());
  for (OptionId o = env.num_actions(); o < built.options.size(); ++o) {
    const auto achieved = option_policy_values(env, built.options[o]);
    double ratio = 0.0;
    for (StateId s : built.options[o].initiation_set())
      ratio += achieved[static_cast<std::size_t>(s)] /
               optimum[static_cast<std::size_t>(o - env.num_actions())][static_cast<std::size_t>(s)];
    std::printf("  %s: learned policy reaches %.1f%% of the planned value\n", built.options[o].name().c_str(),
                100.0 * ratio / static_cast<double>(built.options[o].initiation_set().size()));
  }

  // --- 4. Intra-option SARSA over primitives + options, through run_episode. ---
  // A transfer task: the same room, the goal moved next to the east hallway, and the sparse
  // reward of Sutton, Precup & Singh (1999): 0 per step, +1 at the goal.
  GridWorldConfig sparse;
  sparse.step_reward = 0.0;
  sparse.goal_reward = 1.0;
  sparse.wall_reward = 0.0;
  const GridWorld transfer(map->with_goal({8, 9}), sparse);
  BuiltOptions for_transfer = build_options(hallways, recorder.counts(), transfer.map().goal(), env.num_actions());
  const OptionPolicyLearner values = learn_option_policies(for_transfer.options, recorder.transitions());
  const OptionSet primitives(env.num_states(), env.num_actions());
  const OptionPolicyLearner no_values(primitives);
  double with_primitives = 0.0, with_options = 0.0;
  for (int seed = 1; seed <= 10; ++seed) {
    with_primitives += train(transfer, primitives, no_values, 50, static_cast<std::uint64_t>(seed)) / 10;
    with_options += train(transfer, for_transfer.options, values, 50, static_cast<std::uint64_t>(seed)) / 10;
  }
  std::printf(
      "transfer to (8,9), 10 seeds x 50 episodes, mean steps per episode: primitives %.1f, with hallway options %.1f\n",
      with_primitives, with_options);

  // --- 5. Export, import, and use the options from your own agent. ---
  save_options("hallway-options.json", built.options, *map);
  const OptionSet loaded = load_options("hallway-options.json", map.get());
  std::printf("reloaded %d options; identical greedy policies: %s\n", loaded.num_extended(),
              options_to_json(loaded, *map) == options_to_json(built.options, *map) ? "yes" : "no");
  // A hand-written SMDP agent: in each state, run the available option whose subgoal is nearest
  // to the goal (Manhattan distance); inside the goal's room no option helps, so walk greedily.
  const Cell goal = map->cell(map->goal());
  auto distance = [&](StateId s) {
    const Cell c = map->cell(s);
    return std::abs(c.row - goal.row) + std::abs(c.col - goal.col);
  };
  Rng agent_rng(7);
  StateId s = env.reset(agent_rng);
  int steps = 0;
  double discounted = 0.0, weight = 1.0;
  const double gamma = 0.99;
  while (steps < 500) {
    OptionId best = no_option;
    for (OptionId o = loaded.num_actions(); o < loaded.size(); ++o)
      if (loaded[o].can_start(s) && distance(loaded[o].subgoal()) < distance(s) &&
          (best == no_option || distance(loaded[o].subgoal()) < distance(loaded[best].subgoal())))
        best = o;
    if (best == no_option) {  // a primitive toward the goal: down or right
      const Cell c = map->cell(s);
      best = c.row < goal.row && !map->is_wall({c.row + 1, c.col}) ? 1 : 3;
    }
    const OptionOutcome out = execute_option(env, loaded[best], s, agent_rng, gamma, 500 - steps);
    discounted += weight * out.discounted_return;
    for (int i = 0; i < out.duration; ++i) weight *= gamma;
    steps += out.duration;
    if (!loaded[best].is_primitive())
      std::printf("  ran %s from %s: %d steps, ended by %s at %s\n", loaded[best].name().c_str(),
                  cells(*map, {s}).c_str(), out.duration,
                  out.ended_by == OptionEnd::option_terminated ? "its termination" : "the episode",
                  cells(*map, {out.next_state}).c_str());
    s = out.next_state;
    if (out.ended_by == OptionEnd::episode_terminated) break;
  }
  std::printf("own agent reached the goal in %d steps, discounted return %.3f\n", steps, discounted);
  return 0;
}

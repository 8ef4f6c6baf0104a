#pragma once
/// \file episode.hpp
/// The one episode loop of the library. Every experiment, test and example runs episodes through
/// `run_episode`; none re-implements it.

#include <concepts>
#include <utility>

#include "subgoal/environment.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// The state type of an environment: what `reset` returns (`StateId` for grid worlds).
template <class Env>
using state_of = decltype(std::declval<const Env&>().reset(std::declval<Rng&>()));

/// An environment the loop can run: `reset(rng)` draws a start state, `step(s, a, rng)` returns a
/// result with `next_state`, `reward` and `terminated`. Tabular and continuous rooms both qualify.
template <class E>
concept EpisodicEnvironment = requires(const E& env, Rng& rng, const state_of<E>& s, ActionId a) {
  { env.step(s, a, rng).next_state } -> std::convertible_to<state_of<E>>;
  { env.step(s, a, rng).reward } -> std::convertible_to<double>;
  { env.step(s, a, rng).terminated } -> std::convertible_to<bool>;
};

/// A learner the loop can drive. `act` picks the action for a state (the loop calls it for s'
/// before `learn`, so SARSA-style learners update toward the action they will really take);
/// `learn(t, next_action)` gets `no_action` when `t.terminated`.
template <class L, class State = StateId>
concept EpisodeLearner = requires(L& learner, const BasicTransition<State>& t, const State& s, ActionId a, Rng& rng) {
  {learner.begin_episode(s)};
  { learner.act(s, rng) } -> std::convertible_to<ActionId>;
  {learner.learn(t, a)};
  {learner.end_episode()};
};

/// What the loop reports about a finished episode.
struct EpisodeSummary {
  int steps = 0;
  double total_reward = 0.0;  ///< undiscounted return
  bool terminated = false;    ///< reached a terminal state (the goal)
  bool truncated = false;     ///< stopped by the step limit
};

/// An observer of the loop: sources, metric collectors, recorders. Each hook sees the learner
/// after its update for that step.
template <class O, class L, class State = StateId>
concept EpisodeObserver = requires(O& o, const L& learner, const BasicTransition<State>& t, const State& s,
                                   const EpisodeSummary& summary) {
  {o.on_episode_begin(s, learner)};
  {o.on_step(t, learner)};
  {o.on_episode_end(summary, learner)};
};

/// Runs one episode of at most `max_steps` steps (`max_steps >= 1`) - the one episode loop of the
/// library, for every environment and learner.
/// Order per step (docs/specification.md, "Model changes"): choose a; step to s'; choose a' unless s' is
/// terminal; learner update; observers. The first state is reported to observers before any step.
/// The last allowed step is reported as `truncated` unless it terminated.
template <EpisodicEnvironment Env, class Learner, class... Observers>
requires EpisodeLearner<Learner, state_of<Env>> &&
    (EpisodeObserver<Observers, Learner, state_of<Env>>&&...)EpisodeSummary
    run_episode(const Env& env, Learner& learner, Rng& rng, int max_steps, Observers&... observers) {
  using State = state_of<Env>;
  EpisodeSummary summary;
  State s = env.reset(rng);
  learner.begin_episode(s);
  (observers.on_episode_begin(s, static_cast<const Learner&>(learner)), ...);
  ActionId a = learner.act(s, rng);
  for (int t = 0; t < max_steps; ++t) {
    const auto step = env.step(s, a, rng);
    const BasicTransition<State> tr{
        s, a, step.reward, step.next_state, step.terminated, !step.terminated && t + 1 == max_steps};
    const ActionId next_action = tr.terminated ? no_action : learner.act(tr.next_state, rng);
    learner.learn(tr, next_action);
    (observers.on_step(tr, static_cast<const Learner&>(learner)), ...);
    summary.steps = t + 1;
    summary.total_reward += tr.reward;
    if (tr.terminated || tr.truncated) {
      summary.terminated = tr.terminated;
      summary.truncated = tr.truncated;
      break;
    }
    s = tr.next_state;
    a = next_action;
  }
  learner.end_episode();
  (observers.on_episode_end(summary, static_cast<const Learner&>(learner)), ...);
  return summary;
}

}  // namespace subgoal

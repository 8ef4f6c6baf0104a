#pragma once
/// \file environment.hpp
/// The concepts that environments and models satisfy. Environments are plain concrete types: the
/// episode loop and the learners are templates over them, with no virtual call per step.

#include <concepts>
#include <vector>

#include "subgoal/random.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// A tabular environment with stateless dynamics: the loop owns the current state.
/// `reset` draws a start state; `step(s, a, rng)` samples one transition. The time limit is not the
/// environment's business (the loop applies it and reports `truncated`).
template <class E>
concept TabularEnvironment = requires(const E& env, Rng& rng, StateId s, ActionId a) {
  { env.num_states() } -> std::convertible_to<int>;
  { env.num_actions() } -> std::convertible_to<int>;
  { env.reset(rng) } -> std::same_as<StateId>;
  { env.step(s, a, rng) } -> std::same_as<StepResult>;
};

/// Adds probability `p` of outcome `r` to an outcome list, merged with an equal outcome (same next
/// state, reward and termination) when there is one; nothing for `p <= 0`. The models' `outcomes`.
inline void add_outcome(std::vector<Outcome>& out, const StepResult& r, double p) {
  if (p <= 0.0) return;
  for (Outcome& o : out)
    if (o.next_state == r.next_state && o.reward == r.reward && o.terminated == r.terminated) {
      o.probability += p;
      return;
    }
  out.push_back({p, r.next_state, r.reward, r.terminated});
}

/// A tabular model: exact outcome distributions, like Gymnasium's `P[s][a]`.
template <class E>
concept TabularModel = TabularEnvironment<E> && requires(const E& env, StateId s, ActionId a) {
  { env.outcomes(s, a) } -> std::same_as<std::vector<Outcome>>;
};

}  // namespace subgoal

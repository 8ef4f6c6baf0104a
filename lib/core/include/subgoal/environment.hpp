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

/// A tabular model: exact outcome distributions, like Gymnasium's `P[s][a]`.
template <class E>
concept TabularModel = TabularEnvironment<E> && requires(const E& env, StateId s, ActionId a) {
  { env.outcomes(s, a) } -> std::same_as<std::vector<Outcome>>;
};

}  // namespace subgoal

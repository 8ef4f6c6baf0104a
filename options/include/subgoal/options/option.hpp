#pragma once
/// \file option.hpp
/// Options (Sutton, Precup & Singh 1999): an initiation set I, a policy pi(a|s) over primitive
/// actions and a termination probability beta(s). Primitive actions are one-step options, so a
/// learner sees one option space (`OptionSet`: the primitives first, then the subgoal options).

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "subgoal/environment.hpp"
#include "subgoal/random.hpp"
#include "subgoal/types.hpp"

namespace subgoal::options {

/// Index of an option in an `OptionSet`: 0..num_actions-1 are the primitives (option a executes
/// action a), the subgoal options follow.
using OptionId = int;

/// "No option": the value of `OptionLearner::current_option()` between episodes.
inline constexpr OptionId no_option = -1;

/// An option: initiation set, policy and termination condition.
///
/// Invariants (checked by the constructor, which throws ConfigError): every policy row is a
/// probability distribution over `num_actions` actions (entries >= 0 summing to 1 within 1e-9),
/// every beta(s) lies in [0, 1], and the sizes agree with `num_states` and `num_actions`.
/// Random draws (termination, policy) come from the caller's generator and are made only when the
/// outcome is uncertain, so deterministic options consume no random numbers.
class Option {
 public:
  /// The one-step option of primitive action `action`: available everywhere, always picks
  /// `action`, terminates after one step (beta = 1 everywhere).
  /// Throws ConfigError unless 0 <= action < num_actions and num_states >= 1.
  static Option primitive(ActionId action, int num_states, int num_actions);

  /// An option that drives the agent to `subgoal`: initiation set `initiation` (the subgoal
  /// itself is removed if present), beta = 1 at the subgoal and outside the initiation set,
  /// beta = 0 inside it; the policy starts uniform over all actions (set it with
  /// `set_greedy_policy`, `OptionPolicyLearner` or `plan_option_policies`).
  /// Named "subgoal-<id>". Throws ConfigError for ids outside [0, num_states).
  static Option to_subgoal(StateId subgoal, std::span<const StateId> initiation, int num_states, int num_actions);

  /// Full control: `initiation` holds the initiation states (any order, duplicates ignored),
  /// `termination` beta(s) for every state, `policy` a row-major num_states x num_actions table
  /// of pi(a|s). `subgoal` is the option's target state or -1. Throws ConfigError on a size
  /// mismatch, an id out of range, a beta outside [0, 1] or a row that is not a distribution.
  Option(std::string name, std::span<const StateId> initiation, std::vector<double> termination,
         std::vector<double> policy, int num_states, int num_actions, StateId subgoal = -1);

  /// "action-<a>" for primitives, "subgoal-<id>" for `to_subgoal`, or the given name.
  const std::string& name() const noexcept { return name_; }
  int num_states() const noexcept { return num_states_; }
  int num_actions() const noexcept { return num_actions_; }
  /// True for the one-step option of a primitive action.
  bool is_primitive() const noexcept { return primitive_ >= 0; }
  /// The primitive action of a one-step option, else -1.
  ActionId primitive_action() const noexcept { return primitive_; }
  /// The subgoal the option drives to, or -1 (primitives, custom options without one).
  StateId subgoal() const noexcept { return subgoal_; }

  /// s is in the initiation set I. O(1). Precondition: 0 <= s < num_states().
  bool can_start(StateId s) const noexcept { return initiation_mask_[static_cast<std::size_t>(s)] != 0; }
  /// The initiation set, sorted ascending.
  const std::vector<StateId>& initiation_set() const noexcept { return initiation_; }
  /// beta(s), in [0, 1]. Precondition: 0 <= s < num_states().
  double termination(StateId s) const noexcept { return termination_[static_cast<std::size_t>(s)]; }
  /// The whole termination vector, one beta per state.
  const std::vector<double>& termination_probabilities() const noexcept { return termination_; }
  /// Draws whether the option terminates on arriving in s: true when beta(s) = 1, false when
  /// beta(s) = 0, else `rng.uniform() < beta(s)` (one draw only in that case).
  bool terminates(StateId s, Rng& rng) const noexcept;

  /// pi(a|s). Preconditions: valid s and a.
  double probability(StateId s, ActionId a) const noexcept {
    return policy_[static_cast<std::size_t>(s * num_actions_ + a)];
  }
  /// pi(.|s) as a span of num_actions() probabilities.
  std::span<const double> policy_row(StateId s) const noexcept {
    return {policy_.data() + s * num_actions_, static_cast<std::size_t>(num_actions_)};
  }
  /// Draws an action from pi(.|s): when one action has all the mass no random number is used;
  /// otherwise `u = rng.uniform()` and the inverse CDF in action order.
  ActionId act(StateId s, Rng& rng) const noexcept;
  /// Intra-option consistency (Sutton, Precup & Singh 1999, section 5): the option could have
  /// taken `a` in s, i.e. s is in I and pi(a|s) > 0. For a greedy policy with ties every tied
  /// action is consistent.
  bool consistent(StateId s, ActionId a) const noexcept { return can_start(s) && probability(s, a) > 0.0; }
  /// The actions with the largest pi(a|s) (the greedy action set), ascending.
  std::vector<ActionId> greedy_actions(StateId s) const;

  /// Replaces pi(.|s) by `row` (a distribution; throws ConfigError otherwise).
  void set_policy_row(StateId s, std::span<const double> row);
  /// Makes pi(.|s) uniform over the actions whose `values` are within `tolerance` of the largest
  /// (the greedy policy, ties split evenly). `values` has num_actions() entries.
  void set_greedy_policy(StateId s, std::span<const double> values, double tolerance = 0.0);

  friend bool operator==(const Option&, const Option&) = default;

 private:
  Option() = default;
  std::string name_;
  int num_states_ = 0;
  int num_actions_ = 0;
  ActionId primitive_ = -1;
  StateId subgoal_ = -1;
  std::vector<StateId> initiation_;
  std::vector<unsigned char> initiation_mask_;
  std::vector<double> termination_;
  std::vector<double> policy_;
};

/// The option space a learner chooses from: the `num_actions` primitive options (option a is
/// action a), then the subgoal options in the order they were added.
class OptionSet {
 public:
  /// The primitives only. Throws ConfigError unless num_states >= 1 and 1 <= num_actions <= 16.
  OptionSet(int num_states, int num_actions);

  /// Appends an option; throws ConfigError when its sizes differ from the set's or it is a
  /// primitive. Returns its id.
  OptionId add(Option option);

  /// States of the environment the set was built for.
  int num_states() const noexcept { return num_states_; }
  /// Primitive actions (= the number of primitive options, which come first).
  int num_actions() const noexcept { return num_actions_; }
  /// Number of options, primitives included.
  int size() const noexcept { return static_cast<int>(options_.size()); }
  /// Number of options that are not primitives.
  int num_extended() const noexcept { return size() - num_actions_; }
  /// Option `o`. Precondition: 0 <= o < size().
  const Option& operator[](OptionId o) const noexcept { return options_[static_cast<std::size_t>(o)]; }
  /// Mutable access (to set policies); initiation sets and termination cannot change.
  Option& operator[](OptionId o) noexcept { return options_[static_cast<std::size_t>(o)]; }
  /// All options, primitives first.
  const std::vector<Option>& all() const noexcept { return options_; }
  /// The options whose initiation set contains s, ascending (the primitives always are).
  /// Replaces the contents of `out`. O(size()).
  void available(StateId s, std::vector<OptionId>& out) const;

  friend bool operator==(const OptionSet&, const OptionSet&) = default;

 private:
  int num_states_;
  int num_actions_;
  std::vector<Option> options_;
};

/// How an option's execution ended (the three endings of docs/design.md).
enum class OptionEnd : std::uint8_t {
  option_terminated,   ///< beta fired: the option's own termination
  episode_terminated,  ///< the task ended (goal reached): do not bootstrap
  step_limit,          ///< the caller's step budget ran out: bootstrap
};

/// The result of running an option to its end: what an SMDP update needs.
struct OptionOutcome {
  StateId next_state = 0;        ///< where the option left the agent
  double discounted_return = 0;  ///< sum_{i<k} gamma^i r_i
  int duration = 0;              ///< k, the number of primitive steps taken (>= 1)
  OptionEnd ended_by = OptionEnd::option_terminated;
};

/// Runs `option` from s until it terminates, the task terminates, or `max_steps` primitive steps
/// were taken, for agents that manage options themselves (SMDP style). Per step the draws are:
/// the policy draw (`option.act`), the environment's step, then, unless the task terminated, the
/// termination draw (`option.terminates`). Precedence when several endings coincide:
/// episode_terminated, then option_terminated, then step_limit.
/// Preconditions (checked, std::invalid_argument): option.can_start(s), max_steps >= 1,
/// discount in [0, 1]. Complexity O(duration).
template <TabularEnvironment Env>
OptionOutcome execute_option(const Env& env, const Option& option, StateId s, Rng& rng, double discount, int max_steps);

template <TabularEnvironment Env>
OptionOutcome execute_option(const Env& env, const Option& option, StateId s, Rng& rng, double discount,
                             int max_steps) {
  if (s < 0 || s >= option.num_states() || !option.can_start(s))
    throw std::invalid_argument("execute_option: the option cannot start in state " + std::to_string(s));
  if (max_steps < 1) throw std::invalid_argument("execute_option: max_steps must be >= 1");
  if (!(discount >= 0.0 && discount <= 1.0)) throw std::invalid_argument("execute_option: discount outside [0, 1]");
  OptionOutcome outcome;
  double weight = 1.0;  // gamma^k
  for (;;) {
    const ActionId a = option.act(s, rng);
    const StepResult step = env.step(s, a, rng);
    outcome.discounted_return += weight * step.reward;
    weight *= discount;
    ++outcome.duration;
    s = step.next_state;
    outcome.next_state = s;
    if (step.terminated) {
      outcome.ended_by = OptionEnd::episode_terminated;
      return outcome;
    }
    if (option.terminates(s, rng)) {
      outcome.ended_by = OptionEnd::option_terminated;
      return outcome;
    }
    if (outcome.duration >= max_steps) {
      outcome.ended_by = OptionEnd::step_limit;
      return outcome;
    }
  }
}

}  // namespace subgoal::options

#pragma once
/// \file option_policy.hpp
/// Policies of subgoal options, from a pseudo-reward for reaching the subgoal: learned from the
/// agent's experience (Q-learning), or planned exactly from the model (value iteration) as an
/// upper bound on what learning can give.
///
/// The pseudo-reward task of an option o with subgoal g and initiation set I: from s in I, taking
/// a and arriving in s', the option earns 1 and stops when s' = g; earns 0 and stops when s' is
/// outside I or the task terminated elsewhere; otherwise earns 0 and continues, discounted by
/// gamma_o. Its value is therefore E[gamma_o^(k-1) 1{the subgoal is reached at step k}]: the
/// greedy policy reaches the subgoal fast and with high probability, and leaving the initiation
/// set is the worst outcome. It is independent of the task's reward, so options carry over to
/// other goals in the same room.

#include <algorithm>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

#include "subgoal/environment.hpp"
#include "subgoal/error.hpp"
#include "subgoal/options/option.hpp"

namespace subgoal::options {

/// Where subgoal-option policies come from.
enum class PolicyMode {
  learned,  ///< pseudo-reward Q-learning from the logged experience of one task
  /// Value iteration on the task's model: the exact pseudo-reward optimum *for that task*. The
  /// task's goal ends every episode, so arriving there is worth 0 to the option and the planned
  /// policy steers around the goal on its way to the subgoal.
  planned,
  /// Value iteration on the map's dynamics alone (`TaskIndependentModel`: the goal is an ordinary
  /// cell): the shortest way to the subgoal whatever the task, the same policy for every goal of
  /// the map (Sutton, Precup & Singh's hand-given hallway policies). The default for options
  /// handed to other agents (docs/options.md, "Policies").
  task_independent,
};
/// "learned", "planned" or "task-independent"; throws ConfigError("option-policy", ...) otherwise.
PolicyMode parse_policy_mode(std::string_view name);
std::string_view policy_mode_name(PolicyMode mode) noexcept;

/// Settings of the pseudo-reward problem and its learner. Defaults: gamma_o = 0.95, a constant
/// step size 0.1 and 10 passes over recorded experience when policies are learned offline from a
/// detection run. Measured on 50-episode detection runs (seeds 1-3) of two-rooms and four-rooms,
/// the learned doorway policies then reach 93-99% of the planned value
/// (`option_policy_values` / `plan_option_policies`, averaged over the initiation set); step
/// sizes 0.3-0.5 or a single pass give 72-95%.
struct OptionPolicyConfig {
  double discount = 0.95;      ///< gamma_o, in (0, 1)
  double learning_rate = 0.1;  ///< constant Q-learning step size, in (0, 1]
  int replay_passes = 10;      ///< passes of `learn_option_policies` over a transition log, in [1, 1000]
  /// Throws ConfigError naming the parameter and its range.
  void validate() const;
};

/// Pseudo-reward Q-learning for the subgoal options of a set (primitives have fixed policies).
/// Every option whose initiation set contains t.state learns from each transition t, whichever
/// option the agent was executing (off-policy, as intra-option learning allows), and its policy
/// row at t.state becomes greedy in its values (ties split evenly).
/// Values start at 0, so an unexplored option's policy is uniform.
///
/// Wall bumps. A bump (s' = s) bootstraps on the option's own value at s, so with few samples of
/// the move that makes progress its noisy estimate can lie above that move's, and the greedy
/// policy then keeps bumping (at slip 0 forever: the hallway (10,6) of four-rooms after a
/// 50-episode detection run at slip 0.33). The learner therefore counts, per (s, a), the observed
/// outcomes that stayed at s and those that moved; an action whose outcomes mostly stayed is
/// left out of the greedy set at s whenever another action there mostly moved and has a positive
/// value (the experience shows a move that makes progress).
class OptionPolicyLearner {
 public:
  /// Tables for every subgoal option of `options` (sizes only; the options are not kept).
  explicit OptionPolicyLearner(const OptionSet& options, OptionPolicyConfig config = {});

  /// One Q-learning update per option that can start in t.state:
  /// `Q_o(s,a) += lr (r~ + gamma_o [continues] max_a' Q_o(s',a') - Q_o(s,a))`, then
  /// pi_o(.|s) = greedy(Q_o(s,.)). O(|options| A). Precondition: `options` has the layout this
  /// learner was built for (checked by assertion).
  void learn(const Transition& t, OptionSet& options) noexcept;
  /// Q_o(s, a) of subgoal option `option` (an OptionSet id >= num_actions).
  double q(OptionId option, StateId s, ActionId a) const noexcept;
  const OptionPolicyConfig& config() const noexcept { return config_; }
  /// True when this learner's tables fit `options` (same sizes, same subgoals in the same order).
  bool fits(const OptionSet& options) const noexcept;

 private:
  OptionPolicyConfig config_;
  int num_states_;
  int num_actions_;
  int first_;  // id of the first subgoal option
  std::vector<StateId> subgoals_;
  std::vector<std::vector<double>> q_;  // per subgoal option, num_states x num_actions
  std::vector<int> stayed_;             // num_states x num_actions: observed outcomes with s' = s
  std::vector<int> moved_;              // num_states x num_actions: observed outcomes with s' != s
  std::vector<double> scratch_;         // one row of values without the bumps
};

/// A model's dynamics without its task: the same states, actions and outcome distributions with
/// every `terminated` flag cleared, so that no cell ends an episode. Planning option policies on it
/// (`plan_option_policies(TaskIndependentModel(env), ...)`) gives policies that do not know where
/// the task's goal is. Satisfies TabularModel; `step` is the model's step with the flag cleared.
template <TabularModel Model>
class TaskIndependentModel {
 public:
  explicit TaskIndependentModel(const Model& model) : model_(model) {}
  int num_states() const { return model_.num_states(); }
  int num_actions() const { return model_.num_actions(); }
  StateId reset(Rng& rng) const { return model_.reset(rng); }
  StepResult step(StateId s, ActionId a, Rng& rng) const {
    StepResult r = model_.step(s, a, rng);
    r.terminated = false;
    return r;
  }
  std::vector<Outcome> outcomes(StateId s, ActionId a) const {
    std::vector<Outcome> out = model_.outcomes(s, a);
    for (Outcome& o : out) o.terminated = false;
    return out;
  }

 private:
  const Model& model_;
};

/// Probability that an option, started in s, reaches its subgoal before it leaves its initiation
/// set or the task ends (exact: the absorbing chain of the option's own policy on `model`,
/// iterated from 0 until the largest change is below `tolerance` or 100000 sweeps; a policy that
/// loops forever gets 0). One entry per state, 0 outside the initiation set.
template <TabularModel Model>
std::vector<double> option_reach_probabilities(const Model& model, const Option& option, double tolerance = 1e-12) {
  if (model.num_states() != option.num_states() || model.num_actions() != option.num_actions())
    throw ConfigError("options", "the option was built for another environment");
  const int na = option.num_actions();
  const StateId g = option.subgoal();
  std::vector<double> p(static_cast<std::size_t>(option.num_states()), 0.0);
  std::vector<std::vector<Outcome>> outcomes(static_cast<std::size_t>(option.num_states() * na));
  for (StateId s : option.initiation_set())
    for (ActionId a = 0; a < na; ++a)
      if (option.probability(s, a) > 0.0) outcomes[static_cast<std::size_t>(s * na + a)] = model.outcomes(s, a);
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double change = 0.0;
    for (StateId s : option.initiation_set()) {
      if (s == g) continue;
      double total = 0.0;
      for (ActionId a = 0; a < na; ++a) {
        const double pa = option.probability(s, a);
        if (pa <= 0.0) continue;
        for (const Outcome& out : outcomes[static_cast<std::size_t>(s * na + a)]) {
          if (out.next_state == g)
            total += pa * out.probability;
          else if (!out.terminated && option.can_start(out.next_state) && option.termination(out.next_state) < 1.0)
            total += pa * out.probability * p[static_cast<std::size_t>(out.next_state)];
        }
      }
      change = std::max(change, std::abs(total - p[static_cast<std::size_t>(s)]));
      p[static_cast<std::size_t>(s)] = total;
    }
    if (change < tolerance) break;
  }
  return p;
}

/// The reach rate of an option: the mean of `option_reach_probabilities` over the starts of its
/// initiation set (the subgoal itself excluded, and the model's terminal states when it can tell
/// them, `is_terminal(s)`: no option starts where the episode has ended; a task-independent option
/// may hold the task's goal in its initiation set), i.e. the expected share of starts that end at
/// the subgoal. 1 for an option without such a start.
template <TabularModel Model>
double option_reach_rate(const Model& model, const Option& option) {
  const std::vector<double> p = option_reach_probabilities(model, option);
  double total = 0.0;
  int starts = 0;
  for (StateId s : option.initiation_set()) {
    if (s == option.subgoal()) continue;
    if constexpr (requires { model.is_terminal(s); })
      if (model.is_terminal(s)) continue;
    total += p[static_cast<std::size_t>(s)];
    ++starts;
  }
  return starts == 0 ? 1.0 : total / static_cast<double>(starts);
}

/// Learns the subgoal options' policies offline from a transition log (e.g.
/// `ExperienceRecorder::transitions()` of a detection run): `config.replay_passes` passes of
/// `OptionPolicyLearner::learn`, in log order. Returns the learner (its values) for inspection.
OptionPolicyLearner learn_option_policies(OptionSet& options, std::span<const Transition> log,
                                          const OptionPolicyConfig& config = {});

/// Plans every subgoal option's policy exactly on a tabular model: value iteration on the
/// pseudo-reward problem above, over `model.outcomes(s, a)`, until the largest change is below
/// `tolerance` (or 100000 sweeps), then the greedy policy (actions within 1e-9 of the best share
/// the mass). Returns the value V_o(s) = max_a Q_o(s, a) of each subgoal option (in set order,
/// num_states entries each; 0 outside the initiation set).
/// Throws ConfigError when the model's sizes differ from the set's. Complexity per sweep
/// O(|I| A |outcomes|) per option.
template <TabularModel Model>
std::vector<std::vector<double>> plan_option_policies(const Model& model, OptionSet& options,
                                                      const OptionPolicyConfig& config = {}, double tolerance = 1e-12) {
  config.validate();
  if (model.num_states() != options.num_states() || model.num_actions() != options.num_actions())
    throw ConfigError("options", "the option set was built for another environment");
  const int n = options.num_states();
  const int na = options.num_actions();
  const double gamma = config.discount;
  std::vector<std::vector<Outcome>> outcomes(static_cast<std::size_t>(n * na));
  for (StateId s = 0; s < n; ++s)
    for (ActionId a = 0; a < na; ++a) outcomes[static_cast<std::size_t>(s * na + a)] = model.outcomes(s, a);
  std::vector<std::vector<double>> values;
  std::vector<double> q(static_cast<std::size_t>(na));
  for (OptionId o = na; o < options.size(); ++o) {
    Option& option = options[o];
    const StateId g = option.subgoal();
    const std::vector<StateId>& init = option.initiation_set();
    std::vector<double> v(static_cast<std::size_t>(n), 0.0);
    // The value of arriving in s': 1 at the subgoal, gamma_o V(s') inside I, 0 elsewhere.
    auto backup = [&](StateId s, ActionId a) {
      double total = 0.0;
      for (const Outcome& out : outcomes[static_cast<std::size_t>(s * na + a)]) {
        if (out.next_state == g)
          total += out.probability;
        else if (!out.terminated && option.can_start(out.next_state))
          total += out.probability * gamma * v[static_cast<std::size_t>(out.next_state)];
      }
      return total;
    };
    for (int sweep = 0; sweep < 100000; ++sweep) {
      double change = 0.0;
      for (StateId s : init) {  // Gauss-Seidel sweep in state order
        double best = 0.0;
        for (ActionId a = 0; a < na; ++a) best = std::max(best, backup(s, a));
        change = std::max(change, std::abs(best - v[static_cast<std::size_t>(s)]));
        v[static_cast<std::size_t>(s)] = best;
      }
      if (change < tolerance) break;
    }
    for (StateId s : init) {
      for (ActionId a = 0; a < na; ++a) q[static_cast<std::size_t>(a)] = backup(s, a);
      option.set_greedy_policy(s, q, 1e-9);
    }
    values.push_back(std::move(v));
  }
  return values;
}

/// The value of an option's own policy on the pseudo-reward problem above (exact policy evaluation
/// on the model, iterated until the largest change is below `tolerance` or 100000 sweeps):
/// `V(s) = sum_a pi(a|s) sum_{s'} p(s'|s,a) [1{s' = g} + 1{s' in I, s' != g, not terminal} gamma_o V(s')]`
/// for s in I, 0 elsewhere. Compare with `plan_option_policies` to see how close a learned or
/// imported policy is to the optimum. Throws ConfigError when the sizes differ.
template <TabularModel Model>
std::vector<double> option_policy_values(const Model& model, const Option& option,
                                         const OptionPolicyConfig& config = {}, double tolerance = 1e-12) {
  config.validate();
  if (model.num_states() != option.num_states() || model.num_actions() != option.num_actions())
    throw ConfigError("options", "the option was built for another environment");
  const int na = option.num_actions();
  const double gamma = config.discount;
  const StateId g = option.subgoal();
  std::vector<double> v(static_cast<std::size_t>(option.num_states()), 0.0);
  std::vector<std::vector<Outcome>> outcomes(static_cast<std::size_t>(option.num_states() * na));
  for (StateId s : option.initiation_set())
    for (ActionId a = 0; a < na; ++a)
      if (option.probability(s, a) > 0.0) outcomes[static_cast<std::size_t>(s * na + a)] = model.outcomes(s, a);
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double change = 0.0;
    for (StateId s : option.initiation_set()) {
      double total = 0.0;
      for (ActionId a = 0; a < na; ++a) {
        const double p = option.probability(s, a);
        if (p <= 0.0) continue;
        for (const Outcome& out : outcomes[static_cast<std::size_t>(s * na + a)]) {
          if (out.next_state == g)
            total += p * out.probability;
          else if (!out.terminated && option.can_start(out.next_state))
            total += p * out.probability * gamma * v[static_cast<std::size_t>(out.next_state)];
        }
      }
      change = std::max(change, std::abs(total - v[static_cast<std::size_t>(s)]));
      v[static_cast<std::size_t>(s)] = total;
    }
    if (change < tolerance) break;
  }
  return v;
}

}  // namespace subgoal::options

#include "subgoal/options/option_policy.hpp"

#include <algorithm>
#include <cassert>

#include <fmt/format.h>

namespace subgoal::options {

PolicyMode parse_policy_mode(std::string_view name) {
  if (name == "learned") return PolicyMode::learned;
  if (name == "planned") return PolicyMode::planned;
  if (name == "task-independent") return PolicyMode::task_independent;
  throw ConfigError("option-policy",
                    fmt::format("unknown mode '{}' (allowed: task-independent, planned, learned)", name));
}

std::string_view policy_mode_name(PolicyMode mode) noexcept {
  switch (mode) {
    case PolicyMode::learned:
      return "learned";
    case PolicyMode::planned:
      return "planned";
    case PolicyMode::task_independent:
      break;
  }
  return "task-independent";
}

void OptionPolicyConfig::validate() const {
  if (!(discount > 0.0 && discount < 1.0))
    throw ConfigError("option-discount", fmt::format("{} is outside (0, 1)", discount));
  if (!(learning_rate > 0.0 && learning_rate <= 1.0))
    throw ConfigError("option-learning-rate", fmt::format("{} is outside (0, 1]", learning_rate));
  if (replay_passes < 1 || replay_passes > 1000)
    throw ConfigError("replay-passes", fmt::format("{} is outside [1, 1000]", replay_passes));
}

OptionPolicyLearner::OptionPolicyLearner(const OptionSet& options, OptionPolicyConfig config)
    : config_(config),
      num_states_(options.num_states()),
      num_actions_(options.num_actions()),
      first_(options.num_actions()) {
  config_.validate();
  for (OptionId o = first_; o < options.size(); ++o) {
    subgoals_.push_back(options[o].subgoal());
    q_.emplace_back(static_cast<std::size_t>(num_states_ * num_actions_), 0.0);
  }
  stayed_.assign(static_cast<std::size_t>(num_states_ * num_actions_), 0);
  moved_.assign(static_cast<std::size_t>(num_states_ * num_actions_), 0);
  scratch_.assign(static_cast<std::size_t>(num_actions_), 0.0);
}

void OptionPolicyLearner::learn(const Transition& t, OptionSet& options) noexcept {
  assert(options.size() - first_ == static_cast<int>(q_.size()));
  const double gamma = config_.discount;
  const double lr = config_.learning_rate;
  const std::size_t na = static_cast<std::size_t>(num_actions_);
  const std::size_t base = static_cast<std::size_t>(t.state) * na;
  (t.next_state == t.state ? stayed_ : moved_)[base + static_cast<std::size_t>(t.action)] += 1;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    Option& option = options[first_ + static_cast<int>(i)];
    if (!option.can_start(t.state)) continue;
    std::vector<double>& q = q_[i];
    // Pseudo-reward r~: 1 on reaching the subgoal (the option stops); 0 and stop on leaving I
    // or when the task ended elsewhere; 0 and continue (bootstrap) inside I.
    double target = 0.0;
    if (t.next_state == subgoals_[i]) {
      target = 1.0;
    } else if (!t.terminated && option.can_start(t.next_state)) {
      const double* next = q.data() + static_cast<std::size_t>(t.next_state) * na;
      target = gamma * *std::max_element(next, next + na);
    }
    double* row = q.data() + static_cast<std::size_t>(t.state) * na;
    row[t.action] += lr * (target - row[t.action]);
    // Leave out the bumps when the experience at s shows a move that makes progress (see the
    // class comment); bumps stay candidates when nothing better was seen.
    bool progress = false;
    for (std::size_t a = 0; a < na; ++a)
      if (moved_[base + a] > stayed_[base + a] && row[a] > 0.0) progress = true;
    if (!progress) {
      option.set_greedy_policy(t.state, {row, na});
      continue;
    }
    for (std::size_t a = 0; a < na; ++a)
      scratch_[a] = stayed_[base + a] >= moved_[base + a] && stayed_[base + a] > 0 ? -1.0 : row[a];
    option.set_greedy_policy(t.state, scratch_);
  }
}

double OptionPolicyLearner::q(OptionId option, StateId s, ActionId a) const noexcept {
  assert(option >= first_ && option - first_ < static_cast<int>(q_.size()));
  return q_[static_cast<std::size_t>(option - first_)][static_cast<std::size_t>(s * num_actions_ + a)];
}

bool OptionPolicyLearner::fits(const OptionSet& options) const noexcept {
  if (options.num_states() != num_states_ || options.num_actions() != num_actions_ ||
      options.size() - first_ != static_cast<int>(subgoals_.size()))
    return false;
  for (std::size_t i = 0; i < subgoals_.size(); ++i)
    if (options[first_ + static_cast<int>(i)].subgoal() != subgoals_[i]) return false;
  return true;
}

OptionPolicyLearner learn_option_policies(OptionSet& options, std::span<const Transition> log,
                                          const OptionPolicyConfig& config) {
  OptionPolicyLearner learner(options, config);
  for (int pass = 0; pass < config.replay_passes; ++pass)
    for (const Transition& t : log) learner.learn(t, options);
  return learner;
}

}  // namespace subgoal::options

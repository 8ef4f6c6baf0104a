#include "subgoal/options/option.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal::options {
namespace {

void check_sizes(int num_states, int num_actions) {
  if (num_states < 1) throw ConfigError("num-states", fmt::format("{} must be at least 1", num_states));
  if (num_actions < 1 || num_actions > 16)
    throw ConfigError("num-actions", fmt::format("{} is outside [1, 16]", num_actions));
}

void check_row(std::span<const double> row, int num_actions, const std::string& where) {
  if (static_cast<int>(row.size()) != num_actions)
    throw ConfigError("policy", fmt::format("{}: {} probabilities for {} actions", where, row.size(), num_actions));
  double total = 0.0;
  for (double p : row) {
    if (!(p >= 0.0 && p <= 1.0))
      throw ConfigError("policy", fmt::format("{}: probability {} outside [0, 1]", where, p));
    total += p;
  }
  if (std::abs(total - 1.0) > 1e-9)
    throw ConfigError("policy", fmt::format("{}: probabilities sum to {}, not 1", where, total));
}

}  // namespace

Option::Option(std::string name, std::span<const StateId> initiation, std::vector<double> termination,
               std::vector<double> policy, int num_states, int num_actions, StateId subgoal)
    : name_(std::move(name)),
      num_states_(num_states),
      num_actions_(num_actions),
      subgoal_(subgoal),
      termination_(std::move(termination)),
      policy_(std::move(policy)) {
  check_sizes(num_states, num_actions);
  if (subgoal < -1 || subgoal >= num_states)
    throw ConfigError("subgoal", fmt::format("{} is outside [0, {}) (or -1 for none)", subgoal, num_states));
  initiation_mask_.assign(static_cast<std::size_t>(num_states), 0);
  for (StateId s : initiation) {
    if (s < 0 || s >= num_states)
      throw ConfigError("initiation", fmt::format("state {} is outside [0, {})", s, num_states));
    initiation_mask_[static_cast<std::size_t>(s)] = 1;
  }
  for (StateId s = 0; s < num_states; ++s)
    if (initiation_mask_[static_cast<std::size_t>(s)]) initiation_.push_back(s);
  if (static_cast<int>(termination_.size()) != num_states)
    throw ConfigError("termination", fmt::format("{} values for {} states", termination_.size(), num_states));
  for (double beta : termination_)
    if (!(beta >= 0.0 && beta <= 1.0)) throw ConfigError("termination", fmt::format("beta {} outside [0, 1]", beta));
  if (static_cast<long long>(policy_.size()) != static_cast<long long>(num_states) * num_actions)
    throw ConfigError("policy",
                      fmt::format("{} entries for {} states x {} actions", policy_.size(), num_states, num_actions));
  for (StateId s = 0; s < num_states; ++s)
    check_row(policy_row(s), num_actions, fmt::format("option '{}', state {}", name_, s));
}

Option Option::primitive(ActionId action, int num_states, int num_actions) {
  check_sizes(num_states, num_actions);
  if (action < 0 || action >= num_actions)
    throw ConfigError("action", fmt::format("{} is outside [0, {})", action, num_actions));
  Option o;
  o.name_ = fmt::format("action-{}", action);
  o.num_states_ = num_states;
  o.num_actions_ = num_actions;
  o.primitive_ = action;
  o.initiation_.resize(static_cast<std::size_t>(num_states));
  for (StateId s = 0; s < num_states; ++s) o.initiation_[static_cast<std::size_t>(s)] = s;
  o.initiation_mask_.assign(static_cast<std::size_t>(num_states), 1);
  o.termination_.assign(static_cast<std::size_t>(num_states), 1.0);
  o.policy_.assign(static_cast<std::size_t>(num_states * num_actions), 0.0);
  for (StateId s = 0; s < num_states; ++s) o.policy_[static_cast<std::size_t>(s * num_actions + action)] = 1.0;
  return o;
}

Option Option::to_subgoal(StateId subgoal, std::span<const StateId> initiation, int num_states, int num_actions) {
  check_sizes(num_states, num_actions);
  if (subgoal < 0 || subgoal >= num_states)
    throw ConfigError("subgoal", fmt::format("{} is outside [0, {})", subgoal, num_states));
  std::vector<StateId> init;
  init.reserve(initiation.size());
  for (StateId s : initiation)
    if (s != subgoal) init.push_back(s);
  // beta = 1 everywhere but inside the initiation set: at the subgoal and on leaving I.
  std::vector<double> beta(static_cast<std::size_t>(num_states), 1.0);
  for (StateId s : init) {
    if (s < 0 || s >= num_states)
      throw ConfigError("initiation", fmt::format("state {} is outside [0, {})", s, num_states));
    beta[static_cast<std::size_t>(s)] = 0.0;
  }
  std::vector<double> policy(static_cast<std::size_t>(num_states * num_actions), 1.0 / num_actions);
  return Option(fmt::format("subgoal-{}", subgoal), init, std::move(beta), std::move(policy), num_states, num_actions,
                subgoal);
}

bool Option::terminates(StateId s, Rng& rng) const noexcept {
  assert(s >= 0 && s < num_states_);
  const double beta = termination(s);
  if (beta >= 1.0) return true;
  if (beta <= 0.0) return false;
  return rng.uniform() < beta;
}

ActionId Option::act(StateId s, Rng& rng) const noexcept {
  assert(s >= 0 && s < num_states_);
  const std::span<const double> row = policy_row(s);
  int support = 0;
  ActionId only = 0;
  for (ActionId a = 0; a < num_actions_; ++a)
    if (row[a] > 0.0) {
      ++support;
      only = a;
    }
  if (support == 1) return only;
  // Inverse CDF in action order; the last action with positive mass absorbs rounding.
  const double u = rng.uniform();
  double cumulative = 0.0;
  for (ActionId a = 0; a < num_actions_; ++a) {
    cumulative += row[a];
    if (row[a] > 0.0 && u < cumulative) return a;
  }
  return only;
}

std::vector<ActionId> Option::greedy_actions(StateId s) const {
  const std::span<const double> row = policy_row(s);
  const double best = *std::max_element(row.begin(), row.end());
  std::vector<ActionId> out;
  for (ActionId a = 0; a < num_actions_; ++a)
    if (row[a] == best) out.push_back(a);
  return out;
}

void Option::set_policy_row(StateId s, std::span<const double> row) {
  if (s < 0 || s >= num_states_) throw ConfigError("state", fmt::format("{} is outside [0, {})", s, num_states_));
  check_row(row, num_actions_, fmt::format("option '{}', state {}", name_, s));
  std::copy(row.begin(), row.end(), policy_.begin() + s * num_actions_);
}

void Option::set_greedy_policy(StateId s, std::span<const double> values, double tolerance) {
  assert(s >= 0 && s < num_states_ && static_cast<int>(values.size()) == num_actions_);
  const double best = *std::max_element(values.begin(), values.end());
  int count = 0;
  for (double v : values) count += v >= best - tolerance ? 1 : 0;
  double* row = policy_.data() + s * num_actions_;
  const double share = 1.0 / count;
  for (ActionId a = 0; a < num_actions_; ++a) row[a] = values[a] >= best - tolerance ? share : 0.0;
}

OptionSet::OptionSet(int num_states, int num_actions) : num_states_(num_states), num_actions_(num_actions) {
  check_sizes(num_states, num_actions);
  options_.reserve(static_cast<std::size_t>(num_actions));
  for (ActionId a = 0; a < num_actions; ++a) options_.push_back(Option::primitive(a, num_states, num_actions));
}

OptionId OptionSet::add(Option option) {
  if (option.num_states() != num_states_ || option.num_actions() != num_actions_)
    throw ConfigError("option", fmt::format("option '{}' has {} states x {} actions, the set {} x {}", option.name(),
                                            option.num_states(), option.num_actions(), num_states_, num_actions_));
  if (option.is_primitive()) throw ConfigError("option", "primitive options are part of every set already");
  options_.push_back(std::move(option));
  return size() - 1;
}

void OptionSet::available(StateId s, std::vector<OptionId>& out) const {
  out.clear();
  for (OptionId o = 0; o < size(); ++o)
    if (options_[static_cast<std::size_t>(o)].can_start(s)) out.push_back(o);
}

}  // namespace subgoal::options

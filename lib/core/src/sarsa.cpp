#include "subgoal/sarsa.hpp"

#include <array>
#include <cassert>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"

namespace subgoal {

double Schedule::epsilon(int episode) const noexcept {
  const double e = epsilon0 * std::exp(-epsilon_decay * episode);
  return e < min_epsilon ? min_epsilon : e;
}

double Schedule::learning_rate(long long update) const noexcept {
  return learning_rate0 / (1.0 + learning_rate_decay * static_cast<double>(update));
}

void Schedule::validate() const {
  require_in_range("epsilon", epsilon0, 0.0, 1.0);
  require_in_range("epsilon-decay", epsilon_decay, 0.0, 1e6);
  require_in_range("min-epsilon", min_epsilon, 0.0, 1.0);
  require_in_range("learning-rate", learning_rate0, 1e-12, 1.0);
  require_in_range("learning-rate-decay", learning_rate_decay, 0.0, 1e6);
}

namespace {
constexpr std::array<std::string_view, 2> preset_list = {"default", "paper-literal"};
}

std::span<const std::string_view> Schedule::preset_names() { return preset_list; }

Schedule Schedule::preset(std::string_view name) {
  Schedule s;  // epsilon 0.3, learning rate 0.99 / (1 + 0.001 t)
  if (name == "default") return s;
  if (name == "paper-literal") {
    s.epsilon_decay = 0.3;  // "epsilon 0.3 decaying exponentially with a rate of 0.3", per episode
    return s;
  }
  throw ConfigError("schedule", fmt::format("unknown preset '{}' (allowed: {})", name, fmt::join(preset_list, ", ")));
}

void SarsaConfig::validate() const {
  require_in_range("discount", discount, 0.0, 1.0);
  require_in_range("initial-q", initial_q, -1e12, 1e12);
  schedule.validate();
}

ActionId epsilon_greedy(std::span<const double> q, double epsilon, Rng& rng) noexcept {
  const int n = static_cast<int>(q.size());
  if (rng.uniform() < epsilon) return n == 4 ? rng.below4() : rng.below(n);
  // The greedy set: exact ties, in action order.
  std::array<ActionId, 16> greedy{};
  int count = 0;
  double best = q[0];
  for (int a = 0; a < n; ++a) {
    if (q[a] > best) {
      best = q[a];
      count = 0;
    }
    if (q[a] == best && count < 16) greedy[count++] = a;
  }
  return count == 1 ? greedy[0] : greedy[rng.below(count)];
}

Sarsa::Sarsa(int num_states, int num_actions, SarsaConfig config)
    : num_states_(num_states), num_actions_(num_actions), config_(config) {
  if (num_states < 1) throw ConfigError("num-states", "must be at least 1");
  if (num_actions < 1 || num_actions > 16) throw ConfigError("num-actions", "must be in [1, 16]");
  config_.validate();
  reset();
}

void Sarsa::reset() {
  q_.assign(static_cast<std::size_t>(num_states_ * num_actions_), config_.initial_q);
  episode_ = 0;
  updates_ = 0;
  epsilon_ = config_.schedule.epsilon(0);
}

void Sarsa::begin_episode(StateId /*start*/) { epsilon_ = config_.schedule.epsilon(episode_); }

ActionId Sarsa::act(StateId s, Rng& rng) {
  assert(s >= 0 && s < num_states_);
  if (behaviour_) return behaviour_(s, view(), rng);
  return epsilon_greedy({q_.data() + s * num_actions_, static_cast<std::size_t>(num_actions_)}, epsilon_, rng);
}

void Sarsa::learn(const Transition& t, ActionId next_action) noexcept {
  assert(t.state >= 0 && t.state < num_states_ && t.action >= 0 && t.action < num_actions_);
  double target = t.reward;
  if (!t.terminated) {
    // Not terminal: bootstrap, also at a time-limit truncation.
    assert(next_action >= 0 && next_action < num_actions_);
    target += config_.discount * q_[t.next_state * num_actions_ + next_action];
  }
  double& q = q_[t.state * num_actions_ + t.action];
  q += config_.schedule.learning_rate(updates_) * (target - q);
  ++updates_;
}

void Sarsa::end_episode() { ++episode_; }

}  // namespace subgoal

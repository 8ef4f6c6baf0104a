#pragma once
/// \file sarsa.hpp
/// Tabular SARSA with epsilon-greedy behaviour and the schedule presets of docs/specification.md.

#include <bit>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/random.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// Exploration and step-size schedules.
/// `epsilon(e) = max(min_epsilon, epsilon0 * exp(-epsilon_decay * e))`, e = 0-based episode index.
/// `learning_rate(t) = learning_rate0 / (1 + learning_rate_decay * t)`, t = 0-based global count of
/// SARSA updates made so far.
struct Schedule {
  double epsilon0 = 0.3;
  double epsilon_decay = 0.0;
  double min_epsilon = 0.0;
  double learning_rate0 = 0.99;
  double learning_rate_decay = 0.001;

  double epsilon(int episode) const noexcept;
  double learning_rate(long long update) const noexcept;
  void validate() const;

  /// `default`: constant epsilon 0.3; `paper-literal`: epsilon 0.3 exp(-0.3 e). Both use the
  /// learning rate 0.99 / (1 + 0.001 t). Throws ConfigError("schedule", ...) for other names.
  static Schedule preset(std::string_view name);
  /// The preset names, for help texts.
  static std::span<const std::string_view> preset_names();
};

/// SARSA hyper-parameters.
struct SarsaConfig {
  double discount = 0.9;  ///< gamma, in [0, 1]
  Schedule schedule{};
  double initial_q = 0.0;
  void validate() const;
};

/// Read-only view of a tabular learner, handed to observers after each update.
struct QTableView {
  const double* values = nullptr;  ///< row-major num_states x num_actions
  int num_states = 0;
  int num_actions = 0;
  double epsilon = 0.0;  ///< the behaviour policy's current epsilon
  /// Every value is known to be +0 (a fresh table whose initial Q is +0), so a reader that mirrors
  /// the table can skip scanning it (an O(states) pass on a large map). False when unknown.
  bool known_zero = false;
  double q(StateId s, ActionId a) const noexcept { return values[s * num_actions + a]; }
  std::span<const double> row(StateId s) const noexcept {
    return {values + s * num_actions, static_cast<std::size_t>(num_actions)};
  }
};

/// Epsilon-greedy draw with the reference stream's order: `u = uniform()`; if `u < epsilon` a
/// uniformly random action (`below4()` for 4 actions, `below(n)` otherwise); else the greedy set
/// (exact ties, in action order) and, when it has several members, `G[below(|G|)]`.
ActionId epsilon_greedy(std::span<const double> q, double epsilon, Rng& rng) noexcept;

/// Tabular SARSA (Sutton & Barto 2018, eq. 6.7; the paper's eq. 9).
/// Update: `Q(s,a) += lr(t) * (target - Q(s,a))` with target `r` when terminated, and
/// `r + gamma Q(s',a')` otherwise (a time-limit truncation bootstraps).
class Sarsa {
 public:
  /// Chooses an action for a state; replaces epsilon-greedy when set (see `set_behaviour`).
  using Behaviour = std::function<ActionId(StateId, const QTableView&, Rng&)>;

  Sarsa(int num_states, int num_actions, SarsaConfig config = {});

  /// Starts an episode: sets epsilon from the schedule for the current episode index.
  void begin_episode(StateId start);
  /// The action to take in `s` (epsilon-greedy over Q, or the behaviour override).
  ActionId act(StateId s, Rng& rng);
  /// The SARSA update for `t`; `next_action` is the action chosen in `t.next_state` (ignored
  /// when `t.terminated`, where it is `no_action`).
  void learn(const Transition& t, ActionId next_action) noexcept;
  /// Ends the episode: advances the episode index.
  void end_episode();

  /// Replaces epsilon-greedy action choice, e.g. by sampling from the free-energy policy pi*.
  void set_behaviour(Behaviour behaviour) { behaviour_ = std::move(behaviour); }

  QTableView view() const noexcept {
    return {q_.data(), num_states_, num_actions_, epsilon_,
            updates_ == 0 && std::bit_cast<std::uint64_t>(config_.initial_q) == 0};
  }
  double q(StateId s, ActionId a) const noexcept { return q_[s * num_actions_ + a]; }
  int num_states() const noexcept { return num_states_; }
  int num_actions() const noexcept { return num_actions_; }
  int episode() const noexcept { return episode_; }
  long long updates() const noexcept { return updates_; }
  double epsilon() const noexcept { return epsilon_; }
  const SarsaConfig& config() const noexcept { return config_; }
  /// Back to the freshly constructed state.
  void reset();

 private:
  int num_states_;
  int num_actions_;
  SarsaConfig config_;
  std::vector<double> q_;
  int episode_ = 0;
  long long updates_ = 0;
  double epsilon_ = 0.0;
  Behaviour behaviour_;
};

}  // namespace subgoal

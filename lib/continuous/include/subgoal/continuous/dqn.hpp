#pragma once
/// \file dqn.hpp
/// DQN (Mnih et al. 2013) for the continuous rooms, as the paper's Section "Model Changes in
/// Continuous State Spaces" sets it up: a fully connected Q-network with dropout before each weight
/// layer (so Monte-Carlo dropout gives a belief over Q, eq. 15), a replay buffer of 10000
/// transitions, a target network refreshed every 5 episodes and epsilon-greedy behaviour.
///
/// Input encoding: (x, y) scaled to [-1, 1] by the arena (2x/width - 1, 2y/height - 1).
/// Target (n-step, n = 1 is plain DQN): y = sum_{k<m} gamma^k r_{t+k} + gamma^m max_a'
/// Q_target(s_{t+m}, a'), with m = n, or fewer at the end of an episode; the bootstrap term is
/// dropped when the episode terminated (goal) within the m steps; a time-limit truncation
/// bootstraps. Loss: Huber (delta 1, the DQN paper's error clipping) or MSE
/// on the taken action, averaged over the minibatch.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "subgoal/continuous/continuous_rooms.hpp"
#include "subgoal/continuous/network.hpp"
#include "subgoal/continuous/replay_buffer.hpp"
#include "subgoal/random.hpp"

namespace subgoal::continuous {

/// The regression loss on the TD error.
enum class LossKind {
  huber,  ///< 0.5 d^2 for |d| <= delta, delta (|d| - 0.5 delta) beyond
  mse,    ///< 0.5 d^2
};
/// "huber" or "mse"; throws ConfigError("loss", ...) otherwise.
LossKind parse_loss(std::string_view name);
std::string_view loss_name(LossKind kind) noexcept;

/// DQN hyper-parameters. Defaults: the paper's buffer size and target period; the rest are ours
/// (the paper gives none for the continuous experiment) and are documented in docs/continuous.md.
struct DqnConfig {
  std::vector<int> hidden{64, 64};  ///< hidden layer widths, each in [1, 4096], at least one layer
  double dropout = 0.1;             ///< rate before every weight layer after the first, in [0, 0.9]
  /// Rate before the first weight layer, in [0, 0.9]. Default 0: with two inputs, dropping one
  /// coordinate moves the state onto the arena's centre line, which is not a belief about Q.
  double input_dropout = 0.0;
  /// gamma, in [0, 1]. 0.99, not the tabular experiments' 0.9: with -1 per step, gamma = 0.9 makes
  /// Q nearly flat (about -10) more than ten moves from the goal, below the network's error.
  double discount = 0.99;
  /// n of the n-step targets, in [1, 100]. n = 1 is the DQN of Mnih et al. With the paper's
  /// target period of 5 episodes, one-step targets move reward information only about one step
  /// per refresh (10 steps in 50 episodes, shorter than the 16-move shortest path); see
  /// docs/continuous.md for the measurement behind the default 5.
  int n_step = 5;
  OptimizerConfig optimizer{};  ///< Adam, learning rate 1e-3
  LossKind loss = LossKind::huber;
  double huber_delta = 1.0;        ///< > 0
  int batch_size = 32;             ///< in [1, 4096]
  int replay_capacity = 10000;     ///< the paper's 10000, in [1, 10^7]
  int learning_starts = 100;       ///< transitions stored before the first gradient step, >= 1
  int train_every = 1;             ///< gradient step every k environment steps, >= 1
  int target_update_episodes = 5;  ///< copy online -> target every k episodes (the paper's 5), >= 1
  double epsilon0 = 1.0;           ///< epsilon(e) = max(min_epsilon, epsilon0 exp(-epsilon_decay e)), in [0, 1]
  double epsilon_decay = 0.1;      ///< >= 0 (0: constant epsilon)
  double min_epsilon = 0.05;       ///< in [0, 1]
  double index_cell_size = 0.1;    ///< cell side of the replay buffer's spatial index, > 0
  /// Throws ConfigError naming the parameter and its range.
  void validate() const;
  /// Epsilon for 0-based episode e.
  double epsilon(int episode) const noexcept;
  /// Dropout rate per weight layer (input_dropout, then dropout for the rest).
  std::vector<double> dropout_rates() const;
};

/// The DQN agent; satisfies `ContinuousLearner`. Training draws (minibatches, dropout masks)
/// come from the agent's own generator, seeded at construction, so they never perturb the
/// environment's stream; `act` draws from the loop's generator exactly as `epsilon_greedy` does.
class Dqn {
 public:
  /// Builds the online network (He-uniform from `seed`), the target network (a copy) and the
  /// buffer. Throws ConfigError for a bad config.
  Dqn(const RoomsGeometry& geometry, DqnConfig config, std::uint64_t seed);

  /// Sets epsilon for the current episode.
  void begin_episode(Vec2 start);
  /// Epsilon-greedy over the deterministic Q (subgoal::epsilon_greedy, the reference draw order).
  ActionId act(Vec2 s, Rng& rng);
  /// Queues the transition; once n are queued (or the episode ends) the oldest become n-step
  /// transitions in the buffer. Then, every `train_every` steps once `learning_starts` transitions
  /// are stored, takes one gradient step on a minibatch. `next_action` is unused (DQN is
  /// off-policy).
  void learn(const ContinuousTransition& t, ActionId next_action);
  /// Advances the episode counter; refreshes the target network every `target_update_episodes`.
  void end_episode();

  /// Deterministic Q-values of the online network at s.
  std::array<double, num_moves> q_values(Vec2 s) const;
  /// Encodes positions as network inputs (2 x n, scaled to [-1, 1]).
  Matrix encode(std::span<const Vec2> positions) const;
  /// One training step on the given slots (exposed for tests); returns the mean loss.
  double train_on(std::span<const int> slots);

  const Mlp& online() const noexcept { return online_; }
  Mlp& online() noexcept { return online_; }
  const Mlp& target() const noexcept { return target_; }
  const ReplayBuffer& buffer() const noexcept { return buffer_; }
  const DqnConfig& config() const noexcept { return config_; }
  const std::vector<double>& dropout_rates() const noexcept { return rates_; }
  double epsilon() const noexcept { return epsilon_; }
  int episode() const noexcept { return episode_; }
  long long gradient_steps() const noexcept { return gradient_steps_; }
  double last_loss() const noexcept { return last_loss_; }

 private:
  void emit(std::size_t first);
  DqnConfig config_;
  double width_;
  double height_;
  std::vector<double> rates_;
  Rng train_rng_;
  Mlp online_;
  Mlp target_;
  Optimizer optimizer_;
  ReplayBuffer buffer_;
  // Reused storage: a training step allocates nothing once warmed up.
  MlpGradients grads_;
  ForwardCache cache_;
  ForwardCache target_cache_;
  std::vector<Matrix> masks_;
  Matrix x_;
  Matrix x_next_;
  Matrix grad_;
  std::vector<int> slots_;
  std::vector<ContinuousTransition> pending_;  // the last < n transitions of this episode
  double epsilon_ = 0.0;
  int episode_ = 0;
  long long steps_ = 0;
  long long gradient_steps_ = 0;
  double last_loss_ = 0.0;
};

static_assert(ContinuousLearner<Dqn>);

}  // namespace subgoal::continuous

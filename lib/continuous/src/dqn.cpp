#include "subgoal/continuous/dqn.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "subgoal/error.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::continuous {

LossKind parse_loss(std::string_view name) {
  if (name == "huber") return LossKind::huber;
  if (name == "mse") return LossKind::mse;
  throw ConfigError("loss", "'" + std::string(name) + "' is not allowed (allowed: huber, mse)");
}

std::string_view loss_name(LossKind kind) noexcept { return kind == LossKind::huber ? "huber" : "mse"; }

void DqnConfig::validate() const {
  if (hidden.empty()) throw ConfigError("hidden", "at least one hidden layer is required");
  for (const int h : hidden) require_in_range("hidden", h, 1, 4096);
  require_in_range("dropout", dropout, 0.0, 0.9);
  require_in_range("input_dropout", input_dropout, 0.0, 0.9);
  require_in_range("discount", discount, 0.0, 1.0);
  require_in_range("n_step", n_step, 1, 100);
  optimizer.validate();
  require_positive("huber_delta", huber_delta);
  require_in_range("batch_size", batch_size, 1, 4096);
  require_in_range("replay_capacity", replay_capacity, 1, 1e7);
  require_in_range("learning_starts", learning_starts, 1, 1e9);
  require_in_range("train_every", train_every, 1, 1e6);
  require_in_range("target_update_episodes", target_update_episodes, 1, 1e6);
  require_in_range("epsilon", epsilon0, 0.0, 1.0);
  require_in_range("epsilon_decay", epsilon_decay, 0.0, 1e3);
  require_in_range("min_epsilon", min_epsilon, 0.0, 1.0);
  require_positive("index_cell_size", index_cell_size);
}

double DqnConfig::epsilon(int episode) const noexcept {
  return std::max(min_epsilon, epsilon0 * std::exp(-epsilon_decay * episode));
}

std::vector<double> DqnConfig::dropout_rates() const {
  std::vector<double> rates(hidden.size() + 1, dropout);
  rates.front() = input_dropout;
  return rates;
}

namespace {
std::vector<int> layer_sizes(const DqnConfig& c) {
  std::vector<int> sizes{2};
  sizes.insert(sizes.end(), c.hidden.begin(), c.hidden.end());
  sizes.push_back(num_moves);
  return sizes;
}

const DqnConfig& validated(const DqnConfig& c) {
  c.validate();
  return c;
}
}  // namespace

Dqn::Dqn(const RoomsGeometry& geometry, DqnConfig config, std::uint64_t seed)
    : config_(validated(config)),
      width_(geometry.width),
      height_(geometry.height),
      rates_(config_.dropout_rates()),
      train_rng_(derive_seed(seed, 1)),
      buffer_(config_.replay_capacity, geometry.width, geometry.height, config_.index_cell_size) {
  if (!(width_ > 0 && height_ > 0)) throw ConfigError("geometry.width", "arena sizes must be > 0");
  Rng init(derive_seed(seed, 0));
  online_ = Mlp(layer_sizes(config_), init);
  target_ = online_;
  optimizer_ = Optimizer(online_, config_.optimizer);
  grads_ = MlpGradients::zeros_like(online_);
  epsilon_ = config_.epsilon(0);
}

void Dqn::begin_episode(Vec2 /*start*/) {
  epsilon_ = config_.epsilon(episode_);
  pending_.clear();
}

Matrix Dqn::encode(std::span<const Vec2> positions) const {
  Matrix x(2, static_cast<Eigen::Index>(positions.size()));
  for (std::size_t i = 0; i < positions.size(); ++i) {
    x(0, static_cast<Eigen::Index>(i)) = 2.0 * positions[i].x / width_ - 1.0;
    x(1, static_cast<Eigen::Index>(i)) = 2.0 * positions[i].y / height_ - 1.0;
  }
  return x;
}

std::array<double, num_moves> Dqn::q_values(Vec2 s) const {
  const Matrix q = online_.forward(encode(std::span<const Vec2>(&s, 1)));
  std::array<double, num_moves> out{};
  for (int a = 0; a < num_moves; ++a) out[static_cast<std::size_t>(a)] = q(a, 0);
  return out;
}

ActionId Dqn::act(Vec2 s, Rng& rng) {
  const auto q = q_values(s);
  return epsilon_greedy(q, epsilon_, rng);
}

void Dqn::emit(std::size_t first) {
  // The m-step transition from pending_[first] to the end of the queue (m <= n).
  const double gamma = config_.discount;
  StoredTransition out;
  out.state = pending_[first].state;
  out.action = pending_[first].action;
  double discount = 1.0;
  for (std::size_t k = first; k < pending_.size(); ++k) {
    out.reward += discount * pending_[k].reward;
    discount *= gamma;
  }
  out.next_state = pending_.back().next_state;
  out.terminated = pending_.back().terminated;
  out.steps = static_cast<int>(pending_.size() - first);
  buffer_.push(out);
}

void Dqn::learn(const ContinuousTransition& t, ActionId /*next_action*/) {
  pending_.push_back(t);
  if (t.terminated || t.truncated) {
    // Episode over: flush with shorter horizons (a truncation still bootstraps).
    for (std::size_t first = 0; first < pending_.size(); ++first) emit(first);
    pending_.clear();
  } else if (static_cast<int>(pending_.size()) == config_.n_step) {
    emit(0);
    pending_.erase(pending_.begin());
  }
  ++steps_;
  if (buffer_.size() < config_.learning_starts || steps_ % config_.train_every != 0) return;
  buffer_.sample(config_.batch_size, train_rng_, slots_);
  train_on(slots_);
}

double Dqn::train_on(std::span<const int> slots) {
  const auto batch = static_cast<Eigen::Index>(slots.size());
  x_.resize(2, batch);
  x_next_.resize(2, batch);
  for (Eigen::Index i = 0; i < batch; ++i) {
    const StoredTransition& t = buffer_[slots[static_cast<std::size_t>(i)]];
    x_(0, i) = 2.0 * t.state.x / width_ - 1.0;
    x_(1, i) = 2.0 * t.state.y / height_ - 1.0;
    x_next_(0, i) = 2.0 * t.next_state.x / width_ - 1.0;
    x_next_(1, i) = 2.0 * t.next_state.y / height_ - 1.0;
  }
  // Targets from the target network without dropout (its mean prediction).
  static const std::vector<Matrix> no_masks;
  const Matrix& q_next = target_.forward(x_next_, no_masks, target_cache_);
  // Training passes use dropout (one mask per sample), as MC dropout requires (Gal & Ghahramani 2016).
  draw_dropout_masks(online_.sizes(), rates_, static_cast<int>(batch), 1, train_rng_, masks_);
  const Matrix& q = online_.forward(x_, masks_, cache_);
  grad_.setZero(q.rows(), q.cols());
  const double gamma = config_.discount;
  const double delta_max = config_.huber_delta;
  double loss = 0.0;
  for (Eigen::Index i = 0; i < batch; ++i) {
    const StoredTransition& t = buffer_[slots[static_cast<std::size_t>(i)]];
    // y = R at a termination; R + gamma^m max_a' Q_target(s', a') otherwise (truncations bootstrap).
    const double y = t.terminated ? t.reward : t.reward + std::pow(gamma, t.steps) * q_next.col(i).maxCoeff();
    const double d = q(t.action, i) - y;
    double g = d;
    if (config_.loss == LossKind::huber && std::abs(d) > delta_max) {
      loss += delta_max * (std::abs(d) - 0.5 * delta_max);
      g = d > 0 ? delta_max : -delta_max;
    } else {
      loss += 0.5 * d * d;
    }
    grad_(t.action, i) = g / static_cast<double>(batch);
  }
  online_.backward(cache_, masks_, grad_, grads_);
  optimizer_.step(online_, grads_);
  ++gradient_steps_;
  last_loss_ = loss / static_cast<double>(batch);
  return last_loss_;
}

void Dqn::end_episode() {
  ++episode_;
  if (episode_ % config_.target_update_episodes == 0) target_ = online_;
}

}  // namespace subgoal::continuous

#pragma once
/// \file network.hpp
/// A small fully connected network in Eigen (no framework): ReLU hidden layers, a linear output
/// layer, (inverted) dropout before each weight layer, hand-written backpropagation, and the Adam
/// and SGD optimisers. Sized for the continuous rooms' Q-network (2 inputs, 4 outputs, a few
/// dozen hidden units), where a general framework's per-call overhead would dominate.
///
/// Data layout: one sample per column (inputs x batch), so a batch is one matrix product per layer.

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "subgoal/random.hpp"

namespace subgoal::continuous {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

class Mlp;

/// Activations kept by a forward pass for backpropagation, and reusable storage: passing the same
/// cache to successive passes of the same batch size allocates nothing.
struct ForwardCache {
  std::vector<Matrix> inputs;  ///< input of weight layer l after dropout (sizes[l] x batch)
  std::vector<Matrix> pre;     ///< pre-activations of the hidden layers (sizes[l+1] x batch)
  Matrix output;               ///< the network's output (outputs x batch)
};

/// Parameter gradients, laid out like the network's parameters.
struct MlpGradients {
  std::vector<Matrix> weights;
  std::vector<Vector> biases;
  /// Zero gradients shaped like `net`.
  static MlpGradients zeros_like(const Mlp& net);
};

/// A fully connected network `sizes[0] -> sizes[1] -> ... -> sizes.back()`.
/// Hidden layers use ReLU, the output layer is linear. Weight layer l maps sizes[l] to sizes[l+1]:
/// `z_l = W_l (m_l .* h_l) + b_l`, where h_l is the layer's input and m_l its dropout mask.
class Mlp {
 public:
  Mlp() = default;
  /// He-uniform initialisation: W_l entries uniform in [-sqrt(6/fan_in), sqrt(6/fan_in)] drawn with
  /// `rng.uniform()` row by row; biases 0. Throws ConfigError("hidden", ...) unless there are at
  /// least two sizes, all >= 1.
  Mlp(std::vector<int> sizes, Rng& rng);

  /// Number of weight layers (sizes().size() - 1).
  int num_layers() const noexcept { return static_cast<int>(weights_.size()); }
  int inputs() const noexcept { return sizes_.front(); }
  int outputs() const noexcept { return sizes_.back(); }
  const std::vector<int>& sizes() const noexcept { return sizes_; }
  /// Total number of weights and biases.
  std::size_t num_parameters() const noexcept;

  std::vector<Matrix>& weights() noexcept { return weights_; }
  const std::vector<Matrix>& weights() const noexcept { return weights_; }
  std::vector<Vector>& biases() noexcept { return biases_; }
  const std::vector<Vector>& biases() const noexcept { return biases_; }

  /// The deterministic network (dropout off; inverted dropout needs no rescaling at test time).
  /// `x` is inputs x batch; returns outputs x batch. O(batch * sum sizes[l] sizes[l+1]).
  Matrix forward(const Matrix& x) const;
  /// Forward with dropout masks: `masks[l]` (sizes[l] x batch, or an empty matrix for no dropout
  /// at layer l) multiplies the input of weight layer l element-wise; `masks` must have
  /// num_layers() entries, or be empty for no dropout at all. Returns `cache.output`, and keeps in
  /// `cache` what `backward` needs.
  const Matrix& forward(const Matrix& x, const std::vector<Matrix>& masks, ForwardCache& cache) const;
  /// Backpropagation for the forward pass that filled `cache` with `masks`: `grad_output` =
  /// dLoss/dOutput (outputs x batch); overwrites `grads` with dLoss/dParameters.
  void backward(const ForwardCache& cache, const std::vector<Matrix>& masks, const Matrix& grad_output,
                MlpGradients& grads) const;

 private:
  std::vector<int> sizes_;
  std::vector<Matrix> weights_;
  std::vector<Vector> biases_;
};

/// Draws inverted-dropout masks for a forward pass over `columns` samples: entry 0 with
/// probability `rates[l]`, else `1 / (1 - rates[l])`. Consecutive blocks of `group` columns share
/// one mask (one sampled network evaluated at several inputs); `columns` must be a multiple of
/// `group`. Layers with rate 0 get an empty matrix (no dropout, no draws). Draw order: for each
/// layer, for each group, for each unit, one `rng.uniform()`. Writes into `masks` (reusing its
/// storage). Preconditions: rates.size() == sizes.size() - 1, each rate in [0, 1).
void draw_dropout_masks(std::span<const int> sizes, std::span<const double> rates, int columns, int group, Rng& rng,
                        std::vector<Matrix>& masks);

/// Which optimiser updates the network.
enum class OptimizerKind {
  adam,  ///< Adam (Kingma & Ba 2015) with bias correction
  sgd,   ///< plain stochastic gradient descent: theta -= learning_rate * g
};
/// "adam" or "sgd"; throws ConfigError("optimizer", ...) otherwise.
OptimizerKind parse_optimizer(std::string_view name);
/// The name `parse_optimizer` reads.
std::string_view optimizer_name(OptimizerKind kind) noexcept;

/// Optimiser settings.
struct OptimizerConfig {
  OptimizerKind kind = OptimizerKind::adam;
  double learning_rate = 1e-3;  ///< in (0, 1]
  double beta1 = 0.9;           ///< Adam first-moment decay, in [0, 1)
  double beta2 = 0.999;         ///< Adam second-moment decay, in [0, 1)
  double epsilon = 1e-8;        ///< Adam denominator guard, > 0
  void validate() const;
};

/// Applies gradient steps to a network of fixed shape.
class Optimizer {
 public:
  Optimizer() = default;
  /// Moment buffers shaped like `net` (Adam) ; validates `config`.
  Optimizer(const Mlp& net, OptimizerConfig config);
  /// One update of `net` with `grads`. Adam: m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2;
  /// theta -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps). SGD: theta -= lr * g.
  void step(Mlp& net, const MlpGradients& grads);
  const OptimizerConfig& config() const noexcept { return config_; }
  long long steps() const noexcept { return t_; }

 private:
  OptimizerConfig config_{};
  MlpGradients m_;
  MlpGradients v_;
  long long t_ = 0;
};

}  // namespace subgoal::continuous

#include "subgoal/continuous/network.hpp"

#include <cassert>
#include <cmath>
#include <string>

#include "subgoal/error.hpp"

namespace subgoal::continuous {

MlpGradients MlpGradients::zeros_like(const Mlp& net) {
  MlpGradients g;
  for (int l = 0; l < net.num_layers(); ++l) {
    g.weights.push_back(Matrix::Zero(net.weights()[l].rows(), net.weights()[l].cols()));
    g.biases.push_back(Vector::Zero(net.biases()[l].size()));
  }
  return g;
}

Mlp::Mlp(std::vector<int> sizes, Rng& rng) : sizes_(std::move(sizes)) {
  if (sizes_.size() < 2) throw ConfigError("hidden", "a network needs an input and an output layer");
  for (const int n : sizes_)
    if (n < 1) throw ConfigError("hidden", "every layer size must be >= 1, got " + std::to_string(n));
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    const int fan_in = sizes_[l];
    const int fan_out = sizes_[l + 1];
    const double bound = std::sqrt(6.0 / fan_in);  // He-uniform, suited to ReLU
    Matrix w(fan_out, fan_in);
    for (int r = 0; r < fan_out; ++r)
      for (int c = 0; c < fan_in; ++c) w(r, c) = (2.0 * rng.uniform() - 1.0) * bound;
    weights_.push_back(std::move(w));
    biases_.push_back(Vector::Zero(fan_out));
  }
}

std::size_t Mlp::num_parameters() const noexcept {
  std::size_t n = 0;
  for (int l = 0; l < num_layers(); ++l) n += static_cast<std::size_t>(weights_[l].size() + biases_[l].size());
  return n;
}

Matrix Mlp::forward(const Matrix& x) const {
  assert(x.rows() == inputs());
  Matrix h = x;
  for (int l = 0; l < num_layers(); ++l) {
    Matrix z = weights_[l] * h;
    z.colwise() += biases_[l];
    if (l + 1 < num_layers()) {
      h = z.cwiseMax(0.0);
    } else {
      return z;
    }
  }
  return h;
}

const Matrix& Mlp::forward(const Matrix& x, const std::vector<Matrix>& masks, ForwardCache& cache) const {
  assert(x.rows() == inputs());
  assert(masks.empty() || static_cast<int>(masks.size()) == num_layers());
  const auto layers = static_cast<std::size_t>(num_layers());
  cache.inputs.resize(layers);
  cache.pre.resize(layers - 1);
  for (int l = 0; l < num_layers(); ++l) {
    Matrix& in = cache.inputs[l];
    if (l == 0) {
      in = x;
    } else {
      in = cache.pre[l - 1].cwiseMax(0.0);  // ReLU
    }
    if (!masks.empty() && masks[l].size() != 0) {
      assert(masks[l].rows() == in.rows() && masks[l].cols() == in.cols());
      in.array() *= masks[l].array();
    }
    Matrix& z = l + 1 < num_layers() ? cache.pre[l] : cache.output;
    z.noalias() = weights_[l] * in;
    z.colwise() += biases_[l];
  }
  return cache.output;
}

void Mlp::backward(const ForwardCache& cache, const std::vector<Matrix>& masks, const Matrix& grad_output,
                   MlpGradients& grads) const {
  assert(grad_output.rows() == outputs());
  if (static_cast<int>(grads.weights.size()) != num_layers()) grads = MlpGradients::zeros_like(*this);
  Matrix g = grad_output;  // dLoss/dz_l
  for (int l = num_layers() - 1; l >= 0; --l) {
    grads.weights[l].noalias() = g * cache.inputs[l].transpose();
    grads.biases[l] = g.rowwise().sum();
    if (l == 0) break;
    Matrix gh = weights_[l].transpose() * g;  // dLoss/d(masked input of layer l)
    if (!masks.empty() && masks[l].size() != 0) gh.array() *= masks[l].array();
    // ReLU derivative (0 at the kink, the usual subgradient).
    g = gh.cwiseProduct((cache.pre[l - 1].array() > 0.0).cast<double>().matrix());
  }
}

void draw_dropout_masks(std::span<const int> sizes, std::span<const double> rates, int columns, int group, Rng& rng,
                        std::vector<Matrix>& masks) {
  assert(rates.size() + 1 == sizes.size());
  assert(group >= 1 && columns % group == 0);
  masks.resize(rates.size());
  for (std::size_t l = 0; l < rates.size(); ++l) {
    const double rate = rates[l];
    assert(rate >= 0.0 && rate < 1.0);
    if (rate == 0.0) {
      masks[l].resize(0, 0);
      continue;
    }
    const double keep_scale = 1.0 / (1.0 - rate);
    Matrix& m = masks[l];
    m.resize(sizes[l], columns);
    for (int block = 0; block < columns / group; ++block) {
      for (int unit = 0; unit < sizes[l]; ++unit) {
        const double value = rng.uniform() < rate ? 0.0 : keep_scale;
        m.block(unit, block * group, 1, group).setConstant(value);
      }
    }
  }
}

OptimizerKind parse_optimizer(std::string_view name) {
  if (name == "adam") return OptimizerKind::adam;
  if (name == "sgd") return OptimizerKind::sgd;
  throw ConfigError("optimizer", "'" + std::string(name) + "' is not allowed (allowed: adam, sgd)");
}

std::string_view optimizer_name(OptimizerKind kind) noexcept { return kind == OptimizerKind::adam ? "adam" : "sgd"; }

void OptimizerConfig::validate() const {
  require_in_range("learning_rate", learning_rate, 0.0, 1.0);
  if (!(learning_rate > 0.0)) throw ConfigError("learning_rate", "must be in (0, 1], got 0");
  if (!(beta1 >= 0.0 && beta1 < 1.0)) throw ConfigError("adam_beta1", "must be in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0)) throw ConfigError("adam_beta2", "must be in [0, 1)");
  if (!(epsilon > 0.0 && std::isfinite(epsilon))) throw ConfigError("adam_epsilon", "must be > 0");
}

Optimizer::Optimizer(const Mlp& net, OptimizerConfig config) : config_(config) {
  config_.validate();
  if (config_.kind == OptimizerKind::adam) {
    m_ = MlpGradients::zeros_like(net);
    v_ = MlpGradients::zeros_like(net);
  }
}

void Optimizer::step(Mlp& net, const MlpGradients& grads) {
  ++t_;
  const double lr = config_.learning_rate;
  if (config_.kind == OptimizerKind::sgd) {
    for (int l = 0; l < net.num_layers(); ++l) {
      net.weights()[l] -= lr * grads.weights[l];
      net.biases()[l] -= lr * grads.biases[l];
    }
    return;
  }
  const double b1 = config_.beta1;
  const double b2 = config_.beta2;
  const double c1 = 1.0 - std::pow(b1, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(b2, static_cast<double>(t_));
  const double eps = config_.epsilon;
  auto update = [&](auto& theta, auto& m, auto& v, const auto& g) {
    m = b1 * m + (1.0 - b1) * g;
    v = b2 * v + (1.0 - b2) * g.cwiseAbs2();
    theta.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
  };
  for (int l = 0; l < net.num_layers(); ++l) {
    update(net.weights()[l], m_.weights[l], v_.weights[l], grads.weights[l]);
    update(net.biases()[l], m_.biases[l], v_.biases[l], grads.biases[l]);
  }
}

}  // namespace subgoal::continuous

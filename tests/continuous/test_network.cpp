// The Eigen MLP: backpropagation against central finite differences (dropout masks included),
// the DQN loss gradient, dropout masks, and the optimisers.
#include <doctest/doctest.h>

#include <cmath>

#include "subgoal/continuous/dqn.hpp"
#include "subgoal/continuous/network.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

namespace {

// A smooth test loss of the output: L = sum(C .* Y) + 0.5 sum(Y .* Y); dL/dY = C + Y.
double test_loss(const Matrix& y, const Matrix& c) { return (c.cwiseProduct(y)).sum() + 0.5 * y.squaredNorm(); }

// Visits every parameter of `net` by reference.
template <class F>
void for_each_parameter(Mlp& net, F f) {
  for (int l = 0; l < net.num_layers(); ++l) {
    for (Eigen::Index i = 0; i < net.weights()[l].size(); ++i) f(net.weights()[l].data()[i], l, true, i);
    for (Eigen::Index i = 0; i < net.biases()[l].size(); ++i) f(net.biases()[l].data()[i], l, false, i);
  }
}

}  // namespace

TEST_CASE("backpropagation matches central finite differences, with dropout masks") {
  Rng rng(2024);
  Mlp net({3, 7, 5, 4}, rng);
  for (int l = 0; l < net.num_layers(); ++l)
    for (Eigen::Index i = 0; i < net.biases()[l].size(); ++i) net.biases()[l][i] = 0.3 * (rng.uniform() - 0.5);
  const int batch = 6;
  Matrix x(3, batch);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = 2.0 * rng.uniform() - 1.0;
  Matrix c(4, batch);
  for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = rng.uniform() - 0.5;
  const std::vector<double> rates{0.2, 0.3, 0.3};
  std::vector<Matrix> masks;
  draw_dropout_masks(net.sizes(), rates, batch, 1, rng, masks);

  ForwardCache cache;
  const Matrix y = net.forward(x, masks, cache);
  MlpGradients grads;
  net.backward(cache, masks, c + y, grads);

  const double h = 1e-6;
  double worst = 0.0;
  int checked = 0;
  for_each_parameter(net, [&](double& theta, int l, bool is_weight, Eigen::Index i) {
    const double saved = theta;
    ForwardCache tmp;
    theta = saved + h;
    const double up = test_loss(net.forward(x, masks, tmp), c);
    theta = saved - h;
    const double down = test_loss(net.forward(x, masks, tmp), c);
    theta = saved;
    const double numeric = (up - down) / (2 * h);
    const double analytic = is_weight ? grads.weights[l].data()[i] : grads.biases[l][i];
    const double err = std::abs(numeric - analytic) / std::max(1.0, std::abs(numeric) + std::abs(analytic));
    worst = std::max(worst, err);
    ++checked;
  });
  CHECK(checked == static_cast<int>(net.num_parameters()));
  CHECK(worst < 1e-6);
}

TEST_CASE("the forward pass without masks equals the deterministic network") {
  Rng rng(1);
  Mlp net({2, 8, 8, 4}, rng);
  Matrix x(2, 5);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.uniform();
  ForwardCache cache;
  const Matrix a = net.forward(x);
  const Matrix& b = net.forward(x, {}, cache);
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
  // A hand case: 1 -> 1 -> 1 with W1 = 2, b1 = -1, W2 = 3, b2 = 0.5: y = 3 relu(2x - 1) + 0.5.
  Mlp tiny({1, 1, 1}, rng);
  tiny.weights()[0](0, 0) = 2.0;
  tiny.biases()[0][0] = -1.0;
  tiny.weights()[1](0, 0) = 3.0;
  tiny.biases()[1][0] = 0.5;
  Matrix in(1, 2);
  in << 1.0, 0.25;
  const Matrix out = tiny.forward(in);
  CHECK(out(0, 0) == doctest::Approx(3.5));
  CHECK(out(0, 1) == doctest::Approx(0.5));
}

TEST_CASE("dropout masks: rate, inverted scaling, shared within groups, empty at rate 0") {
  Rng rng(8);
  const std::vector<int> sizes{2, 50, 50, 4};
  const std::vector<double> rates{0.0, 0.25, 0.5};
  std::vector<Matrix> masks;
  draw_dropout_masks(sizes, rates, 400, 4, rng, masks);
  REQUIRE(masks.size() == 3);
  CHECK(masks[0].size() == 0);
  for (int l = 1; l < 3; ++l) {
    const Matrix& m = masks[l];
    REQUIRE(m.rows() == 50);
    REQUIRE(m.cols() == 400);
    double zeros = 0;
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index col = 0; col < m.cols(); ++col) {
        const double v = m(r, col);
        CHECK((v == 0.0 || v == doctest::Approx(1.0 / (1.0 - rates[l]))));
        zeros += v == 0.0 ? 1 : 0;
        CHECK(v == m(r, col - col % 4));  // one mask per group of 4 columns
      }
    CHECK(zeros / static_cast<double>(m.size()) == doctest::Approx(rates[l]).epsilon(0.1));
  }
}

TEST_CASE("DQN loss gradient (Huber, n-step targets, terminal and bootstrapped) matches finite differences") {
  // Without dropout the loss is a deterministic function of the online parameters; with SGD the
  // update is exactly -lr * gradient, which we compare with central differences of the loss.
  DqnConfig cfg;
  cfg.hidden = {6, 5};
  cfg.dropout = 0.0;
  cfg.input_dropout = 0.0;
  cfg.optimizer.kind = OptimizerKind::sgd;
  cfg.optimizer.learning_rate = 1e-3;
  cfg.discount = 0.9;
  cfg.n_step = 1;
  cfg.huber_delta = 1.0;
  cfg.learning_starts = 1000000;  // no automatic training
  const RoomsGeometry g = RoomsGeometry::two_rooms();
  Dqn dqn(g, cfg, 77);
  Rng rng(3);
  // Transitions with large and small TD errors (both Huber branches), terminal and not.
  for (int i = 0; i < 12; ++i) {
    ContinuousTransition t;
    t.state = {0.05 + 0.1 * rng.below(10), 0.05 + 0.1 * rng.below(10)};
    t.action = rng.below4();
    t.reward = i % 3 == 0 ? 10.0 : (i % 3 == 1 ? -1.0 : -0.2);
    t.next_state = {0.05 + 0.1 * rng.below(10), 0.05 + 0.1 * rng.below(10)};
    t.terminated = i % 4 == 0;
    t.truncated = i % 4 == 2;
    dqn.learn(t, 0);
  }
  REQUIRE(dqn.buffer().size() == 12);
  std::vector<int> slots(12);
  for (int i = 0; i < 12; ++i) slots[static_cast<std::size_t>(i)] = i;

  // Reference loss, written independently of Dqn::train_on.
  const Mlp target = dqn.target();
  auto loss_of = [&](const Mlp& net) {
    double total = 0.0;
    for (const int s : slots) {
      const StoredTransition& t = dqn.buffer()[s];
      const std::array<Vec2, 1> p{t.state};
      const std::array<Vec2, 1> pn{t.next_state};
      const double q = net.forward(dqn.encode(p))(t.action, 0);
      const double y = t.terminated
                           ? t.reward
                           : t.reward + std::pow(0.9, t.steps) * target.forward(dqn.encode(pn)).col(0).maxCoeff();
      const double d = q - y;
      total += std::abs(d) <= 1.0 ? 0.5 * d * d : std::abs(d) - 0.5;
    }
    return total / static_cast<double>(slots.size());
  };
  Mlp probe = dqn.online();
  const Mlp before = dqn.online();
  const double reported = dqn.train_on(slots);
  CHECK(reported == doctest::Approx(loss_of(before)).epsilon(1e-12));
  const double h = 1e-6;
  double worst = 0.0;
  for (int l = 0; l < probe.num_layers(); ++l) {
    for (Eigen::Index i = 0; i < probe.weights()[l].size(); ++i) {
      double& theta = probe.weights()[l].data()[i];
      const double saved = theta;
      theta = saved + h;
      const double up = loss_of(probe);
      theta = saved - h;
      const double down = loss_of(probe);
      theta = saved;
      const double numeric = (up - down) / (2 * h);
      const double step = before.weights()[l].data()[i] - dqn.online().weights()[l].data()[i];
      const double analytic = step / cfg.optimizer.learning_rate;
      worst = std::max(worst, std::abs(numeric - analytic) / std::max(1.0, std::abs(numeric)));
    }
  }
  CHECK(worst < 1e-5);
}

TEST_CASE("Adam's first step moves each parameter by about -lr * sign(g)") {
  Rng rng(4);
  Mlp net({2, 3, 2}, rng);
  const Mlp before = net;
  MlpGradients g = MlpGradients::zeros_like(net);
  g.weights[0](0, 0) = 0.5;
  g.weights[0](1, 1) = -2.0;
  g.biases[1][1] = 1e-3;
  OptimizerConfig cfg;
  cfg.learning_rate = 0.01;
  Optimizer adam(net, cfg);
  adam.step(net, g);
  // m^ = g, v^ = g^2 after bias correction: step = lr g / (|g| + eps).
  CHECK(net.weights()[0](0, 0) - before.weights()[0](0, 0) == doctest::Approx(-0.01).epsilon(1e-6));
  CHECK(net.weights()[0](1, 1) - before.weights()[0](1, 1) == doctest::Approx(0.01).epsilon(1e-6));
  CHECK(net.biases()[1][1] - before.biases()[1][1] == doctest::Approx(-0.01 * 1e-3 / (1e-3 + 1e-8)));
  CHECK(net.weights()[0](0, 1) == before.weights()[0](0, 1));  // zero gradient, no move
  CHECK(adam.steps() == 1);
  CHECK(parse_optimizer("sgd") == OptimizerKind::sgd);
  CHECK_THROWS_AS(parse_optimizer("rmsprop"), ConfigError);
  OptimizerConfig bad;
  bad.learning_rate = 0.0;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
}

TEST_CASE("He-uniform initialisation is seeded and bounded") {
  Rng a(5);
  Rng b(5);
  const Mlp n1({2, 16, 4}, a);
  const Mlp n2({2, 16, 4}, b);
  CHECK((n1.weights()[0] - n2.weights()[0]).cwiseAbs().maxCoeff() == 0.0);
  CHECK(n1.weights()[0].cwiseAbs().maxCoeff() <= std::sqrt(6.0 / 2.0));
  CHECK(n1.weights()[1].cwiseAbs().maxCoeff() <= std::sqrt(6.0 / 16.0));
  CHECK(n1.num_parameters() == static_cast<std::size_t>(2 * 16 + 16 + 16 * 4 + 4));
  CHECK_THROWS_AS(Mlp({2}, a), ConfigError);
  CHECK_THROWS_AS(Mlp({2, 0, 4}, a), ConfigError);
}

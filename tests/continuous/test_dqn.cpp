// DQN: epsilon schedule, n-step transitions, the target-network period, learning starts and a
// fixed-seed behavioural test that the agent learns to reach the goal.
#include <doctest/doctest.h>

#include <cmath>

#include "subgoal/continuous/dqn.hpp"
#include "subgoal/error.hpp"
#include "subgoal/sarsa.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

namespace {

ContinuousTransition step_at(Vec2 s, ActionId a, double r, Vec2 next, bool terminated = false, bool truncated = false) {
  ContinuousTransition t;
  t.state = s;
  t.action = a;
  t.reward = r;
  t.next_state = next;
  t.terminated = terminated;
  t.truncated = truncated;
  return t;
}

bool same_weights(const Mlp& a, const Mlp& b) {
  for (int l = 0; l < a.num_layers(); ++l)
    if (a.weights()[l] != b.weights()[l] || a.biases()[l] != b.biases()[l]) return false;
  return true;
}

}  // namespace

TEST_CASE("epsilon schedule and dropout rates") {
  DqnConfig c;
  c.epsilon0 = 1.0;
  c.epsilon_decay = 0.1;
  c.min_epsilon = 0.05;
  CHECK(c.epsilon(0) == 1.0);
  CHECK(c.epsilon(10) == doctest::Approx(std::exp(-1.0)));
  CHECK(c.epsilon(100) == 0.05);
  c.hidden = {8, 8};
  c.dropout = 0.2;
  c.input_dropout = 0.05;
  CHECK(c.dropout_rates() == std::vector<double>{0.05, 0.2, 0.2});
  DqnConfig bad;
  bad.dropout = 0.95;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
  bad = DqnConfig{};
  bad.hidden.clear();
  CHECK_THROWS_AS(bad.validate(), ConfigError);
  bad = DqnConfig{};
  bad.n_step = 0;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
}

TEST_CASE("n-step transitions: discounted sums, flushed at the end, truncation bootstraps") {
  DqnConfig c;
  c.n_step = 3;
  c.discount = 0.5;
  c.learning_starts = 1000000;
  Dqn dqn(RoomsGeometry::two_rooms(), c, 1);
  dqn.begin_episode({0.05, 0.05});
  const Vec2 p0{0.05, 0.05}, p1{0.15, 0.05}, p2{0.25, 0.05}, p3{0.35, 0.05}, p4{0.45, 0.05};
  dqn.learn(step_at(p0, 3, -1, p1), 3);
  dqn.learn(step_at(p1, 3, -2, p2), 3);
  CHECK(dqn.buffer().size() == 0);  // still queued
  dqn.learn(step_at(p2, 3, -4, p3), 3);
  REQUIRE(dqn.buffer().size() == 1);
  CHECK(dqn.buffer()[0].state == p0);
  CHECK(dqn.buffer()[0].reward == doctest::Approx(-1 + 0.5 * -2 + 0.25 * -4));
  CHECK(dqn.buffer()[0].next_state == p3);
  CHECK(dqn.buffer()[0].steps == 3);
  CHECK_FALSE(dqn.buffer()[0].terminated);
  // A truncation flushes the queue with shorter horizons, all bootstrapping.
  dqn.learn(step_at(p3, 3, -8, p4, false, true), 3);
  REQUIRE(dqn.buffer().size() == 4);
  CHECK(dqn.buffer()[1].state == p1);
  CHECK(dqn.buffer()[1].reward == doctest::Approx(-2 + 0.5 * -4 + 0.25 * -8));
  CHECK(dqn.buffer()[2].state == p2);
  CHECK(dqn.buffer()[2].steps == 2);
  CHECK(dqn.buffer()[3].state == p3);
  CHECK(dqn.buffer()[3].steps == 1);
  CHECK(dqn.buffer()[3].reward == -8);
  for (int i = 0; i < 4; ++i) CHECK_FALSE(dqn.buffer()[i].terminated);
  dqn.end_episode();
  // A termination: every flushed transition is terminal (no bootstrap).
  dqn.begin_episode(p2);
  dqn.learn(step_at(p2, 3, -1, p3), 3);
  dqn.learn(step_at(p3, 3, 10, p4, true), no_action);
  REQUIRE(dqn.buffer().size() == 6);
  CHECK(dqn.buffer()[4].terminated);
  CHECK(dqn.buffer()[4].reward == doctest::Approx(-1 + 0.5 * 10));
  CHECK(dqn.buffer()[5].terminated);
  CHECK(dqn.buffer()[5].steps == 1);
}

TEST_CASE("training starts after learning_starts transitions - the target refreshes every k episodes") {
  DqnConfig c;
  c.hidden = {8};
  c.n_step = 1;
  c.learning_starts = 5;
  c.batch_size = 4;
  c.target_update_episodes = 3;
  Dqn dqn(RoomsGeometry::two_rooms(), c, 2);
  const Mlp initial = dqn.online();
  for (int e = 0; e < 3; ++e) {
    dqn.begin_episode({0.05, 0.05});
    for (int i = 0; i < 3; ++i) dqn.learn(step_at({0.05, 0.05 + 0.1 * i}, 0, -1, {0.05, 0.15 + 0.1 * i}), 0);
    if (e == 0) CHECK(dqn.gradient_steps() == 0);
    if (e == 1) CHECK(dqn.gradient_steps() == 2);  // transitions 5 and 6
    if (e < 2) {
      dqn.end_episode();
      CHECK(same_weights(dqn.target(), initial));
    } else {
      CHECK_FALSE(same_weights(dqn.online(), initial));
      dqn.end_episode();  // third episode: refresh
      CHECK(same_weights(dqn.target(), dqn.online()));
    }
  }
}

TEST_CASE("acting: epsilon-greedy over the deterministic Q in the reference draw order") {
  DqnConfig c;
  c.epsilon0 = 0.0;
  Dqn dqn(RoomsGeometry::two_rooms(), c, 3);
  dqn.begin_episode({0.05, 0.05});
  const Vec2 s{0.35, 0.65};
  const auto q = dqn.q_values(s);
  int best = 0;
  for (int a = 1; a < 4; ++a)
    if (q[static_cast<std::size_t>(a)] > q[static_cast<std::size_t>(best)]) best = a;
  Rng rng(1);
  for (int i = 0; i < 10; ++i) CHECK(dqn.act(s, rng) == best);
}

TEST_CASE("behaviour: with a fixed seed the DQN learns to reach the goal") {
  // The default configuration, 50 episodes at the paper's slip 0.33. Then the greedy policy
  // (epsilon 0, no learning) in the same stochastic task: it must reach the goal in most episodes,
  // in a fraction of the steps the near-random walk of the first episodes (epsilon ~ 1) needs.
  const ContinuousRooms env;
  Dqn dqn(env.geometry(), DqnConfig{}, derive_seed(2024, 1));
  Rng rng(derive_seed(2024, 0));
  double early_steps = 0;
  int late_successes = 0;
  for (int e = 0; e < 50; ++e) {
    const EpisodeSummary s = run_episode(env, dqn, rng, 300);
    if (e < 5) early_steps += s.steps / 5.0;  // epsilon ~ 1: a near-random walk
    if (e >= 40 && s.terminated) ++late_successes;
  }
  INFO("mean length of episodes 1-5: " << early_steps << "; successes in episodes 41-50: " << late_successes);
  CHECK(late_successes >= 8);

  // Greedy evaluation: act() with epsilon forced to 0, without storing or training.
  struct Greedy {
    const Dqn& dqn;
    void begin_episode(Vec2) {}
    ActionId act(Vec2 s, Rng& r) { return epsilon_greedy(dqn.q_values(s), 0.0, r); }
    void learn(const ContinuousTransition&, ActionId) {}
    void end_episode() {}
  } greedy{dqn};
  Rng eval(99);
  int reached = 0;
  double steps = 0;
  for (int e = 0; e < 20; ++e) {
    const EpisodeSummary s = run_episode(env, greedy, eval, 300);
    reached += s.terminated ? 1 : 0;
    steps += s.steps;
  }
  INFO("greedy: " << reached << " of 20 reached the goal, mean length " << steps / 20);
  CHECK(reached >= 16);
  CHECK(steps / 20 < 0.5 * early_steps);
}

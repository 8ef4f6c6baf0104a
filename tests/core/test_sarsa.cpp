// sarsa.hpp and episode.hpp: single updates by hand for the three endings, the schedules, the
// epsilon-greedy draw order, and the order of events in the one episode loop.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/sarsa.hpp"

using namespace subgoal;
using subgoal::test::room;
using subgoal::test::same_stream;

namespace {

// The reference draw order of docs/specification.md, written from the raw 64-bit outputs: u = uniform(); if
// u < epsilon a random action (top two bits for 4 actions, floor(uniform() * n) otherwise); else
// the greedy set in action order and, only when it has several members, G[floor(uniform() |G|)].
ActionId reference_epsilon_greedy(const std::vector<double>& q, double epsilon, Rng& rng) {
  auto uniform = [&] { return static_cast<double>(rng.next() >> 11) * 0x1.0p-53; };
  const int n = static_cast<int>(q.size());
  if (uniform() < epsilon) {
    if (n == 4) return static_cast<ActionId>(rng.next() >> 62);
    return static_cast<ActionId>(std::floor(uniform() * n));
  }
  double best = q[0];
  for (double v : q) best = std::max(best, v);
  std::vector<ActionId> greedy;
  for (int a = 0; a < n; ++a)
    if (q[static_cast<std::size_t>(a)] == best) greedy.push_back(a);
  if (greedy.size() == 1) return greedy[0];
  return greedy[static_cast<std::size_t>(std::floor(uniform() * static_cast<double>(greedy.size())))];
}

Transition make(StateId s, ActionId a, double r, StateId next, bool terminated = false, bool truncated = false) {
  return {s, a, r, next, terminated, truncated};
}

}  // namespace

TEST_CASE("sarsa: hand-computed single updates for each of the three endings") {
  // gamma = 0.9, Q = 0 initially, learning rate 0.99 / (1 + 0.001 t) on the t-th update (t from 0).
  Sarsa learner(3, 4);
  REQUIRE(learner.config().discount == 0.9);

  // t = 0, terminated: target = r = 5. Q(1,2) = 0 + 0.99 (5 - 0) = 4.95.
  learner.learn(make(1, 2, 5.0, 2, /*terminated=*/true), no_action);
  CHECK(learner.q(1, 2) == doctest::Approx(4.95).epsilon(1e-15));
  CHECK(learner.updates() == 1);

  // t = 1, not terminal: target = r + gamma Q(s',a') = -1 + 0.9 * 4.95 = 3.455;
  // Q(0,0) = 0 + (0.99 / 1.001) * 3.455 = 3.42045 / 1.001 = 3.41703296703...
  learner.learn(make(0, 0, -1.0, 1), 2);
  CHECK(learner.q(0, 0) == doctest::Approx(3.4170329670329678).epsilon(1e-14));

  // t = 2, terminated although Q(s', a') = Q(1,2) = 4.95 is available: target = r = 10 only.
  // Q(0,1) = (0.99 / 1.002) * 10 = 9.88023952...  (a next action passed along is ignored)
  learner.learn(make(0, 1, 10.0, 1, /*terminated=*/true), 2);
  CHECK(learner.q(0, 1) == doctest::Approx(9.880239520958083).epsilon(1e-14));

  // t = 3, truncated by the time limit: bootstraps on Q(s', a') like a non-terminal step.
  // Q(2,1) = (0.99 / 1.003) * (-1 + 0.9 * 4.95) = 3.42045 / 1.003 = 3.41021934...
  learner.learn(make(2, 1, -1.0, 1, false, /*truncated=*/true), 2);
  CHECK(learner.q(2, 1) == doctest::Approx(3.410219341974078).epsilon(1e-14));

  // t = 4, an update of a non-zero value: Q(0,0) += (0.99/1.004) (-1 + 0.9 Q(0,1) - Q(0,0))
  // = 3.41703 + 0.98606 * (-1 + 8.89222 - 3.41703) = 7.82981...
  learner.learn(make(0, 0, -1.0, 0), 1);
  CHECK(learner.q(0, 0) == doctest::Approx(7.829812624215252).epsilon(1e-14));
  CHECK(learner.updates() == 5);

  // Untouched entries stay at the initial value.
  CHECK(learner.q(2, 3) == 0.0);
  CHECK(learner.q(1, 0) == 0.0);
  // The view shows the same table.
  const QTableView v = learner.view();
  CHECK(v.num_states == 3);
  CHECK(v.num_actions == 4);
  CHECK(v.q(0, 0) == learner.q(0, 0));
  CHECK(v.row(0)[1] == learner.q(0, 1));
}

TEST_CASE("sarsa: the t-th update uses learning rate 0.99 / (1 + 0.001 t)") {
  Schedule s;
  CHECK(s.learning_rate(0) == 0.99);
  CHECK(s.learning_rate(1) == doctest::Approx(0.99 / 1.001).epsilon(1e-15));
  CHECK(s.learning_rate(1000) == doctest::Approx(0.495).epsilon(1e-15));
  CHECK(s.learning_rate(123456) == doctest::Approx(0.99 / 124.456).epsilon(1e-15));
  // From Q = 0, a terminal update with reward 1 on a fresh entry leaves Q = lr(t) exactly.
  const int n = 2500;
  Sarsa learner(n, 1);
  for (int k = 0; k < n; ++k) learner.learn(make(k, 0, 1.0, 0, true), no_action);
  for (int k = 0; k < n; ++k) {
    CAPTURE(k);
    REQUIRE(learner.q(k, 0) == doctest::Approx(0.99 / (1.0 + 0.001 * k)).epsilon(1e-15));
  }
}

TEST_CASE("sarsa: epsilon presets default and paper-literal") {
  const Schedule def = Schedule::preset("default");
  const Schedule lit = Schedule::preset("paper-literal");
  for (int e = 0; e <= 60; ++e) {
    CAPTURE(e);
    CHECK(def.epsilon(e) == 0.3);
    CHECK(lit.epsilon(e) == doctest::Approx(0.3 * std::exp(-0.3 * e)).epsilon(1e-15));
    CHECK(def.learning_rate(e) == lit.learning_rate(e));
  }
  CHECK(lit.epsilon(0) == 0.3);
  CHECK(lit.epsilon(49) == doctest::Approx(1.2207e-07).epsilon(1e-4));  // 0.3 e^-14.7
  CHECK(Schedule::preset_names().size() == 2);
  CHECK(Schedule::preset_names()[0] == "default");
  CHECK(Schedule::preset_names()[1] == "paper-literal");
  try {
    (void)Schedule::preset("exponential");
    FAIL("accepted an unknown preset");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "schedule");
    CHECK(std::string(e.what()).find("paper-literal") != std::string::npos);
  }
  // min_epsilon floors the decay.
  Schedule floored = lit;
  floored.min_epsilon = 0.05;
  CHECK(floored.epsilon(0) == 0.3);
  CHECK(floored.epsilon(20) == 0.05);
}

TEST_CASE("sarsa: the learner takes epsilon from the schedule at each episode's start") {
  SarsaConfig cfg;
  cfg.schedule = Schedule::preset("paper-literal");
  Sarsa learner(4, 4, cfg);
  for (int e = 0; e < 10; ++e) {
    CAPTURE(e);
    CHECK(learner.episode() == e);
    learner.begin_episode(0);
    CHECK(learner.epsilon() == cfg.schedule.epsilon(e));
    CHECK(learner.view().epsilon == learner.epsilon());
    learner.end_episode();
  }
  learner.learn(make(0, 0, 1.0, 1, true), no_action);
  learner.reset();
  CHECK(learner.episode() == 0);
  CHECK(learner.updates() == 0);
  CHECK(learner.q(0, 0) == 0.0);
  CHECK(learner.epsilon() == 0.3);
}

TEST_CASE("sarsa: configuration errors name the parameter") {
  auto param_of = [](auto&& build) {
    try {
      build();
    } catch (const ConfigError& e) {
      return e.parameter();
    }
    return std::string("no error");
  };
  CHECK(param_of([] { Sarsa(0, 4); }) == "num-states");
  CHECK(param_of([] { Sarsa(3, 0); }) == "num-actions");
  CHECK(param_of([] { Sarsa(3, 17); }) == "num-actions");
  CHECK(param_of([] {
          SarsaConfig c;
          c.discount = 1.5;
          Sarsa(3, 4, c);
        }) == "discount");
  CHECK(param_of([] {
          SarsaConfig c;
          c.discount = -0.1;
          c.validate();
        }) == "discount");
  CHECK(param_of([] {
          SarsaConfig c;
          c.schedule.epsilon0 = 1.2;
          c.validate();
        }) == "epsilon");
  CHECK(param_of([] {
          SarsaConfig c;
          c.schedule.learning_rate0 = 0.0;
          c.validate();
        }) == "learning-rate");
  CHECK(param_of([] {
          SarsaConfig c;
          c.schedule.epsilon_decay = -1;
          c.validate();
        }) == "epsilon-decay");
  CHECK(param_of([] {
          SarsaConfig c;
          c.validate();
        }) == "no error");
}

TEST_CASE("sarsa: epsilon_greedy, hand cases") {
  const std::uint64_t seed = 3;
  CAPTURE(seed);
  SUBCASE("a unique maximum with epsilon 0 draws one uniform only") {
    Rng rng(seed), copy(seed);
    const double q[] = {0.0, 2.0, 1.0, -1.0};
    CHECK(epsilon_greedy(q, 0.0, rng) == 1);
    (void)copy.uniform();
    CHECK(same_stream(rng, copy));
  }
  SUBCASE("a tie {1, 2} with epsilon 0: u, then v picks 1 when v < 0.5, else 2") {
    Rng rng(seed), copy(seed);
    const double q[] = {0.0, 1.0, 1.0, 0.0};
    for (int i = 0; i < 200; ++i) {
      const ActionId a = epsilon_greedy(q, 0.0, rng);
      (void)copy.uniform();
      const double v = copy.uniform();
      CHECK(a == (v < 0.5 ? 1 : 2));
    }
    CHECK(same_stream(rng, copy));
  }
  SUBCASE("epsilon 1 with 4 actions: u then the top two bits") {
    Rng rng(seed), copy(seed);
    const double q[] = {5.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < 200; ++i) {
      const ActionId a = epsilon_greedy(q, 1.0, rng);
      (void)copy.uniform();
      CHECK(a == static_cast<ActionId>(copy.next() >> 62));
    }
    CHECK(same_stream(rng, copy));
  }
  SUBCASE("epsilon 1 with 5 actions (a transfer map): u then floor(uniform() * 5)") {
    Rng rng(seed), copy(seed);
    const double q[] = {5.0, 0.0, 0.0, 0.0, 0.0};
    int seen[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < 5000; ++i) {
      const ActionId a = epsilon_greedy(q, 1.0, rng);
      (void)copy.uniform();
      CHECK(a == static_cast<ActionId>(std::floor(copy.uniform() * 5)));
      ++seen[a];
    }
    for (int k = 0; k < 5; ++k) CHECK(seen[k] > 800);
    CHECK(same_stream(rng, copy));
  }
}

TEST_CASE("sarsa: epsilon_greedy follows the reference draw order on random tables") {
  const std::uint64_t seed = 1234;
  CAPTURE(seed);
  Rng gen(seed);
  for (int trial = 0; trial < 3000; ++trial) {
    CAPTURE(trial);
    const int n = 1 + gen.below(6);  // 1..6 actions
    std::vector<double> q(static_cast<std::size_t>(n));
    for (double& v : q) v = static_cast<double>(gen.below(3));  // values in {0,1,2}: many ties
    const double eps = gen.below(3) == 0 ? 0.0 : gen.uniform();
    const std::uint64_t draw_seed = gen.next();
    CAPTURE(n);
    CAPTURE(eps);
    CAPTURE(draw_seed);
    Rng rng(draw_seed), copy(draw_seed);
    const ActionId got = epsilon_greedy(q, eps, rng);
    const ActionId want = reference_epsilon_greedy(q, eps, copy);
    REQUIRE(got == want);
    REQUIRE(same_stream(rng, copy));
  }
}

TEST_CASE("sarsa: epsilon_greedy frequencies are epsilon/n + greedy share") {
  const std::uint64_t seed = 77;
  CAPTURE(seed);
  Rng rng(seed);
  const double q[] = {1.0, 3.0, 3.0, 0.0};
  const double eps = 0.3;
  const int n = 200000;
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) ++counts[epsilon_greedy(q, eps, rng)];
  const double expect[4] = {0.075, 0.425, 0.425, 0.075};
  for (int a = 0; a < 4; ++a) {
    CAPTURE(a);
    const double f = static_cast<double>(counts[a]) / n;
    CHECK(std::fabs(f - expect[a]) < 5 * std::sqrt(expect[a] * (1 - expect[a]) / n));
  }
}

TEST_CASE("sarsa: a behaviour override replaces epsilon-greedy and sees the view") {
  Sarsa learner(5, 4);
  learner.learn(make(3, 1, 2.0, 0, true), no_action);
  StateId seen_state = -1;
  double seen_q = 0.0;
  learner.set_behaviour([&](StateId s, const QTableView& v, Rng&) {
    seen_state = s;
    seen_q = v.q(3, 1);
    return ActionId{2};
  });
  const std::uint64_t seed = 1;
  CAPTURE(seed);
  Rng rng(seed);
  CHECK(learner.act(3, rng) == 2);
  CHECK(seen_state == 3);
  CHECK(seen_q == learner.q(3, 1));
  learner.set_behaviour({});
  // Back to epsilon-greedy over Q(3, .), with the reference draws.
  for (int i = 0; i < 50; ++i) {
    Rng copy = rng;
    const std::vector<double> row(learner.view().row(3).begin(), learner.view().row(3).end());
    CHECK(learner.act(3, rng) == reference_epsilon_greedy(row, learner.epsilon(), copy));
    CHECK(same_stream(rng, copy));
  }
}

namespace {

// Wraps Sarsa and logs every call, so the loop's order of events can be checked.
struct LoggingLearner {
  Sarsa inner;
  std::vector<std::string>* log;
  std::vector<std::pair<Transition, ActionId>> learned;
  std::vector<std::pair<StateId, ActionId>> acted;
  void begin_episode(StateId s) {
    log->push_back("begin " + std::to_string(s));
    inner.begin_episode(s);
  }
  ActionId act(StateId s, Rng& rng) {
    const ActionId a = inner.act(s, rng);
    log->push_back("act " + std::to_string(s));
    acted.emplace_back(s, a);
    return a;
  }
  void learn(const Transition& t, ActionId next) {
    log->push_back("learn");
    learned.emplace_back(t, next);
    inner.learn(t, next);
  }
  void end_episode() {
    log->push_back("end");
    inner.end_episode();
  }
  long long updates() const { return inner.updates(); }
  double q(StateId s, ActionId a) const { return inner.q(s, a); }
};

struct RecordingObserver {
  std::vector<std::string>* log;
  std::vector<Transition> steps;
  std::vector<long long> updates_seen;
  std::vector<double> q_seen;
  EpisodeSummary summary;
  void on_episode_begin(StateId s, const LoggingLearner& l) {
    log->push_back("obs-begin " + std::to_string(s));
    updates_seen.push_back(l.updates());
  }
  void on_step(const Transition& t, const LoggingLearner& l) {
    log->push_back("obs-step");
    steps.push_back(t);
    updates_seen.push_back(l.updates());
    q_seen.push_back(l.q(t.state, t.action));
  }
  void on_episode_end(const EpisodeSummary& s, const LoggingLearner&) {
    log->push_back("obs-end");
    summary = s;
  }
};

// Always takes the same action (for the terminal-step test).
struct FixedLearner {
  ActionId action = 3;
  int acts = 0;
  std::vector<std::pair<Transition, ActionId>> learned;
  void begin_episode(StateId) {}
  ActionId act(StateId, Rng&) {
    ++acts;
    return action;
  }
  void learn(const Transition& t, ActionId next) { learned.emplace_back(t, next); }
  void end_episode() {}
};
struct NullObserver {
  int steps = 0;
  void on_episode_begin(StateId, const FixedLearner&) {}
  void on_step(const Transition&, const FixedLearner&) { ++steps; }
  void on_episode_end(const EpisodeSummary&, const FixedLearner&) {}
};

}  // namespace

TEST_CASE("episode loop: order of events at a time-limit truncation") {
  const std::uint64_t seed = 17;
  CAPTURE(seed);
  const GridWorld env(room("two-rooms"));
  std::vector<std::string> log;
  LoggingLearner learner{Sarsa(env.num_states(), 4), &log, {}, {}};
  RecordingObserver obs{&log, {}, {}, {}, {}};
  Rng rng(seed);
  const int max_steps = 5;  // the goal is 19 moves away: this episode must be truncated
  const EpisodeSummary summary = run_episode(env, learner, rng, max_steps, obs);

  // begin, observers' begin, act(s0), then per step: act(s'), learn, observer; end, observers' end.
  std::vector<std::string> expect = {"begin " + std::to_string(env.map().start()),
                                     "obs-begin " + std::to_string(env.map().start()),
                                     "act " + std::to_string(env.map().start())};
  for (int t = 0; t < max_steps; ++t) {
    expect.push_back("act " + std::to_string(obs.steps.at(static_cast<std::size_t>(t)).next_state));
    expect.push_back("learn");
    expect.push_back("obs-step");
  }
  expect.push_back("end");
  expect.push_back("obs-end");
  CHECK(log == expect);

  REQUIRE(obs.steps.size() == 5);
  REQUIRE(learner.learned.size() == 5);
  for (std::size_t t = 0; t < 5; ++t) {
    CAPTURE(t);
    const Transition& tr = obs.steps[t];
    // The learner got the same transition the observer saw, and a' is the action taken next.
    CHECK(learner.learned[t].first.state == tr.state);
    CHECK(learner.learned[t].first.next_state == tr.next_state);
    CHECK(learner.learned[t].second == learner.acted[t + 1].second);
    CHECK(learner.acted[t + 1].first == tr.next_state);
    if (t + 1 < 5) {
      CHECK(obs.steps[t + 1].state == tr.next_state);
      CHECK(obs.steps[t + 1].action == learner.learned[t].second);
    }
    CHECK_FALSE(tr.terminated);
    CHECK(tr.truncated == (t == 4));  // only the last step is truncated
    // Observers see the learner after its update for this step.
    CHECK(obs.updates_seen[t + 1] == static_cast<long long>(t) + 1);
  }
  // At truncation a' is still drawn and passed to learn (it bootstraps).
  CHECK(learner.learned[4].second != no_action);
  CHECK(obs.updates_seen[0] == 0);
  CHECK(summary.steps == 5);
  CHECK(summary.truncated);
  CHECK_FALSE(summary.terminated);
  double total = 0;
  for (const auto& t : obs.steps) total += t.reward;
  CHECK(summary.total_reward == total);
  CHECK(obs.summary.steps == 5);
}

TEST_CASE("episode loop: a terminal step passes no_action and draws no next action") {
  GridWorldConfig cfg;
  cfg.slip = 0.0;
  const GridWorld env(subgoal::test::map_from("####\n#SG#\n####\n"), cfg);
  for (int max_steps : {1, 10}) {
    CAPTURE(max_steps);
    FixedLearner learner;
    NullObserver obs;
    Rng rng(1);
    const EpisodeSummary s = run_episode(env, learner, rng, max_steps, obs);
    CHECK(learner.acts == 1);  // only the first action: none at the terminal state
    REQUIRE(learner.learned.size() == 1);
    CHECK(learner.learned[0].second == no_action);
    CHECK(learner.learned[0].first.terminated);
    CHECK_FALSE(learner.learned[0].first.truncated);  // terminated wins even on the last step
    CHECK(learner.learned[0].first.reward == 10.0);
    CHECK(s.steps == 1);
    CHECK(s.terminated);
    CHECK_FALSE(s.truncated);
    CHECK(s.total_reward == 10.0);
    CHECK(obs.steps == 1);
  }
}

TEST_CASE("episode loop: SARSA through run_episode equals a hand-written replay of the reference stream") {
  // Differential: the same episodes written out from docs/specification.md (draw order, dynamics, update),
  // compared bit for bit with the library.
  const std::uint64_t seed = 2718;
  CAPTURE(seed);
  const GridWorld env(room("two-rooms"));
  const GridMap& m = env.map();
  SarsaConfig cfg;
  cfg.schedule = Schedule::preset("paper-literal");
  Sarsa learner(env.num_states(), 4, cfg);
  Rng rng(seed), ref_rng(seed);
  std::vector<double> q(static_cast<std::size_t>(env.num_states() * 4), 0.0);
  long long t_global = 0;
  struct NoObserver {
    void on_episode_begin(StateId, const Sarsa&) {}
    void on_step(const Transition&, const Sarsa&) {}
    void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
  } none;
  for (int e = 0; e < 30; ++e) {
    CAPTURE(e);
    const EpisodeSummary got = run_episode(env, learner, rng, 100, none);
    // The reference episode.
    const double eps = 0.3 * std::exp(-0.3 * e);
    auto row = [&](StateId s) { return std::vector<double>(q.begin() + s * 4, q.begin() + s * 4 + 4); };
    StateId s = m.start();
    ActionId a = reference_epsilon_greedy(row(s), eps, ref_rng);
    int steps = 0;
    double total = 0.0;
    bool terminated = false;
    for (int t = 0; t < 100; ++t) {
      const double u = static_cast<double>(ref_rng.next() >> 11) * 0x1.0p-53;
      const int dir = u < 0.33 ? static_cast<int>(ref_rng.next() >> 62) : a;
      const StepResult r = env.deterministic_step(s, dir);
      const ActionId next = r.terminated ? no_action : reference_epsilon_greedy(row(r.next_state), eps, ref_rng);
      const double target =
          r.terminated ? r.reward : r.reward + 0.9 * q[static_cast<std::size_t>(r.next_state * 4 + next)];
      double& entry = q[static_cast<std::size_t>(s * 4 + a)];
      entry += 0.99 / (1.0 + 0.001 * static_cast<double>(t_global)) * (target - entry);
      ++t_global;
      ++steps;
      total += r.reward;
      if (r.terminated) {
        terminated = true;
        break;
      }
      s = r.next_state;
      a = next;
    }
    CHECK(got.steps == steps);
    CHECK(got.total_reward == total);
    CHECK(got.terminated == terminated);
    CHECK(got.truncated == !terminated);
    REQUIRE(same_stream(rng, ref_rng));
  }
  for (StateId s = 0; s < env.num_states(); ++s)
    for (ActionId a = 0; a < 4; ++a) REQUIRE(learner.q(s, a) == q[static_cast<std::size_t>(s * 4 + a)]);
  CHECK(learner.updates() == t_global);
}

TEST_CASE("sarsa: behaviour with fixed seeds - SARSA learns to reach the goal in an open room") {
  // A 6x6 open room, goal 10 moves from the start, the paper's dynamics and schedule (default
  // preset). (On two-rooms, gamma = 0.9 and the decaying learning rate make 300 episodes too few
  // for a reliable greedy path, so the behavioural claim is made where it is robust.)
  const auto open_room = subgoal::test::map_from(
      "name open-v1\n########\n#S.....#\n#......#\n#......#\n#......#\n#......#\n#.....G#\n########\n");
  for (std::uint64_t seed : {1ULL, 2ULL, 3ULL, 4ULL, 5ULL}) {
    CAPTURE(seed);
    const GridWorld env(open_room);
    Sarsa learner(env.num_states(), 4);
    Rng rng(seed);
    struct Counter {
      void on_episode_begin(StateId, const Sarsa&) {}
      void on_step(const Transition&, const Sarsa&) {}
      void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
    } none;
    double early = 0.0, late = 0.0;
    int late_goals = 0;
    for (int e = 0; e < 200; ++e) {
      const EpisodeSummary s = run_episode(env, learner, rng, 100, none);
      if (e < 20) early += s.steps;
      if (e >= 180) {
        late += s.steps;
        late_goals += s.terminated;
      }
    }
    CAPTURE(early / 20);
    CAPTURE(late / 20);
    // Measured: first 20 episodes 40-53 steps, last 20 about 19-24 (optimal 10 without noise).
    CHECK(late < 0.75 * early);
    CHECK(late / 20 < 30.0);
    CHECK(late_goals == 20);
    // The greedy policy without slip walks from the start to the goal (10 moves at best).
    GridWorldConfig det;
    det.slip = 0.0;
    const GridWorld clean(open_room, det);
    StateId s = clean.map().start();
    int steps = 0;
    Rng unused(0);
    while (s != clean.map().goal() && steps < 40) {
      s = clean.deterministic_step(s, epsilon_greedy(learner.view().row(s), 0.0, unused)).next_state;
      ++steps;
    }
    CAPTURE(steps);
    CHECK(s == clean.map().goal());
    CHECK(steps >= 10);
    CHECK(steps <= 14);
  }
}

// The four option learners: hand-computed updates for every learner and each of the three endings
// (the option terminates, the episode terminates, the episode is truncated), driven in the order
// run_episode uses (act(s') before learn(t)); and the reduction to plain SARSA / Q-learning when
// only primitives exist.
//
// Fixture (tests/options/fixtures.hpp): the corridor 0 1 2 3 4(G), options 0-3 primitives,
// 4 = "to-2" (I = {0, 1}, right), 5 = "east" (I = {0..3}, right, beta = (0, 0, 0.5, 0, 1)).
// gamma = 0.9, constant learning rate 0.5, option policies fixed.
#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/sarsa.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

static_assert(EpisodeLearner<OptionLearner>);

namespace {

/// Q(0,4) = 1 (the unique best at 0); Q(1,.) = (0,0,0,2,1.5,0.5); Q(2,.) = (0,0,0,3,-,1).
OptionLearner make(LearnerKind kind, double epsilon = 0.0) {
  OptionLearner l(corridor_options(), hand_config(kind, epsilon));
  l.set_q(0, 4, 1.0);
  l.set_q(1, 3, 2.0);
  l.set_q(1, 4, 1.5);
  l.set_q(1, 5, 0.5);
  l.set_q(2, 3, 3.0);
  l.set_q(2, 5, 1.0);
  return l;
}

/// The first seed whose generator makes an epsilon = 1 choice among n options land on `index`
/// (draws: uniform(), then below(n), or below4() when n = 4).
std::uint64_t seed_for_first_choice(int n, int index) {
  for (std::uint64_t seed = 1;; ++seed) {
    Rng r(seed);
    r.uniform();
    if ((n == 4 ? r.below4() : r.below(n)) == index) return seed;
  }
}

Transition step(StateId s, ActionId a, double r, StateId next, bool terminated = false, bool truncated = false) {
  return Transition{s, a, r, next, terminated, truncated};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Intra-option SARSA

TEST_CASE("intra-option SARSA: the executing option terminates at its subgoal") {
  OptionLearner l = make(LearnerKind::intra_option_sarsa);
  Rng rng(1);
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  REQUIRE(l.current_option() == 4);  // Q(0,4) = 1 is the unique best

  // Step 0 -> 1. act(1): to-2 continues (beta(1) = 0); the behaviour's pick at 1 is 3 (Q = 2).
  CHECK(l.act(1, rng) == 3);
  l.learn(step(0, 3, -1.0, 1), 3);
  // Consistent with "right" at 0: primitive 3, to-2 and east.
  CHECK(l.q(0, 3) == doctest::Approx(0.4));     // target -1 + 0.9 Q(1,3) = 0.8 (beta = 1)
  CHECK(l.q(0, 4) == doctest::Approx(0.675));   // target -1 + 0.9 Q(1,4) = 0.35 (beta = 0)
  CHECK(l.q(0, 5) == doctest::Approx(-0.275));  // target -1 + 0.9 Q(1,5) = -0.55 (beta = 0)
  CHECK(l.q(0, 2) == 0.0);                      // "left" is not consistent
  CHECK(l.current_option() == 4);

  // Step 1 -> 2. act(2): to-2 terminates (beta(2) = 1); the behaviour picks 3 (Q(2,3) = 3).
  CHECK(l.act(2, rng) == 3);
  l.learn(step(1, 3, -1.0, 2), 3);
  CHECK(l.q(1, 3) == doctest::Approx(1.85));  // target -1 + 0.9 * 3 = 1.7
  CHECK(l.q(1, 4) == doctest::Approx(1.6));   // beta(2) = 1: target -1 + 0.9 Q(2, o_next = 3) = 1.7
  // east: beta(2) = 0.5: target -1 + 0.9 (0.5 Q(2,5) + 0.5 Q(2,3)) = -1 + 0.9 * 2 = 0.8.
  CHECK(l.q(1, 5) == doctest::Approx(0.65));
  CHECK(l.current_option() == 3);
  CHECK(l.updates() == 2);
  CHECK(l.option_starts()[4] == 1);
  CHECK(l.option_starts()[3] == 1);
}

TEST_CASE("intra-option SARSA: the episode terminates (no bootstrap)") {
  OptionLearner l = make(LearnerKind::intra_option_sarsa);
  l.set_q(3, 5, 1.0);
  Rng rng(1);
  l.begin_episode(3);
  REQUIRE(l.act(3, rng) == 3);
  REQUIRE(l.current_option() == 5);
  l.learn(step(3, 3, 10.0, 4, true), no_action);  // into the goal: act() is not called
  CHECK(l.q(3, 3) == doctest::Approx(5.0));       // target 10
  CHECK(l.q(3, 5) == doctest::Approx(5.5));       // target 10
  CHECK(l.q(3, 4) == 0.0);                        // to-2 cannot start at 3
  l.end_episode();
  CHECK(l.current_option() == no_option);
  CHECK(l.episode() == 1);
}

TEST_CASE("intra-option SARSA: the episode is truncated (bootstrap as usual)") {
  OptionLearner l = make(LearnerKind::intra_option_sarsa);
  Rng rng(1);
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  CHECK(l.act(1, rng) == 3);  // the loop calls act(s') at a truncation too
  l.learn(step(0, 3, -1.0, 1, false, true), 3);
  CHECK(l.q(0, 3) == doctest::Approx(0.4));
  CHECK(l.q(0, 4) == doctest::Approx(0.675));
  CHECK(l.q(0, 5) == doctest::Approx(-0.275));
  l.end_episode();
  CHECK(l.current_option() == no_option);
}

TEST_CASE("intra-option SARSA: o_next is the behaviour's pick, drawn even while the option continues") {
  const std::uint64_t seed = seed_for_first_choice(6, 4);
  OptionLearner l = make(LearnerKind::intra_option_sarsa, 1.0);  // epsilon 1: every pick random
  Rng rng(seed), mirror(seed);
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  REQUIRE(l.current_option() == 4);
  mirror.uniform();
  mirror.below(6);
  // act(1): no termination draw (beta = 0), then the counterfactual pick among the 6 options at 1.
  l.act(1, rng);
  mirror.uniform();
  const OptionId pick = mirror.below(6);
  const double q1[] = {0.0, 0.0, 0.0, 2.0, 1.5, 0.5};
  l.learn(step(0, 3, -1.0, 1), 3);
  CHECK(l.current_option() == 4);
  CHECK(l.q(0, 3) == doctest::Approx(0.5 * (-1.0 + 0.9 * q1[pick])));
  CHECK(l.q(0, 4) == doctest::Approx(0.675));  // beta = 0: the pick does not enter
  CHECK(rng.next() == mirror.next());          // exactly the documented draws were made
}

// ---------------------------------------------------------------------------------------------
// Intra-option Q-learning (epsilon 1, so that the behaviour's picks differ from the max)

TEST_CASE("intra-option Q-learning: the executing option terminates - targets use the max") {
  OptionLearner l = make(LearnerKind::intra_option_q_learning, 1.0);
  Rng rng(seed_for_first_choice(6, 4));
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  REQUIRE(l.current_option() == 4);
  l.act(1, rng);  // to-2 continues; Q-learning draws no counterfactual pick
  l.learn(step(0, 3, -1.0, 1), 3);
  CHECK(l.q(0, 3) == doctest::Approx(0.4));  // -1 + 0.9 max Q(1,.) = 0.8
  CHECK(l.q(0, 4) == doctest::Approx(0.675));
  CHECK(l.q(0, 5) == doctest::Approx(-0.275));
  const ActionId a = l.act(2, rng);  // to-2 terminates; a random option starts at 2
  CHECK(l.current_option() == 4);    // committed by learn, not by act
  l.learn(step(1, 3, -1.0, 2), a);
  CHECK(l.q(1, 3) == doctest::Approx(1.85));  // -1 + 0.9 max Q(2,.) = 1.7, whatever was picked
  CHECK(l.q(1, 4) == doctest::Approx(1.6));
  CHECK(l.q(1, 5) == doctest::Approx(0.65));  // -1 + 0.9 (0.5 Q(2,5) + 0.5 max Q(2,.))
  CHECK(l.current_option() != 4);
}

TEST_CASE("intra-option Q-learning: the episode terminates") {
  OptionLearner l = make(LearnerKind::intra_option_q_learning);
  l.set_q(3, 5, 1.0);
  Rng rng(1);
  l.begin_episode(3);
  REQUIRE(l.act(3, rng) == 3);
  l.learn(step(3, 3, 10.0, 4, true), no_action);
  CHECK(l.q(3, 3) == doctest::Approx(5.0));
  CHECK(l.q(3, 5) == doctest::Approx(5.5));
}

TEST_CASE("intra-option Q-learning: the episode is truncated") {
  OptionLearner l = make(LearnerKind::intra_option_q_learning, 1.0);
  Rng rng(seed_for_first_choice(6, 4));
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  l.act(1, rng);
  l.learn(step(0, 3, -1.0, 1, false, true), 3);
  CHECK(l.q(0, 3) == doctest::Approx(0.4));
  CHECK(l.q(0, 4) == doctest::Approx(0.675));
  CHECK(l.q(0, 5) == doctest::Approx(-0.275));
}

// ---------------------------------------------------------------------------------------------
// SMDP SARSA

TEST_CASE("SMDP SARSA: the option terminates: R + gamma^k Q(s', o')") {
  OptionLearner l = make(LearnerKind::smdp_sarsa);
  l.set_q(3, 5, 4.0);
  Rng rng(1);
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  REQUIRE(l.current_option() == 4);
  CHECK(l.act(1, rng) == 3);
  l.learn(step(0, 3, -1.0, 1), 3);
  CHECK(l.q(0, 4) == 1.0);  // nothing is updated while the option runs
  CHECK(l.q(0, 3) == 0.0);
  CHECK(l.updates() == 0);
  CHECK(l.act(2, rng) == 3);  // to-2 ends at 2; the behaviour picks primitive 3
  l.learn(step(1, 3, -1.0, 2), 3);
  // R = -1 - 0.9 = -1.9, gamma^2 = 0.81: target -1.9 + 0.81 Q(2,3) = 0.53; Q = 1 + 0.5 (0.53 - 1).
  CHECK(l.q(0, 4) == doctest::Approx(0.765));
  CHECK(l.q(1, 4) == 1.5);  // SMDP learning updates the starting state only
  CHECK(l.updates() == 1);
  CHECK(l.current_option() == 3);
  // A primitive is a one-step option: plain SARSA, toward -1 + 0.9 Q(3, east) = -1 + 0.9 * 4 = 2.6.
  CHECK(l.act(3, rng) == 3);
  CHECK(l.current_option() == 3);
  l.learn(step(2, 3, -1.0, 3), 3);
  CHECK(l.current_option() == 5);
  CHECK(l.q(2, 3) == doctest::Approx(2.8));
}

TEST_CASE("SMDP SARSA: the episode terminates inside the option: R only") {
  OptionLearner l = make(LearnerKind::smdp_sarsa);
  l.set_q(2, 5, 5.0);
  Rng rng(1);
  l.begin_episode(2);
  REQUIRE(l.act(2, rng) == 3);
  REQUIRE(l.current_option() == 5);
  CHECK(l.act(3, rng) == 3);  // east continues at 3 (beta = 0)
  l.learn(step(2, 3, -1.0, 3), 3);
  l.learn(step(3, 3, 10.0, 4, true), no_action);
  // R = -1 + 0.9 * 10 = 8: Q(2,5) = 5 + 0.5 (8 - 5).
  CHECK(l.q(2, 5) == doctest::Approx(6.5));
  CHECK(l.q(3, 5) == 0.0);
  CHECK(l.updates() == 1);
}

TEST_CASE("SMDP SARSA: truncated while the option runs: bootstrap on Q(s', o)") {
  OptionLearner l = make(LearnerKind::smdp_sarsa);
  Rng rng(1);
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  l.act(1, rng);
  l.learn(step(0, 3, -1.0, 1, false, true), 3);
  CHECK(l.q(0, 4) == doctest::Approx(0.675));  // -1 + 0.9 Q(1,4) = 0.35
  l.end_episode();
  SUBCASE("truncated just as the option ends: bootstrap on the option picked at s'") {
    l.set_q(1, 4, 5.0);
    l.begin_episode(1);
    REQUIRE(l.act(1, rng) == 3);
    REQUIRE(l.current_option() == 4);
    CHECK(l.act(2, rng) == 3);
    l.learn(step(1, 3, -1.0, 2, false, true), 3);
    CHECK(l.q(1, 4) == doctest::Approx(3.35));  // -1 + 0.9 Q(2,3) = 1.7
  }
}

// ---------------------------------------------------------------------------------------------
// SMDP Q-learning (epsilon 1: the option picked at s' is random, the target uses the max)

TEST_CASE("SMDP Q-learning: the option terminates: R + gamma^k max Q(s', .)") {
  OptionLearner l = make(LearnerKind::smdp_q_learning, 1.0);
  Rng rng(seed_for_first_choice(6, 4));
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  REQUIRE(l.current_option() == 4);
  l.act(1, rng);
  l.learn(step(0, 3, -1.0, 1), 3);
  const ActionId a = l.act(2, rng);
  l.learn(step(1, 3, -1.0, 2), a);
  CHECK(l.q(0, 4) == doctest::Approx(0.765));  // -1.9 + 0.81 * max(3, 1) = 0.53
}

TEST_CASE("SMDP Q-learning: the episode terminates inside the option") {
  OptionLearner l = make(LearnerKind::smdp_q_learning);
  l.set_q(2, 5, 5.0);
  Rng rng(1);
  l.begin_episode(2);
  REQUIRE(l.act(2, rng) == 3);
  l.act(3, rng);
  l.learn(step(2, 3, -1.0, 3), 3);
  l.learn(step(3, 3, 10.0, 4, true), no_action);
  CHECK(l.q(2, 5) == doctest::Approx(6.5));
}

TEST_CASE("SMDP Q-learning: truncated while the option runs") {
  OptionLearner l = make(LearnerKind::smdp_q_learning, 1.0);
  Rng rng(seed_for_first_choice(6, 4));
  l.begin_episode(0);
  REQUIRE(l.act(0, rng) == 3);
  l.act(1, rng);
  l.learn(step(0, 3, -1.0, 1, false, true), 3);
  // The option goes on from s' = 1: Q(1, to-2) = 1.5, not max Q(1,.) = 2.
  CHECK(l.q(0, 4) == doctest::Approx(0.675));
}

// ---------------------------------------------------------------------------------------------
// Reductions and use with run_episode

TEST_CASE("with primitives only, the SARSA learners are subgoal::Sarsa, draw for draw") {
  const GridWorld env(load_benchmark_room("two-rooms"));
  SarsaConfig sarsa;  // the project defaults: gamma 0.9, lr 0.99 / (1 + 0.001 t), epsilon 0.3
  for (LearnerKind kind : {LearnerKind::intra_option_sarsa, LearnerKind::smdp_sarsa}) {
    CAPTURE(learner_name(kind));
    Sarsa reference(env.num_states(), 4, sarsa);
    OptionLearnerConfig config;
    config.kind = kind;
    config.sarsa = sarsa;
    OptionLearner learner(OptionSet(env.num_states(), 4), config);
    Rng a(5), b(5);
    for (int e = 0; e < 20; ++e) {
      const EpisodeSummary x = run_episode(env, reference, a, 100);
      const EpisodeSummary y = run_episode(env, learner, b, 100);
      REQUIRE(x.steps == y.steps);
    }
    for (StateId s = 0; s < env.num_states(); ++s)
      for (ActionId act = 0; act < 4; ++act) REQUIRE(learner.q(s, act) == reference.q(s, act));
    CHECK(learner.updates() == reference.updates());
  }
}

TEST_CASE("with primitives only, intra-option and SMDP Q-learning coincide") {
  const GridWorld env(load_benchmark_room("two-rooms"));
  OptionLearnerConfig config;
  config.kind = LearnerKind::intra_option_q_learning;
  OptionLearner intra(OptionSet(env.num_states(), 4), config);
  config.kind = LearnerKind::smdp_q_learning;
  OptionLearner smdp(OptionSet(env.num_states(), 4), config);
  Rng a(9), b(9);
  for (int e = 0; e < 20; ++e) run_episode(env, intra, a, 100), run_episode(env, smdp, b, 100);
  for (StateId s = 0; s < env.num_states(); ++s)
    for (ActionId act = 0; act < 4; ++act) REQUIRE(intra.q(s, act) == smdp.q(s, act));
}

TEST_CASE("every learner runs episodes through run_episode and is reproducible") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  OptionSet set(env.num_states(), 4);
  const StateId init[] = {0, 1, 2, 3, 4, 5, 6, 7};
  set.add(Option::to_subgoal(*env.map().state_at({3, 6}), init, env.num_states(), 4));
  for (std::string_view name : learner_names()) {
    CAPTURE(name);
    OptionLearnerConfig config;
    config.kind = parse_learner(name);
    OptionLearner x(set, config), y(set, config);
    Rng a(3), b(3);
    for (int e = 0; e < 5; ++e) CHECK(run_episode(env, x, a, 500).steps == run_episode(env, y, b, 500).steps);
    CHECK(x.option_starts() == y.option_starts());
    CHECK(x.options() == y.options());  // learned option policies too
  }
  CHECK_THROWS_AS(parse_learner("sarsa"), ConfigError);
}

TEST_CASE("online option-policy learning continues from the values it is given") {
  OptionSet set(5, 4);
  const StateId init[] = {0, 1};
  set.add(Option::to_subgoal(2, init, 5, 4));
  OptionPolicyConfig pc;
  pc.learning_rate = 0.5;
  // Values from "experience": 1 -> 2 and 0 -> 1 by "right".
  const std::vector<Transition> log = {step(1, 3, -1, 2), step(0, 3, -1, 1)};
  pc.replay_passes = 3;
  const OptionPolicyLearner values = learn_option_policies(set, log, pc);
  REQUIRE(set[4].greedy_actions(0) == std::vector<ActionId>{3});
  OptionLearnerConfig config = hand_config(LearnerKind::intra_option_sarsa, 0.0);
  config.learn_option_policies = true;
  config.option_policy = pc;
  // A wall bump at 0 ("up") is then learned online.
  auto bump = [&](OptionLearner& l) {
    Rng rng(1);
    l.begin_episode(0);
    l.act(0, rng);
    l.act(0, rng);
    l.learn(step(0, 0, -10, 0), 0);
    return l.options()[4].greedy_actions(0);
  };
  OptionLearner warm(set, config, values);
  CHECK(bump(warm) == std::vector<ActionId>{3});  // "right" keeps its learned value
  OptionLearner cold(set, config);
  CHECK(bump(cold) != std::vector<ActionId>{3});  // from zero values the bump's own update wins
  OptionSet other(5, 4);
  CHECK_THROWS_AS(OptionLearner(other, config, values), ConfigError);
}

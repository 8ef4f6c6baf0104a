// Option, OptionSet and execute_option.
#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "subgoal/error.hpp"
#include "subgoal/options/option.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

TEST_CASE("a primitive option is one step of its action everywhere") {
  const Option o = Option::primitive(2, 5, 4);
  CHECK(o.is_primitive());
  CHECK(o.primitive_action() == 2);
  CHECK(o.subgoal() == -1);
  CHECK(o.initiation_set().size() == 5);
  Rng rng(1);
  const Rng before = rng;
  for (StateId s = 0; s < 5; ++s) {
    CHECK(o.can_start(s));
    CHECK(o.termination(s) == 1.0);
    CHECK(o.terminates(s, rng));
    CHECK(o.act(s, rng) == 2);
    CHECK(o.consistent(s, 2));
    CHECK_FALSE(o.consistent(s, 3));
  }
  // Deterministic options consume no random numbers.
  Rng copy = before;
  CHECK(rng.next() == copy.next());
}

TEST_CASE("a subgoal option terminates at its subgoal and outside its initiation set") {
  const StateId init[] = {3, 1, 2, 1};  // unsorted, a duplicate and the subgoal itself
  const Option o = Option::to_subgoal(2, init, 5, 4);
  CHECK(o.name() == "subgoal-2");
  CHECK(o.subgoal() == 2);
  CHECK(o.initiation_set() == std::vector<StateId>{1, 3});
  CHECK_FALSE(o.can_start(2));
  CHECK(o.termination(0) == 1.0);
  CHECK(o.termination(1) == 0.0);
  CHECK(o.termination(2) == 1.0);
  CHECK(o.termination(3) == 0.0);
  CHECK(o.termination(4) == 1.0);
  // Uniform policy until one is set: every action is consistent and greedy.
  CHECK(o.greedy_actions(1) == std::vector<ActionId>{0, 1, 2, 3});
  CHECK(o.consistent(1, 0));
  CHECK_FALSE(o.consistent(0, 0));  // 0 is not in I
}

TEST_CASE("policy and termination draws follow the documented order") {
  Option o = corridor_east();
  SUBCASE("stochastic termination draws one uniform()") {
    Rng a(7), b(7);
    const bool ends = o.terminates(2, a);
    CHECK(ends == (b.uniform() < 0.5));
    CHECK(a.next() == b.next());
  }
  SUBCASE("a stochastic policy draws by inverse CDF in action order") {
    const double row[] = {0.25, 0.0, 0.5, 0.25};
    o.set_policy_row(1, row);
    for (std::uint64_t seed = 1; seed < 50; ++seed) {
      Rng a(seed), b(seed);
      const double u = b.uniform();
      const ActionId expected = u < 0.25 ? 0 : (u < 0.75 ? 2 : 3);
      CHECK(o.act(1, a) == expected);
    }
    CHECK(o.greedy_actions(1) == std::vector<ActionId>{2});
    CHECK_FALSE(o.consistent(1, 1));
  }
  SUBCASE("set_greedy_policy splits the mass over ties") {
    const double values[] = {1.0, 3.0, 3.0 - 1e-12, 2.0};
    o.set_greedy_policy(1, values);
    CHECK(o.probability(1, 1) == 1.0);
    o.set_greedy_policy(1, values, 1e-9);
    CHECK(o.probability(1, 1) == 0.5);
    CHECK(o.probability(1, 2) == 0.5);
  }
}

TEST_CASE("options reject malformed input with ConfigError") {
  const StateId init[] = {0};
  CHECK_THROWS_AS(Option::primitive(4, 5, 4), ConfigError);
  CHECK_THROWS_AS(Option::to_subgoal(5, init, 5, 4), ConfigError);
  const StateId bad[] = {7};
  CHECK_THROWS_AS(Option::to_subgoal(1, bad, 5, 4), ConfigError);
  CHECK_THROWS_AS(Option("x", init, {0, 1, 1}, std::vector<double>(20, 0.25), 5, 4), ConfigError);        // beta size
  CHECK_THROWS_AS(Option("x", init, {0, 1, 1, 1, 2}, std::vector<double>(20, 0.25), 5, 4), ConfigError);  // beta > 1
  CHECK_THROWS_AS(Option("x", init, {0, 1, 1, 1, 1}, std::vector<double>(20, 0.3), 5, 4),
                  ConfigError);  // not a distribution
  Option o = corridor_east();
  const double row[] = {0.5, 0.6, 0.0, 0.0};
  CHECK_THROWS_AS(o.set_policy_row(1, row), ConfigError);
}

TEST_CASE("an option set lists the primitives first and what is available where") {
  OptionSet set = corridor_options();
  CHECK(set.size() == 6);
  CHECK(set.num_extended() == 2);
  CHECK(set[3].primitive_action() == 3);
  CHECK(set[4].name() == "subgoal-2");
  CHECK(set[5].name() == "east");
  std::vector<OptionId> ids;
  set.available(0, ids);
  CHECK(ids == std::vector<OptionId>{0, 1, 2, 3, 4, 5});
  set.available(2, ids);
  CHECK(ids == std::vector<OptionId>{0, 1, 2, 3, 5});
  set.available(4, ids);
  CHECK(ids == std::vector<OptionId>{0, 1, 2, 3});
  CHECK_THROWS_AS(set.add(Option::primitive(0, 5, 4)), ConfigError);
  CHECK_THROWS_AS(set.add(Option::to_subgoal(1, std::vector<StateId>{0}, 6, 4)), ConfigError);
}

TEST_CASE("execute_option reports each of the three endings with gamma^k discounting") {
  const GridWorld env = deterministic_corridor();
  Rng rng(3);
  SUBCASE("the option terminates at its subgoal") {
    const OptionOutcome out = execute_option(env, corridor_to_two(), 0, rng, 0.9, 100);
    CHECK(out.ended_by == OptionEnd::option_terminated);
    CHECK(out.next_state == 2);
    CHECK(out.duration == 2);
    CHECK(out.discounted_return == doctest::Approx(-1.0 - 0.9).epsilon(1e-15));
  }
  SUBCASE("the episode terminates inside the option") {
    // east from 3: one step into the goal, reward +10.
    const OptionOutcome out = execute_option(env, corridor_east(), 3, rng, 0.9, 100);
    CHECK(out.ended_by == OptionEnd::episode_terminated);
    CHECK(out.next_state == 4);
    CHECK(out.duration == 1);
    CHECK(out.discounted_return == 10.0);
  }
  SUBCASE("the step budget runs out") {
    const OptionOutcome out = execute_option(env, corridor_to_two(), 0, rng, 0.5, 1);
    CHECK(out.ended_by == OptionEnd::step_limit);
    CHECK(out.next_state == 1);
    CHECK(out.duration == 1);
    CHECK(out.discounted_return == -1.0);
  }
  SUBCASE("east may stop half-way: a draw decides at state 2") {
    Rng a(11), b(11);
    const OptionOutcome out = execute_option(env, corridor_east(), 0, a, 0.9, 100);
    // Draws: none at 1 (beta 0), uniform() at 2 (beta 0.5); the slip-free steps draw uniform() each.
    b.uniform();  // step 0 -> 1
    b.uniform();  // step 1 -> 2
    const bool stops = b.uniform() < 0.5;
    if (stops) {
      CHECK(out.ended_by == OptionEnd::option_terminated);
      CHECK(out.next_state == 2);
    } else {
      CHECK(out.ended_by == OptionEnd::episode_terminated);
      CHECK(out.next_state == 4);
      CHECK(out.discounted_return == doctest::Approx(-1 - 0.9 - 0.81 + 0.729 * 10).epsilon(1e-15));
    }
  }
  CHECK_THROWS_AS(execute_option(env, corridor_to_two(), 3, rng, 0.9, 10), std::invalid_argument);
  CHECK_THROWS_AS(execute_option(env, corridor_to_two(), 0, rng, 0.9, 0), std::invalid_argument);
}

// grid_world.hpp: dynamics, rewards, slip model, teleports, transfers, resets, the model P[s][a],
// and the draw order of the reference random stream.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/grid_world.hpp"

using namespace subgoal;
using subgoal::test::id;
using subgoal::test::room;

namespace {

constexpr double slips[] = {0.0, 0.1, 0.33, 0.5, 1.0};

// Naive model of the dynamics in docs/specification.md, from the map geometry alone: move one cell; a wall or the
// edge means stay with the wall reward; entering a teleport source lands on its target; entering
// the goal gives the goal reward and terminates; action 4 is the transfer action (at its source
// it jumps, elsewhere it is a no-op step).
StepResult naive_move(const GridMap& m, StateId s, int a, const GridWorldConfig& cfg) {
  const Cell here = m.cell(s);
  Cell target = here;
  if (a == 4) {
    for (const Jump& j : m.transfers())
      if (j.from == here) target = j.to;
    if (target == here) return {s, cfg.step_reward, false};
  } else {
    const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
    target = {here.row + dr[a], here.col + dc[a]};
    if (!m.in_bounds(target) || m.is_wall(target)) return {s, cfg.wall_reward, false};
  }
  for (const Jump& t : m.teleports())
    if (t.from == target) target = t.to;
  const StateId next = *m.state_at(target);
  if (next == m.goal()) return {next, cfg.goal_reward, true};
  return {next, cfg.step_reward, false};
}

using Key = std::tuple<StateId, double, bool>;

// Expected outcome distribution: the intended action with 1 - p, each of the four moves with p/4.
std::map<Key, double> naive_outcomes(const GridMap& m, StateId s, int a, const GridWorldConfig& cfg) {
  std::map<Key, double> out;
  auto add = [&](const StepResult& r, double p) {
    if (p > 0) out[{r.next_state, r.reward, r.terminated}] += p;
  };
  add(naive_move(m, s, a, cfg), 1.0 - cfg.slip);
  for (int d = 0; d < 4; ++d) add(naive_move(m, s, d, cfg), cfg.slip / 4.0);
  return out;
}

GridWorld world(const char* name, double slip = 0.33, StartMode start = StartMode::map_start) {
  GridWorldConfig cfg;
  cfg.slip = slip;
  cfg.start = start;
  return GridWorld(room(name), cfg);
}

}  // namespace

TEST_CASE("grid world: outcomes sum to 1 and match the naive model for every room, state, action and slip") {
  for (const auto& r : benchmark_rooms()) {
    for (double p : slips) {
      CAPTURE(r.name);
      CAPTURE(p);
      GridWorldConfig cfg;
      cfg.slip = p;
      const GridWorld env(load_benchmark_room(r.name), cfg);
      const GridMap& m = env.map();
      for (StateId s = 0; s < env.num_states(); ++s) {
        for (ActionId a = 0; a < env.num_actions(); ++a) {
          CAPTURE(s);
          CAPTURE(a);
          const auto outs = env.outcomes(s, a);
          double total = 0.0;
          std::map<Key, double> got;
          for (const Outcome& o : outs) {
            CHECK(o.probability > 0.0);
            CHECK(o.probability <= 1.0 + 1e-15);
            CHECK(o.next_state >= 0);
            CHECK(o.next_state < env.num_states());
            if (s != m.goal()) CHECK(o.terminated == (o.next_state == m.goal()));
            total += o.probability;
            // merged: no two entries with the same (next state, reward, terminated)
            CHECK(got.count({o.next_state, o.reward, o.terminated}) == 0);
            got[{o.next_state, o.reward, o.terminated}] = o.probability;
          }
          CHECK(total == doctest::Approx(1.0).epsilon(1e-14));
          const auto expected = naive_outcomes(m, s, a, cfg);
          REQUIRE(got.size() == expected.size());
          for (const auto& [key, prob] : expected) {
            REQUIRE(got.count(key) == 1);
            CHECK(got[key] == doctest::Approx(prob).epsilon(1e-14));
          }
          // With p = 0 the model is the deterministic step.
          if (p == 0.0) {
            REQUIRE(outs.size() == 1);
            const StepResult d = env.deterministic_step(s, a);
            CHECK(outs[0].next_state == d.next_state);
            CHECK(outs[0].reward == d.reward);
          }
        }
      }
    }
  }
}

TEST_CASE("grid world: outcomes rejects bad ids with std::out_of_range") {
  const GridWorld env = world("two-rooms");
  CHECK_THROWS_AS((void)env.outcomes(-1, 0), std::out_of_range);
  CHECK_THROWS_AS((void)env.outcomes(env.num_states(), 0), std::out_of_range);
  CHECK_THROWS_AS((void)env.outcomes(0, -1), std::out_of_range);
  CHECK_THROWS_AS((void)env.outcomes(0, 4), std::out_of_range);  // 4 actions here
  const GridWorld tr = world("transfer-rooms");
  CHECK(tr.outcomes(0, 4).size() >= 1);
  CHECK_THROWS_AS((void)tr.outcomes(0, 5), std::out_of_range);
}

TEST_CASE("grid world: sampled steps agree with outcomes (chi-square over all state-actions)") {
  // For every state and action of each room, draw `per_pair` steps and accumulate Pearson's
  // chi-square over all (s, a, outcome) cells. Under the model, X2 ~ chi2(df) with
  // df = sum (k - 1); we require X2 < df + 5 sqrt(2 df) (about 5 sd above its mean).
  const std::uint64_t seed = 20240607;
  CAPTURE(seed);
  for (const char* name : {"two-rooms", "four-rooms", "transfer-rooms", "teleport-rooms"}) {
    for (double p : {0.1, 0.33, 1.0}) {
      CAPTURE(name);
      CAPTURE(p);
      const GridWorld env = world(name, p);
      Rng rng(seed);
      const int per_pair = 400;
      double chi2 = 0.0;
      int df = 0;
      for (StateId s = 0; s < env.num_states(); ++s) {
        for (ActionId a = 0; a < env.num_actions(); ++a) {
          std::map<Key, int> counts;
          for (int i = 0; i < per_pair; ++i) {
            const StepResult r = env.step(s, a, rng);
            ++counts[{r.next_state, r.reward, r.terminated}];
          }
          const auto outs = env.outcomes(s, a);
          int seen = 0;
          for (const Outcome& o : outs) {
            const double expect = o.probability * per_pair;
            const int got = counts[{o.next_state, o.reward, o.terminated}];
            seen += got;
            chi2 += (got - expect) * (got - expect) / expect;
          }
          // every sampled outcome is one of the model's outcomes
          CHECK(seen == per_pair);
          df += static_cast<int>(outs.size()) - 1;
        }
      }
      CAPTURE(chi2);
      CAPTURE(df);
      CHECK(df > 0);
      CHECK(chi2 < df + 5.0 * std::sqrt(2.0 * df));
    }
  }
}

TEST_CASE("grid world: a single (s, a) sampled 200000 times matches its probabilities within 5 sd") {
  const std::uint64_t seed = 99;
  CAPTURE(seed);
  const GridWorld env = world("two-rooms", 0.33);
  const GridMap& m = env.map();
  // (1,1) right: intended (1,2) w.p. 0.67 + 0.0825; up/left are wall bumps (stay) 2 x 0.0825;
  // down (2,1) 0.0825.
  const StateId s = id(m, 1, 1);
  Rng rng(seed);
  const int n = 200000;
  std::map<StateId, int> counts;
  for (int i = 0; i < n; ++i) ++counts[env.step(s, 3, rng).next_state];
  const std::map<StateId, double> expect = {{id(m, 1, 2), 0.67 + 0.0825}, {s, 0.165}, {id(m, 2, 1), 0.0825}};
  CHECK(counts.size() == 3);
  for (const auto& [next, prob] : expect) {
    const StateId next_state = next;  // CAPTURE captures by reference: not a structured binding
    CAPTURE(next_state);
    const double f = static_cast<double>(counts[next]) / n;
    CHECK(std::fabs(f - prob) < 5 * std::sqrt(prob * (1 - prob) / n));
  }
}

TEST_CASE("grid world: slip 0 is deterministic and slip 1 is uniform over the four moves") {
  const std::uint64_t seed = 5;
  CAPTURE(seed);
  SUBCASE("p = 0: every step is the intended move") {
    const GridWorld env = world("four-rooms", 0.0);
    Rng rng(seed);
    for (StateId s = 0; s < env.num_states(); ++s)
      for (ActionId a = 0; a < 4; ++a)
        for (int i = 0; i < 5; ++i) {
          const StepResult r = env.step(s, a, rng);
          const StepResult d = env.deterministic_step(s, a);
          CHECK(r.next_state == d.next_state);
          CHECK(r.reward == d.reward);
          CHECK(r.terminated == d.terminated);
        }
  }
  SUBCASE("p = 1: the intended action does not matter, the four moves are equally likely") {
    const GridWorld env = world("two-rooms", 1.0);
    const GridMap& m = env.map();
    const StateId s = id(m, 3, 3);  // an open cell: the four moves lead to four different cells
    const StateId dest[4] = {id(m, 2, 3), id(m, 4, 3), id(m, 3, 2), id(m, 3, 4)};
    const int n = 100000;
    for (ActionId a = 0; a < 4; ++a) {
      CAPTURE(a);
      Rng rng(seed + static_cast<std::uint64_t>(a));
      int counts[4] = {0, 0, 0, 0};
      for (int i = 0; i < n; ++i) {
        const StateId next = env.step(s, a, rng).next_state;
        for (int d = 0; d < 4; ++d) counts[d] += next == dest[d];
      }
      CHECK(counts[0] + counts[1] + counts[2] + counts[3] == n);
      for (int d = 0; d < 4; ++d) CHECK(std::abs(counts[d] - n / 4) < 5 * std::sqrt(n * 3.0 / 16.0));
    }
  }
}

TEST_CASE("grid world: rewards -1 per step, +10 entering the goal, -10 and stay on a wall bump") {
  const GridWorld env = world("two-rooms", 0.0);
  const GridMap& m = env.map();
  struct Case {
    Cell from;
    ActionId a;
    Cell to;
    double reward;
    bool terminated;
  };
  const Case cases[] = {
      {{1, 1}, 0, {1, 1}, -10.0, false},  // up into the border
      {{1, 1}, 2, {1, 1}, -10.0, false},  // left into the border
      {{1, 1}, 3, {1, 2}, -1.0, false},   // an ordinary step
      {{1, 1}, 1, {2, 1}, -1.0, false},
      {{5, 5}, 3, {5, 6}, -1.0, false},     // into the doorway
      {{5, 6}, 0, {5, 6}, -10.0, false},    // doorway: up is the wall (4,6)
      {{5, 6}, 3, {5, 7}, -1.0, false},     // through the doorway
      {{4, 5}, 3, {4, 5}, -10.0, false},    // into the dividing wall
      {{10, 10}, 3, {10, 11}, 10.0, true},  // into the goal
      {{9, 11}, 1, {10, 11}, 10.0, true},
      {{10, 11}, 3, {10, 11}, -10.0, false},  // the goal's own moves exist (never used by the loop)
  };
  for (const Case& c : cases) {
    CAPTURE(c.from.row);
    CAPTURE(c.from.col);
    CAPTURE(c.a);
    const StepResult r = env.deterministic_step(id(m, c.from.row, c.from.col), c.a);
    CHECK(r.next_state == id(m, c.to.row, c.to.col));
    CHECK(r.reward == c.reward);
    CHECK(r.terminated == c.terminated);
  }
  CHECK(env.is_terminal(m.goal()));
  CHECK_FALSE(env.is_terminal(m.start()));
  // Custom rewards are used.
  GridWorldConfig cfg;
  cfg.slip = 0.0;
  cfg.step_reward = -0.5;
  cfg.goal_reward = 3.0;
  cfg.wall_reward = -2.0;
  const GridWorld custom(room("two-rooms"), cfg);
  CHECK(custom.deterministic_step(id(m, 1, 1), 0).reward == -2.0);
  CHECK(custom.deterministic_step(id(m, 1, 1), 3).reward == -0.5);
  CHECK(custom.deterministic_step(id(m, 10, 10), 3).reward == 3.0);
}

TEST_CASE("grid world: GridWorldConfig rejects a slip outside 0..1") {
  for (double p : {-0.01, 1.01, std::nan("")}) {
    CAPTURE(p);
    GridWorldConfig cfg;
    cfg.slip = p;
    try {
      const GridWorld env(room("two-rooms"), cfg);
      FAIL("accepted slip " << p);
    } catch (const ConfigError& e) {
      CHECK(e.parameter() == "slip");
    }
  }
  CHECK_THROWS_AS(GridWorld(std::shared_ptr<const GridMap>{}), Error);
}

TEST_CASE("grid world: teleport-rooms, entering (4,4) lands at (8,8)") {
  const GridWorld env = world("teleport-rooms", 0.0);
  const GridMap& m = env.map();
  const StateId target = id(m, 8, 8);
  // From each of the four neighbours of (4,4), the move into it lands on (8,8) with a step reward.
  const std::pair<Cell, ActionId> entries[] = {{{3, 4}, 1}, {{5, 4}, 0}, {{4, 3}, 3}, {{4, 5}, 2}};
  for (const auto& [from, a] : entries) {
    const Cell from_cell = from;  // CAPTURE captures by reference: not a structured binding
    CAPTURE(from_cell.row);
    CAPTURE(from_cell.col);
    const StepResult r = env.deterministic_step(id(m, from.row, from.col), a);
    CHECK(r.next_state == target);
    CHECK(r.reward == -1.0);
    CHECK_FALSE(r.terminated);
  }
  // Leaving (8,8) is ordinary; (8,8) is not a teleport back.
  CHECK(env.deterministic_step(target, 0).next_state == id(m, 7, 8));
  // With slip, the teleport happens on the slipped move too: from (3,4) going right, a slip down
  // (p/4) also lands on (8,8).
  GridWorldConfig cfg;
  cfg.slip = 0.4;
  const GridWorld slippery(room("teleport-rooms"), cfg);
  double p_target = 0.0;
  for (const Outcome& o : slippery.outcomes(id(m, 3, 4), 3))
    if (o.next_state == target) p_target += o.probability;
  CHECK(p_target == doctest::Approx(0.1));
}

TEST_CASE("grid world: transfer-rooms, action 4 at (4,4) jumps to (8,8), elsewhere it is a no-op step") {
  const GridWorld env = world("transfer-rooms", 0.0);
  const GridMap& m = env.map();
  REQUIRE(env.num_actions() == 5);
  const StateId source = id(m, 4, 4), target = id(m, 8, 8);
  const StepResult jump = env.deterministic_step(source, 4);
  CHECK(jump.next_state == target);
  CHECK(jump.reward == -1.0);
  CHECK_FALSE(jump.terminated);
  // Elsewhere: stay in place with the step reward (not a wall bump).
  for (StateId s = 0; s < env.num_states(); ++s) {
    if (s == source) continue;
    CAPTURE(s);
    const StepResult r = env.deterministic_step(s, 4);
    CHECK(r.next_state == s);
    CHECK(r.reward == -1.0);
    CHECK_FALSE(r.terminated);
  }
  // Entering (4,4) by a move does not transfer.
  CHECK(env.deterministic_step(id(m, 3, 4), 1).next_state == source);
  // With slip p, the transfer happens with 1 - p; a slip replaces it by one of the four moves.
  GridWorldConfig cfg;
  cfg.slip = 0.33;
  const GridWorld slippery(room("transfer-rooms"), cfg);
  std::map<StateId, double> probs;
  for (const Outcome& o : slippery.outcomes(source, 4)) probs[o.next_state] += o.probability;
  CHECK(probs.size() == 5);
  CHECK(probs[target] == doctest::Approx(0.67));
  for (Cell c : {Cell{3, 4}, Cell{5, 4}, Cell{4, 3}, Cell{4, 5}})
    CHECK(probs[id(m, c.row, c.col)] == doctest::Approx(0.0825));
  // A slip draws below4(): never the transfer. Check by replaying the stream.
  const std::uint64_t seed = 11;
  CAPTURE(seed);
  Rng rng(seed), copy(seed);
  int slipped = 0;
  for (int i = 0; i < 2000; ++i) {
    const StepResult r = slippery.step(source, 4, rng);
    const double u = copy.uniform();
    if (u < 0.33) {
      ++slipped;
      const int d = static_cast<int>(copy.next() >> 62);
      CHECK(r.next_state == slippery.deterministic_step(source, d).next_state);
      CHECK(r.next_state != target);
    } else {
      CHECK(r.next_state == target);
    }
  }
  CHECK(slipped > 500);
  CHECK(subgoal::test::same_stream(rng, copy));
}

TEST_CASE("grid world: step draws exactly uniform(), then below4() only on a slip") {
  const std::uint64_t seed = 424242;
  CAPTURE(seed);
  for (const char* name : {"two-rooms", "transfer-rooms"}) {
    CAPTURE(name);
    const GridWorld env = world(name, 0.33);
    Rng rng(seed), copy(seed), actions(seed + 1);
    StateId s = env.map().start();
    for (int i = 0; i < 5000; ++i) {
      CAPTURE(i);
      const ActionId a = actions.below(env.num_actions());
      const StepResult r = env.step(s, a, rng);
      // The reference stream, by hand.
      const double u = static_cast<double>(copy.next() >> 11) * 0x1.0p-53;
      const int direction = u < 0.33 ? static_cast<int>(copy.next() >> 62) : a;
      const StepResult expect = env.deterministic_step(s, direction);
      REQUIRE(r.next_state == expect.next_state);
      REQUIRE(r.reward == expect.reward);
      REQUIRE(r.terminated == expect.terminated);
      REQUIRE(subgoal::test::same_stream(rng, copy));
      s = r.terminated ? env.map().start() : r.next_state;
    }
  }
  // p = 0 still draws one uniform per step; p = 1 draws uniform then below4.
  const GridWorld det = world("two-rooms", 0.0);
  Rng a(1), b(1);
  (void)det.step(0, 3, a);
  (void)b.uniform();
  CHECK(subgoal::test::same_stream(a, b));
  const GridWorld all = world("two-rooms", 1.0);
  (void)all.step(0, 3, a);
  (void)b.uniform();
  (void)b.below4();
  CHECK(subgoal::test::same_stream(a, b));
}

TEST_CASE("grid world: reset at the map start draws nothing, random corners draw below(k)") {
  const std::uint64_t seed = 8;
  CAPTURE(seed);
  const GridWorld fixed = world("two-rooms");
  Rng rng(seed), copy(seed);
  for (int i = 0; i < 10; ++i) CHECK(fixed.reset(rng) == fixed.map().start());
  CHECK(subgoal::test::same_stream(rng, copy));

  const GridWorld corners = world("two-rooms", 0.33, StartMode::random_corner);
  const GridMap& m = corners.map();
  // Nearest free non-goal cell to each grid corner (Manhattan, ties to the lower id): (1,1),
  // (1,11), (10,1); the bottom-right corner's nearest cell (10,11) is the goal, so (9,11) and
  // (10,10) tie at distance 3 and the lower id (9,11) wins.
  const std::vector<StateId> expect = {id(m, 1, 1), id(m, 1, 11), id(m, 10, 1), id(m, 9, 11)};
  CHECK(corners.corner_starts() == expect);
  std::map<StateId, int> counts;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const StateId s = corners.reset(rng);
    REQUIRE(s == expect[static_cast<std::size_t>(copy.below(4))]);
    ++counts[s];
  }
  CHECK(counts.size() == 4);
  for (const auto& [s, c] : counts) CHECK(std::abs(c - n / 4) < 5 * std::sqrt(n * 3.0 / 16.0));

  // A corridor: both left corners map to (1,1), both right corners to (1,6) (the goal (1,7) is
  // excluded); duplicates are removed and reset draws below(2).
  GridWorldConfig corner_cfg;
  corner_cfg.start = StartMode::random_corner;
  const GridWorld corridor(subgoal::test::map_from("#########\n#S.....G#\n#########\n"), corner_cfg);
  CHECK(corridor.corner_starts() == std::vector<StateId>{0, 5});
  for (int i = 0; i < 100; ++i) REQUIRE(corridor.reset(rng) == (copy.below(2) == 0 ? 0 : 5));
  // Four-rooms: (12,12)'s nearest cell (11,11) is the goal; (10,11) and (11,10) tie, (10,11) wins.
  const GridWorld four = world("four-rooms", 0.33, StartMode::random_corner);
  const GridMap& f = four.map();
  CHECK(four.corner_starts() == std::vector<StateId>{id(f, 1, 1), id(f, 1, 11), id(f, 11, 1), id(f, 10, 11)});
}

TEST_CASE("grid world: a shared map is shared, and the 5-action world uses actions 0..4") {
  auto m = room("transfer-rooms");
  const GridWorld a(m), b(m);
  CHECK(&a.map() == &b.map());
  CHECK(a.map_ptr() == m);
  CHECK(a.num_actions() == 5);
  CHECK(a.num_states() == m->num_states());
  CHECK(a.config().slip == 0.33);  // the paper's default
}

TEST_CASE("grid world: with_slip gives the world a fresh construction gives, sharing its tables") {
  for (const char* name : {"four-rooms", "transfer-rooms", "teleport-rooms"}) {
    CAPTURE(name);
    const auto map = room(name);
    const GridWorld base(map, GridWorldConfig{.slip = 0.0});
    for (double slip : {0.0, 0.33, 1.0})
      for (StartMode start : {StartMode::map_start, StartMode::random_corner}) {
        CAPTURE(slip);
        GridWorldConfig config;
        config.slip = slip;
        config.start = start;
        const GridWorld fresh(map, config), derived = base.with_slip(slip, start);
        CHECK(derived.config().slip == slip);
        CHECK(derived.config().start == start);
        CHECK(derived.num_actions() == fresh.num_actions());
        CHECK(derived.corner_starts() == fresh.corner_starts());
        for (StateId s = 0; s < fresh.num_states(); ++s)
          for (ActionId a = 0; a < fresh.num_actions(); ++a) {
            const StepResult x = derived.deterministic_step(s, a), y = fresh.deterministic_step(s, a);
            CHECK(x.next_state == y.next_state);
            CHECK(x.reward == y.reward);
            CHECK(x.terminated == y.terminated);
          }
        Rng r1(7), r2(7);  // the same draws, the same trajectory
        StateId s1 = derived.reset(r1), s2 = fresh.reset(r2);
        for (int step = 0; step < 200; ++step) {
          REQUIRE(s1 == s2);
          const ActionId a = static_cast<ActionId>(step % derived.num_actions());
          s1 = derived.is_terminal(s1) ? derived.reset(r1) : derived.step(s1, a, r1).next_state;
          s2 = fresh.is_terminal(s2) ? fresh.reset(r2) : fresh.step(s2, a, r2).next_state;
        }
      }
    CHECK(&base.corner_starts() == &base.with_slip(0.5, StartMode::random_corner).corner_starts());  // shared
    CHECK_THROWS_AS((void)base.with_slip(1.5, StartMode::map_start), ConfigError);
  }
}

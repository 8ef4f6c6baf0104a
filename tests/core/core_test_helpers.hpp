#pragma once
// Small helpers shared by the core test files (not a test file itself: the suite globs *.cpp).
#include <doctest/doctest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/random.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/types.hpp"

namespace subgoal::test {

/// The map of a built-in room, shared.
inline std::shared_ptr<const GridMap> room(const char* name) {
  return std::make_shared<const GridMap>(load_benchmark_room(name));
}

/// A map from inline text (for hand-made maps).
inline std::shared_ptr<const GridMap> map_from(const std::string& text, const std::string& name = "test-map") {
  return std::make_shared<const GridMap>(GridMap::parse(text, name));
}

/// The state id of (row, col); fails the test (throws) when the cell is a wall.
inline StateId id(const GridMap& m, int row, int col) {
  const auto s = m.state_at({row, col});
  if (!s) throw std::logic_error("test helper: (" + std::to_string(row) + ", " + std::to_string(col) + ") is a wall");
  return *s;
}

/// True when two generators are in the same state (compares the next few outputs of copies).
inline bool same_stream(const Rng& a, const Rng& b) {
  Rng x = a, y = b;
  for (int i = 0; i < 4; ++i)
    if (x.next() != y.next()) return false;
  return true;
}

/// A learner view over a table the test owns: lets tests feed sources hand-made Q values.
struct FakeLearner {
  int num_states = 0;
  int num_actions = 4;
  double epsilon = 0.3;
  std::vector<double> q;
  FakeLearner(int states, int actions, double eps = 0.3)
      : num_states(states), num_actions(actions), epsilon(eps), q(static_cast<std::size_t>(states * actions), 0.0) {}
  void set(StateId s, ActionId a, double value) { q[static_cast<std::size_t>(s * num_actions + a)] = value; }
  QTableView view() const { return {q.data(), num_states, num_actions, epsilon}; }
};

/// Random statistics of `n` actions for the free-energy kernels: a quarter never tried, the others
/// with 1-50 visits, a value around an integer in [-2, 2] and a plausible spread of returns.
inline std::vector<ActionStats> random_action_stats(Rng& rng, int n) {
  std::vector<ActionStats> st(static_cast<std::size_t>(n));
  for (auto& s : st) {
    s.n = rng.below(4) == 0 ? 0.0 : static_cast<double>(1 + rng.below(50));
    s.q = s.n == 0 ? 0.0 : static_cast<double>(rng.below(5)) - 2 + (rng.below(2) ? rng.uniform() : 0.0);
    const double spread = rng.uniform();
    s.s1 = s.n * s.q;
    s.s2 = s.n * (s.q * s.q + spread * spread);
  }
  return st;
}

/// Whether the fast kernel can run here. When it cannot (no AVX2/FMA, a build without it, or
/// SUBGOAL_FAST_KERNEL=off) there is nothing to test, and that must not show as a pass: the case
/// prints the marker "SUBGOAL_SKIP:", which CTest's SKIP_REGULAR_EXPRESSION turns into a reported
/// skip (tests/CMakeLists.txt), and returns false.
inline bool fast_kernel_or_skip() {
  if (fast_kernel_available()) return true;
  MESSAGE("SUBGOAL_SKIP: " << (cpu_has_fast_kernel() ? "SUBGOAL_FAST_KERNEL=off switches the fast kernel off"
                                                     : "this CPU has no AVX2/FMA (or the build no fast kernel)"));
  return false;
}

}  // namespace subgoal::test

// free_energy.hpp: the source's per-state footprint (issue 10). Untouched states cost only the
// dense arrays (model changes, m*, evaluation counts, the slot index) and the neighbourhood
// phi(s); statistics and the main-space cache exist only for touched states. Checked from the
// containers' capacities (FreeEnergySource::memory_bytes), so the test is deterministic.
#include <doctest/doctest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/sarsa.hpp"

using namespace subgoal;
using subgoal::test::FakeLearner;
using subgoal::test::map_from;

namespace {

// An open n x n room inside border walls, S top-left, G bottom-right.
std::string open_room(int n) {
  std::string text = "name open\n" + std::string(static_cast<std::size_t>(n + 2), '#') + "\n";
  for (int r = 0; r < n; ++r) {
    std::string row(static_cast<std::size_t>(n), '.');
    if (r == 0) row.front() = 'S';
    if (r == n - 1) row.back() = 'G';
    text += "#" + row + "#\n";
  }
  return text + std::string(static_cast<std::size_t>(n + 2), '#') + "\n";
}

// Bounds of docs/result-format.md "Free-energy memory". Per state: the neighbourhood phi(s) in CSR
// form (4 bytes per id and per offset, at most twice that while the vectors grow) and the dense
// arrays MC(s), m*(s), the evaluation count and the slot index (8 + 1 + 4 + 4 = 17 bytes, 24
// allowed). Per touched state: the statistics of 4 actions (128 bytes), a main-space evaluation
// (464) and its epsilon (8), at most twice that while the vectors grow. The dense tables of
// before cost about 600 bytes per state more.
constexpr std::size_t dense_bytes_per_state = 24;
constexpr std::size_t bytes_per_touched_state = 2 * 600;
constexpr std::size_t fixed_bytes = 4096;

std::size_t untouched_bound(const FreeEnergySource& src, std::size_t states) {
  std::size_t ids = 0;
  for (StateId s = 0; s < static_cast<StateId>(states); ++s) ids += src.neighbourhood(s).size();
  return fixed_bytes + 2 * 4 * (ids + states + 1) + dense_bytes_per_state * states;
}

}  // namespace

TEST_CASE("free energy memory: a short run on a large open map holds rows only for the states it touched") {
  const std::uint64_t seed = 5;
  CAPTURE(seed);
  const auto m = map_from(open_room(300));  // 90 000 states
  const GridWorld env(m);
  FreeEnergySource src(SourceContext{m, 4, seed});
  CHECK(src.touched_states() == 0);
  const std::size_t states = static_cast<std::size_t>(m->num_states());
  const std::size_t untouched = untouched_bound(src, states);
  CHECK(src.memory_bytes() <= untouched);

  Sarsa learner(env.num_states(), 4);
  Rng rng(seed);
  const int episodes = 5, cap = 100;
  for (int e = 0; e < episodes; ++e) run_episode(env, learner, rng, cap, src);
  // Every evaluated or updated state is a visited one: at most one per step plus each start.
  const int touched = src.touched_states();
  CHECK(touched > 0);
  CHECK(touched <= episodes * (cap + 1));
  int visited = 0;
  const std::vector<double> evaluations = src.diagnostics()[1].values;  // built once: 90 000 values
  for (StateId s = 0; s < m->num_states(); ++s) visited += evaluations[static_cast<std::size_t>(s)] > 0 ? 1 : 0;
  CHECK(touched == visited);  // "evaluations" > 0 exactly at the touched states here
  const std::size_t bound = untouched + bytes_per_touched_state * static_cast<std::size_t>(touched);
  CAPTURE(src.memory_bytes());
  CAPTURE(bound);
  CHECK(src.memory_bytes() <= bound);
  CHECK(static_cast<double>(src.memory_bytes()) / static_cast<double>(states) < 100.0);

  // A reset releases the per-touched-state tables.
  src.reset();
  CHECK(src.touched_states() == 0);
  CHECK(src.memory_bytes() <= untouched);
}

TEST_CASE("free energy memory: an untouched state reads zero statistics - a non-zero initial Q gets a row") {
  const auto m = map_from("name strip\n#######\n#S...G#\n#######\n");  // ids 0..4
  FreeEnergySource src(SourceContext{m, 4, 0});
  for (StateId s = 0; s < m->num_states(); ++s)
    for (ActionId a = 0; a < 4; ++a) {
      CHECK(src.stats(s, a).n == 0.0);
      CHECK(src.stats(s, a).q == 0.0);
    }
  // The learner's initial table: +0 everywhere but Q(3, 2) = 1.5. Mirroring it at the first
  // episode needs a row for state 3 only (and the start state, which is evaluated).
  FakeLearner learner(m->num_states(), 4);
  learner.set(3, 2, 1.5);
  src.begin_episode(0, learner.view());
  CHECK(src.touched_states() == 2);
  CHECK(src.stats(3, 2).q == 1.5);
  CHECK(src.stats(3, 1).q == 0.0);
  CHECK(src.stats(4, 2).q == 0.0);
  // State 3's main space sees the mirrored Q without having been evaluated before.
  CHECK(src.evaluate(3, learner.epsilon).main.q[2] == 1.5);
  CHECK(src.touched_states() == 2);
  (void)src.evaluate(4, learner.epsilon);  // evaluating a state touches it
  CHECK(src.touched_states() == 3);
}

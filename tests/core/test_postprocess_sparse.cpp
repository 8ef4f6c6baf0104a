// The sparse post-processing (cost proportional to the states that changed) against the dense
// functions it replaces: Otsu from a histogram, NMS over listed candidates, detect_subgoals_sparse,
// and the free-energy source's incremental histogram, all bit-identical to the dense results.
#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/postprocess.hpp"
#include "subgoal/random.hpp"

using namespace subgoal;
using namespace subgoal::test;

namespace {

// A random map: an open area with random interior walls (kept reachable by regenerating).
std::shared_ptr<const GridMap> random_map(Rng& rng, int rows, int cols) {
  for (;;) {
    std::string text = std::string(static_cast<std::size_t>(cols) + 2, '#') + "\n";
    for (int r = 0; r < rows; ++r) {
      std::string line = "#";
      for (int c = 0; c < cols; ++c) line += rng.uniform() < 0.2 ? '#' : '.';
      line += "#\n";
      if (r == 0) line[1] = 'S';
      if (r == rows - 1) line[static_cast<std::size_t>(cols)] = 'G';
      text += line;
    }
    text += std::string(static_cast<std::size_t>(cols) + 2, '#') + "\n";
    try {
      return map_from(text);
    } catch (const Error&) {  // goal unreachable: draw again
    }
  }
}

// A random score map of one of several shapes: sparse integer counts with ties, all zero, one
// value everywhere, a single non-zero state, real values with negatives.
std::vector<double> random_scores(Rng& rng, int n, int shape) {
  std::vector<double> s(static_cast<std::size_t>(n), 0.0);
  for (auto& v : s) {
    switch (shape) {
      case 0:
        v = rng.uniform() < 0.3 ? static_cast<double>(1 + rng.below(4)) : 0.0;
        break;  // many ties
      case 1:
        v = 0.0;
        break;
      case 2:
        v = 3.0;
        break;
      case 3:
        break;
      case 4:
        v = rng.uniform() < 0.5 ? (rng.uniform() - 0.3) * 10.0 : 0.0;
        break;  // reals, negatives
      default:
        v = rng.uniform() < 0.1 ? static_cast<double>(rng.below(1000)) : 0.0;
        break;
    }
  }
  if (shape == 3) s[static_cast<std::size_t>(rng.below(n))] = 2.0;
  return s;
}

bool same_bits(std::optional<double> a, std::optional<double> b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::bit_cast<std::uint64_t>(*a) == std::bit_cast<std::uint64_t>(*b);
}

}  // namespace

TEST_CASE("otsu_threshold_from_histogram: the same bits as otsu_threshold on random multisets") {
  Rng rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    const int shape = trial % 6;
    const std::vector<double> values = random_scores(rng, 1 + rng.below(60), shape);
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    std::vector<ValueCount> levels;
    for (double v : sorted) {
      if (levels.empty() || levels.back().value != v) levels.push_back({v, 0});
      ++levels.back().count;
    }
    CAPTURE(trial);
    CHECK(same_bits(otsu_threshold_from_histogram(levels), otsu_threshold(values)));
  }
  // Hand-computed: {0 x 3, 1, 5 x 2}: t = 1 separates {0, 0, 0, 1} from {5, 5}.
  const std::vector<ValueCount> hand{{0.0, 3}, {1.0, 1}, {5.0, 2}};
  CHECK(otsu_threshold_from_histogram(hand) == 1.0);
  CHECK_FALSE(otsu_threshold_from_histogram(std::vector<ValueCount>{{4.0, 7}}).has_value());
  CHECK_FALSE(otsu_threshold_from_histogram(std::vector<ValueCount>{}).has_value());
  CHECK_THROWS_AS(otsu_threshold_from_histogram(std::vector<ValueCount>{{2.0, 1}, {1.0, 1}}), std::invalid_argument);
  CHECK_THROWS_AS(otsu_threshold_from_histogram(std::vector<ValueCount>{{1.0, 1}, {1.0, 1}}), std::invalid_argument);
  CHECK_THROWS_AS(otsu_threshold_from_histogram(std::vector<ValueCount>{{1.0, 0}, {2.0, 1}}), std::invalid_argument);
}

TEST_CASE("detect_subgoals_sparse: equals the dense detect_subgoals on random maps and score arrays") {
  Rng rng(5);
  int with_subgoals = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto map = random_map(rng, 2 + rng.below(12), 2 + rng.below(12));
    const int n = map->num_states();
    const std::vector<double> scores = random_scores(rng, n, trial % 6);
    // The listed states: every non-zero one, plus some zeros and repeats (allowed by the contract).
    std::vector<StateId> listed;
    for (StateId s = 0; s < n; ++s) {
      if (scores[static_cast<std::size_t>(s)] != 0.0 || rng.uniform() < 0.1) listed.push_back(s);
      if (!listed.empty() && rng.uniform() < 0.05) listed.push_back(listed.front());
    }
    std::reverse(listed.begin(), listed.end());
    PostprocessConfig config;
    config.nms_radius = rng.below(3);
    config.nms = rng.uniform() < 0.5 ? NmsMode::local_maximum : NmsMode::greedy;
    config.use_otsu = rng.uniform() < 0.8;
    const Detection dense = detect_subgoals(scores, map->cells(), map->rows(), map->cols(), config);
    const Detection sparse = detect_subgoals_sparse(scores, listed, *map, config);
    CAPTURE(trial);
    CHECK(same_bits(sparse.threshold, dense.threshold));
    CHECK(sparse.subgoals == dense.subgoals);
    with_subgoals += !dense.subgoals.empty();
  }
  CHECK(with_subgoals > 100);  // the comparison is not vacuous
}

TEST_CASE("sparse_non_maximum_suppression: hand case, argument checks") {
  // Row 0 of an open 1x5 room: scores 1 3 3 0 2; local-max radius 1 keeps the first 3 (lower id
  // wins the tie) and the 2; with threshold 2 only the 3 survives (2 is not > 2).
  const auto map = map_from("#######\n#S...G#\n#######\n");
  const std::vector<double> scores{1, 3, 3, 0, 2};
  const std::vector<StateId> all{0, 1, 2, 3, 4};
  CHECK(sparse_non_maximum_suppression(scores, std::nullopt, all, *map, 1) == SubgoalList{1, 4});
  CHECK(sparse_non_maximum_suppression(scores, 2.0, all, *map, 1) == SubgoalList{1});
  CHECK(sparse_non_maximum_suppression(scores, std::nullopt, all, *map, 1, NmsMode::greedy) == SubgoalList{1, 4});
  CHECK_THROWS_AS(sparse_non_maximum_suppression(scores, std::nullopt, std::vector<StateId>{7}, *map, 1),
                  std::invalid_argument);
  CHECK_THROWS_AS(sparse_non_maximum_suppression(scores, std::nullopt, all, *map, -1), std::invalid_argument);
  CHECK_THROWS_AS(sparse_non_maximum_suppression(std::vector<double>{1, 2}, std::nullopt, all, *map, 1),
                  std::invalid_argument);
}

TEST_CASE("free-energy source: the incremental histogram gives the dense detection after every episode") {
  // Several maps, post-processing settings and seeds; after each episode the source's own
  // detection (sparse, from the histogram it keeps) must equal the dense functions' result on its
  // score map, bit for bit, and the histogram must match the scores.
  int compared = 0, non_empty = 0;
  for (const char* name : {"two-rooms", "four-rooms", "nine-rooms", "open:12x30", "rooms:25x25:seed=3"}) {
    const auto map = room(name);
    for (int variant = 0; variant < 4; ++variant) {
      FreeEnergyConfig fe;
      fe.postprocess.nms_radius = variant % 3;
      fe.postprocess.nms = variant == 1 ? NmsMode::greedy : NmsMode::local_maximum;
      fe.postprocess.use_otsu = variant != 3;
      const GridWorld env(map);
      Sarsa learner(env.num_states(), env.num_actions());
      FreeEnergySource source(SourceContext{map, env.num_actions(), 1}, fe);
      Rng rng(static_cast<std::uint64_t>(variant) + 7);
      struct Check {
        FreeEnergySource* source;
        const GridMap* map;
        int* compared;
        int* non_empty;
        void on_episode_begin(StateId s, const Sarsa& l) { source->begin_episode(s, l.view()); }
        void on_step(const Transition& t, const Sarsa& l) { source->observe(t, l.view()); }
        void on_episode_end(const EpisodeSummary&, const Sarsa&) {
          source->end_episode();
          const Detection dense =
              detect_subgoals(source->scores(), map->cells(), map->rows(), map->cols(), source->config().postprocess);
          CHECK(same_bits(source->threshold(), dense.threshold));
          CHECK(source->subgoals() == dense.subgoals);
          ++*compared;
          *non_empty += !dense.subgoals.empty();
        }
      } check{&source, map.get(), &compared, &non_empty};
      for (int e = 0; e < 12; ++e) run_episode(env, learner, rng, default_episode_cap(*map), check);
      source.reset();  // a reset source detects nothing and starts its histogram afresh
      source.end_episode();
      CHECK(source.subgoals().empty());
      CHECK_FALSE(source.threshold().has_value());
    }
  }
  CHECK(compared == 5 * 4 * 12);
  CHECK(non_empty > compared / 2);
}

TEST_CASE("QTableView::known_zero: only a fresh table whose initial Q is +0") {
  // The free-energy source skips mirroring such a table (an O(states) pass): the flag must never
  // claim zeros that are not there.
  Sarsa fresh(10, 4);
  CHECK(fresh.view().known_zero);
  SarsaConfig five;
  five.initial_q = 5.0;
  CHECK_FALSE(Sarsa(10, 4, five).view().known_zero);
  SarsaConfig negative_zero;
  negative_zero.initial_q = -0.0;
  CHECK_FALSE(Sarsa(10, 4, negative_zero).view().known_zero);
  fresh.begin_episode(0);
  fresh.learn(Transition{0, 1, -1.0, 2, false, false}, 0);
  CHECK_FALSE(fresh.view().known_zero);
  CHECK_FALSE(QTableView{}.known_zero);  // a view built by hand (Python, tests) claims nothing
}

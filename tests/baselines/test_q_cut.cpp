// Q-cut: hand-computed cuts on a corridor and two small rooms, max-flow = brute-force min cut.
#include <doctest/doctest.h>

#include "helpers.hpp"
#include "subgoal/baselines/q_cut.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

TEST_CASE("q-cut: corridor walked once, the cut nearest the start region") {
  const auto map = test::parse_map(test::corridor_text);
  QCutSource source(test::context_for(map));
  test::feed_path(source, {0, 1, 2, 3, 4}, true);
  // Capacities are all 1 (one transition out of each state). Source region {0, 1}, sink region
  // {3, 4}: the arcs 1->2 and 2->3 are both minimum cuts; residual reachability picks 1->2.
  CHECK(source.last_cut().value == doctest::Approx(1.0));
  CHECK(source.last_cut().source_side == std::vector<StateId>{0, 1});
  CHECK(source.subgoals() == SubgoalList{2});
  CHECK(source.scores()[2] == 1.0);
}

TEST_CASE("q-cut: two small rooms, the door is the cut") {
  const auto map = test::parse_map(test::small_two_rooms_text);
  QCutSource source(test::context_for(map));
  test::feed_all_moves(source);
  // c(u -> v) = 1 / deg(u). Source region {0, 1, 6}; sink region {18, 12, 17}. The arc 8 -> 9
  // into the door costs 1/4 (state 8 has 4 neighbours); every other separating set costs more
  // (the door's own arc 9 -> 10 costs 1/2, the start region's boundary 4/3).
  CHECK(source.last_cut().value == doctest::Approx(0.25));
  REQUIRE(source.last_cut().cut.size() == 1);
  CHECK(source.last_cut().cut[0].from == 8);
  CHECK(source.last_cut().cut[0].to == 9);
  CHECK(source.subgoals() == SubgoalList{9});
  CHECK(source.ratio_cut() == doctest::Approx(0.25 / (9.0 * 10.0)));
  const auto diag = source.diagnostics();
  REQUIRE(diag.size() == 1);
  CHECK(diag[0].values[0] == 1.0);
  CHECK(diag[0].values[9] == 0.0);
}

TEST_CASE("q-cut: the max flow equals a brute-force minimum cut") {
  // Capacities from real SARSA experience on the small two-room map; sources and sinks fixed,
  // every subset of the other visited states tried as an addition to S.
  const auto map = test::parse_map(test::small_two_rooms_text);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const auto experience = test::record_experience(map, 4, seed, 0.33, 60);
    const TransitionCounts counts = test::counts_of(experience, map->num_states());
    const std::vector<StateId> sources{0};
    std::vector<StateId> sinks;
    std::vector<StateId> free;
    for (StateId s = 1; s < map->num_states(); ++s) {
      if (!counts.visited(s)) continue;
      if (map->cell(s).col >= 6) {
        sinks.push_back(s);
      } else {
        free.push_back(s);
      }
    }
    if (sinks.empty()) continue;
    const CutResult cut = minimum_cut(counts, sources, sinks);
    double best = 1e300;
    for (unsigned mask = 0; mask < (1u << free.size()); ++mask) {
      std::vector<unsigned char> in_s(static_cast<std::size_t>(map->num_states()), 0);
      in_s[0] = 1;
      for (std::size_t i = 0; i < free.size(); ++i) {
        if (mask & (1u << i)) in_s[static_cast<std::size_t>(free[i])] = 1;
      }
      double value = 0.0;
      for (StateId u = 0; u < map->num_states(); ++u) {
        if (!in_s[static_cast<std::size_t>(u)] || !counts.visited(u)) continue;
        for (const auto& arc : counts.arcs(u)) {
          if (!in_s[static_cast<std::size_t>(arc.to)]) value += arc.count / counts.out_total(u);
        }
      }
      best = std::min(best, value);
    }
    INFO("seed " << seed << ", " << free.size() << " free states");
    CHECK(cut.value == doctest::Approx(best).epsilon(1e-12));
    double listed = 0.0;
    for (const auto& arc : cut.cut) listed += arc.weight;
    CHECK(listed == doctest::Approx(cut.value).epsilon(1e-12));
  }
}

TEST_CASE("q-cut: parameters") {
  CHECK(QCutConfig::from_params({{"region-radius", "2"}, {"detect", "postprocess"}}).region_radius == 2);
  CHECK_THROWS_AS(QCutConfig::from_params({{"region-radius", "-1"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"regionradius", "1"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"detect", "otsu"}}), ConfigError);
}

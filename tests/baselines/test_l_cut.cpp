// L-cut: normalised-cut values by hand, spectral cut vs exhaustive search, the source on two rooms.
#include <doctest/doctest.h>

#include <limits>

#include "helpers.hpp"
#include "subgoal/baselines/l_cut.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// The best NCut over all 2^(n-1) - 1 bipartitions (vertex 0 fixed in A).
double exhaustive_ncut(const CompactGraph& g) {
  const int n = g.num_vertices();
  double best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1u << (n - 1)); ++mask) {
    std::vector<unsigned char> in_a(static_cast<std::size_t>(n), 0);
    in_a[0] = 1;
    for (int v = 1; v < n; ++v) in_a[static_cast<std::size_t>(v)] = (mask >> (v - 1)) & 1u ? 0 : 1;
    best = std::min(best, normalised_cut_value(g, in_a));
  }
  return best;
}

}  // namespace

TEST_CASE("l-cut: barbell of two triangles, hand-computed NCut") {
  // Triangles {0,1,2} and {3,4,5} joined by the edge 2-3: vol = 7 each side, cut = 1.
  const std::vector<WeightedEdge> edges{{0, 1, 1}, {1, 2, 1}, {0, 2, 1}, {2, 3, 1}, {3, 4, 1}, {4, 5, 1}, {3, 5, 1}};
  const CompactGraph g = make_compact_graph(6, {0, 1, 2, 3, 4, 5}, edges, GraphKind::undirected);
  const NormalisedCut cut = spectral_normalised_cut(g);
  CHECK(cut.ncut == doctest::Approx(2.0 / 7.0));
  CHECK((cut.side_a == std::vector<int>{0, 1, 2} || cut.side_a == std::vector<int>{3, 4, 5}));
  CHECK(cut.boundary == std::vector<int>{2, 3});
  CHECK(exhaustive_ncut(g) == doctest::Approx(2.0 / 7.0));
}

TEST_CASE("l-cut: the spectral cut is never better than the exhaustive optimum, and finds it on rooms") {
  const auto map = test::parse_map(test::small_two_rooms_text);
  // Full move graph of the two small rooms (19 vertices): the optimum cuts one door edge,
  // NCut = 1/25 + 1/27 (room volumes 24 + 1 and 24 + 1 + 2 with the door).
  LCutSource probe(test::context_for(map));
  std::vector<WeightedEdge> edges;
  for (StateId s = 0; s < map->num_states(); ++s) {
    const Cell c = map->cell(s);
    for (Cell d : {Cell{c.row, c.col + 1}, Cell{c.row + 1, c.col}}) {
      if (auto t = map->state_at(d)) edges.push_back({s, *t, 1.0});
    }
  }
  std::vector<StateId> all(static_cast<std::size_t>(map->num_states()));
  for (StateId s = 0; s < map->num_states(); ++s) all[static_cast<std::size_t>(s)] = s;
  const CompactGraph g = make_compact_graph(map->num_states(), all, edges, GraphKind::undirected);
  const NormalisedCut cut = spectral_normalised_cut(g);
  CHECK(cut.ncut == doctest::Approx(1.0 / 25.0 + 1.0 / 27.0));
  CHECK(exhaustive_ncut(g) == doctest::Approx(cut.ncut));
  CHECK((cut.boundary == std::vector<int>{8, 9} || cut.boundary == std::vector<int>{9, 10}));

  // Local graphs of real episodes (weights = transition counts): spectral >= optimum.
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const auto experience = test::record_experience(map, 1, seed, 0.33, 40);
    std::vector<StateId> states;
    std::vector<WeightedEdge> steps;
    for (const auto& s : experience[0].steps) {
      states.push_back(s.transition.state);
      states.push_back(s.transition.next_state);
      if (s.transition.state != s.transition.next_state)
        steps.push_back({s.transition.state, s.transition.next_state, 1.0});
    }
    std::sort(states.begin(), states.end());
    states.erase(std::unique(states.begin(), states.end()), states.end());
    if (states.size() < 3 || states.size() > 19) continue;
    const CompactGraph local = make_compact_graph(map->num_states(), states, steps, GraphKind::undirected);
    const CompactGraph connected = induced_subgraph(local, largest_component(local));
    const NormalisedCut c = spectral_normalised_cut(connected);
    INFO("seed " << seed << ", " << connected.num_vertices() << " vertices");
    CHECK(c.ncut >= exhaustive_ncut(connected) - 1e-12);
    std::vector<unsigned char> in_a(static_cast<std::size_t>(connected.num_vertices()), 0);
    for (int v : c.side_a) in_a[static_cast<std::size_t>(v)] = 1;
    CHECK(normalised_cut_value(connected, in_a) == doctest::Approx(c.ncut).epsilon(1e-12));
  }
}

TEST_CASE("l-cut: the source scores the door's boundary after min-visits local graphs") {
  const auto map = test::parse_map(test::small_two_rooms_text);
  LCutSource source(test::context_for(map));
  for (int e = 0; e < 2; ++e) test::feed_all_moves(source);
  // Below min-visits = 3 nothing is scored yet.
  for (double v : source.scores()) CHECK(v == 0.0);
  test::feed_all_moves(source);
  CHECK(source.last_ncut() == doctest::Approx(1.0 / 25.0 + 1.0 / 27.0));
  // Every local graph is the full graph and every cut the same: hit ratio 1 on the boundary
  // {door, one neighbour}, 0 elsewhere.
  CHECK(source.scores()[9] == 1.0);
  CHECK(source.scores()[8] + source.scores()[10] == 1.0);
  double total = 0.0;
  for (double v : source.scores()) total += v;
  CHECK(total == 2.0);
  CHECK(source.hits()[9] == 3.0);
  CHECK(source.appearances()[0] == 3.0);
}

TEST_CASE("l-cut: a cut above max-ncut gives no hits") {
  const auto map = test::parse_map(test::small_two_rooms_text);
  LCutConfig config;
  config.max_ncut = 0.05;  // below 1/25 + 1/27 = 0.077
  config.min_visits = 1;
  LCutSource source(test::context_for(map), config);
  test::feed_all_moves(source);
  for (double v : source.scores()) CHECK(v == 0.0);
}

TEST_CASE("l-cut: parameters") {
  const LCutConfig c = LCutConfig::from_params({{"window", "50"}, {"max-ncut", "0.3"}, {"min-visits", "2"}});
  CHECK(c.window == 50);
  CHECK(c.max_ncut == 0.3);
  CHECK(c.min_visits == 2);
  CHECK_THROWS_AS(LCutConfig::from_params({{"max-ncut", "3"}}), ConfigError);
  CHECK_THROWS_AS(LCutConfig::from_params({{"maxncut", "0.1"}}), ConfigError);
}

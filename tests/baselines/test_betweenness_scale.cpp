// Betweenness at scale: the error of the Brandes-Pich estimate against exact Brandes within its
// own standard error, `recompute-every` semantics and validation, and (slow) the error table of
// docs/sources/betweenness.md on fully observed maps of 10^3 - 10^4 states.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "subgoal/baselines/betweenness.hpp"
#include "subgoal/error.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/postprocess.hpp"
#include "subgoal/random.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// The fully observed (undirected) graph of a map: every move between 4-adjacent free cells.
CompactGraph full_graph(const GridMap& map) { return compact_graph(adjacent_moves(map), GraphKind::undirected); }

// Exact standard error of the K-pivot estimate at every vertex: the estimate is the mean of the
// single-pivot estimates y_p over K pivots drawn without replacement, so
// Var = var_p(y_p) / K * (n - K) / (n - 1) (finite-population correction). O(n) BFS.
std::vector<double> pivot_standard_error(const CompactGraph& g, int k) {
  const int n = g.num_vertices();
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0);
  std::vector<double> sum_sq(static_cast<std::size_t>(n), 0.0);
  for (int p = 0; p < n; ++p) {
    const int one[] = {p};
    const auto y = pivot_betweenness(g, one);
    for (int v = 0; v < n; ++v) {
      sum[static_cast<std::size_t>(v)] += y[static_cast<std::size_t>(v)];
      sum_sq[static_cast<std::size_t>(v)] += y[static_cast<std::size_t>(v)] * y[static_cast<std::size_t>(v)];
    }
  }
  std::vector<double> se(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const double mean = sum[static_cast<std::size_t>(v)] / n;
    const double var = std::max(0.0, sum_sq[static_cast<std::size_t>(v)] / n - mean * mean);
    se[static_cast<std::size_t>(v)] = std::sqrt(var / k * (n - k) / (n - 1.0));
  }
  return se;
}

// Average ranks (ties share their mean rank), for Spearman's rank correlation.
std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<int> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    for (std::size_t t = i; t <= j; ++t) r[order[t]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0.0;
  double saa = 0.0;
  double sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) { return pearson(ranks(a), ranks(b)); }

// Scores per episode end of a source fed `experience` one episode at a time.
std::vector<std::vector<double>> scores_per_episode(SubgoalSource& source, const test::Experience& experience) {
  std::vector<std::vector<double>> out;
  for (const auto& episode : experience) {
    test::replay(source, test::Experience{episode});
    out.emplace_back(source.scores().begin(), source.scores().end());
  }
  return out;
}

}  // namespace

TEST_CASE("betweenness scale: the sampled estimate lies within 4 standard errors of exact (fixed seed)") {
  // The graph SARSA observed in 10 episodes on the golden 2-rooms map (seed 1), K = 16 pivots.
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 10, 1);
  const CompactGraph g = compact_graph(test::counts_of(experience, map->num_states()), GraphKind::undirected);
  const int n = g.num_vertices();
  REQUIRE(n > 50);
  const int k = 16;
  const auto exact = exact_betweenness(g);
  const auto se = pivot_standard_error(g, k);
  Rng rng(derive_seed(2024, 0));
  const auto estimate = pivot_betweenness(g, draw_pivots(n, k, rng));
  int outside = 0;
  for (int v = 0; v < n; ++v) {
    const double error = std::abs(estimate[static_cast<std::size_t>(v)] - exact[static_cast<std::size_t>(v)]);
    if (error > 4.0 * se[static_cast<std::size_t>(v)] + 1e-12) ++outside;
  }
  CHECK(outside == 0);
  // The exact maximum is at the doorway (a cell beside it: the door's neighbours carry the paths
  // inside their room as well); 16 of the ~100 vertices as pivots find the same maximum.
  const Cell door{5, 6};
  const auto exact_top = std::max_element(exact.begin(), exact.end()) - exact.begin();
  const auto estimated_top = std::max_element(estimate.begin(), estimate.end()) - estimate.begin();
  CHECK(chebyshev(map->cell(g.states[static_cast<std::size_t>(exact_top)]), door) <= 1);
  CHECK(estimated_top == exact_top);
  CHECK(spearman(estimate, exact) > 0.8);
}

TEST_CASE("betweenness scale: path counts beyond a double's range (a chain of 1100 diamonds)") {
  // Junctions J_0 .. J_k, diamond i joins J_{i-1} and J_i through two middle vertices: 2^i shortest
  // paths from J_0 to J_i, 2^1100 > 1.8e308 overflows a double. Junction J_i separates the 3i
  // vertices before it from the 3(k - i) after it (9 i (k - i) pairs), and the two middles of each
  // adjacent diamond have 2 shortest paths, one through J_i (1/2 each): C(J_i) = 9 i (k - i) + 1,
  // normalised by (n - 1)(n - 2) / 2.
  const int k = 1100;
  const int n = 3 * k + 1;
  auto junction = [](int i) { return 3 * i; };
  std::vector<StateId> states(static_cast<std::size_t>(n));
  std::iota(states.begin(), states.end(), 0);
  std::vector<WeightedEdge> edges;
  for (int i = 1; i <= k; ++i) {
    for (int m : {junction(i) - 2, junction(i) - 1}) {
      edges.push_back({junction(i - 1), m, 1.0});
      edges.push_back({m, junction(i), 1.0});
    }
  }
  const CompactGraph g = make_compact_graph(n, states, edges, GraphKind::undirected);
  const double normaliser = (n - 1.0) * (n - 2.0) / 2.0;
  const auto exact = exact_betweenness(g);
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  const auto pivoted = pivot_betweenness(g, all);
  for (int i : {1, 300, 550, 1099}) {
    INFO("junction " << i);
    const double expected = (9.0 * i * (k - i) + 1.0) / normaliser;
    CHECK(exact[static_cast<std::size_t>(junction(i))] == doctest::Approx(expected).epsilon(1e-12));
    CHECK(pivoted[static_cast<std::size_t>(junction(i))] == doctest::Approx(expected).epsilon(1e-12));
  }
  CHECK(std::all_of(exact.begin(), exact.end(), [](double v) { return std::isfinite(v); }));
}

TEST_CASE("betweenness scale: recompute-every k changes scores only at episodes k, 2k, ...") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 7, 3);
  for (int pivots : {0, 8}) {
    INFO("pivots " << pivots);
    BetweennessConfig every;
    every.pivots = pivots;
    BetweennessConfig third = every;
    third.recompute_every = 3;
    BetweennessSource reference(test::context_for(map, 5), every);
    BetweennessSource sparse(test::context_for(map, 5), third);
    const auto a = scores_per_episode(reference, experience);
    const auto b = scores_per_episode(sparse, experience);
    const std::vector<double> zeros(a.front().size(), 0.0);
    for (std::size_t e = 0; e < a.size(); ++e) {
      const int ended = static_cast<int>(e) + 1;
      INFO("after episode " << ended);
      if (ended % 3 == 0) {
        // A recomputation: the very bits of the every-episode source at the same episode (same
        // graph, same pivot seed derive_seed(seed, e)).
        CHECK(b[e] == a[e]);
        CHECK(b[e] != b[e - 1]);
      } else {
        CHECK(b[e] == (ended < 3 ? zeros : b[e - 1]));
      }
    }
    // The subgoals follow the scores of the last recomputation.
    CHECK(sparse.subgoals() ==
          detect_subgoals(b[5], map->cells(), map->rows(), map->cols(), PostprocessConfig{}).subgoals);
    // reset() restarts the episode count.
    sparse.reset();
    const auto again = scores_per_episode(sparse, experience);
    CHECK(again == b);
  }
}

TEST_CASE("betweenness scale: recompute-every=1 is today's source, bit for bit") {
  // With k = 1 the source recomputes at every episode end: its scores must be, bit for bit, what
  // a computation from scratch gives on the graph observed so far (all the experience up to that
  // episode, counted anew): exact Brandes for pivots 0, and for K pivots the Brandes-Pich estimate
  // from the pivots of Rng(derive_seed(seed, e)) after episode e. The default (no recompute-every
  // given) is k = 1 and must give the same bits.
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 6, 9);
  const auto registry = test::full_registry();
  const std::uint64_t seed = 2;
  for (const int pivots : {0, 12}) {
    INFO("pivots " << pivots);
    const std::string value = std::to_string(pivots);
    auto implicit = registry.create("betweenness", test::context_for(map, seed), {{"pivots", value}});
    auto explicit_one =
        registry.create("betweenness", test::context_for(map, seed), {{"pivots", value}, {"recompute-every", "1"}});
    const auto incremental = scores_per_episode(*explicit_one, experience);
    REQUIRE(incremental.size() == experience.size());
    for (std::size_t e = 0; e < experience.size(); ++e) {
      INFO("after episode " << e + 1);
      const test::Experience so_far(experience.begin(), experience.begin() + static_cast<std::ptrdiff_t>(e) + 1);
      const CompactGraph g = compact_graph(test::counts_of(so_far, map->num_states()), GraphKind::undirected);
      const int n = g.num_vertices();
      REQUIRE(n > pivots);  // so that K = 12 is a real estimate, not the exact fallback
      std::vector<double> values;
      if (pivots == 0) {
        values = exact_betweenness(g);
      } else {
        Rng rng(derive_seed(seed, e));
        values = pivot_betweenness(g, draw_pivots(n, pivots, rng));
      }
      std::vector<double> expected(static_cast<std::size_t>(map->num_states()), 0.0);
      for (int v = 0; v < n; ++v)
        expected[static_cast<std::size_t>(g.states[static_cast<std::size_t>(v)])] = values[static_cast<std::size_t>(v)];
      CHECK(incremental[e] == expected);
    }
    CHECK(scores_per_episode(*implicit, experience) == incremental);
  }
}

TEST_CASE("betweenness scale: recompute-every is validated") {
  CHECK(BetweennessConfig::from_params({{"recompute-every", "25"}}).recompute_every == 25);
  CHECK_THROWS_WITH_AS(BetweennessConfig::from_params({{"recompute-every", "0"}}),
                       "betweenness.recompute-every: 0 is outside the allowed range [1, 1000000]", ConfigError);
  CHECK_THROWS_AS(BetweennessConfig::from_params({{"recompute-every", "1000001"}}), ConfigError);
  CHECK_THROWS_AS(BetweennessConfig::from_params({{"recompute-every", "2.5"}}), ConfigError);
  BetweennessConfig config;
  config.recompute_every = -1;
  CHECK_THROWS_AS(config.validate(), ConfigError);
  const auto map = test::parse_map(test::two_rooms_text);
  CHECK_THROWS_AS(BetweennessSource(test::context_for(map), config), ConfigError);
}

TEST_SUITE("slow") {
  TEST_CASE("betweenness scale: error of the Brandes-Pich estimate on 10^3 - 10^4 state maps") {
    struct Case {
      std::string name;
      std::string text;
    };
    const std::vector<Case> cases{{"open-32x32", test::open_grid_text(32, 32)},
                                  {"rooms-4x4x15", regular_rooms_text(4, 4, 15)},
                                  {"open-100x100", test::open_grid_text(100, 100)},
                                  {"rooms-10x10x9", regular_rooms_text(10, 10, 9)}};
    const int draws = 10;
    for (const Case& c : cases) {
      const auto map = test::parse_map(c.text, c.name);
      const CompactGraph g = full_graph(*map);
      const int n = g.num_vertices();
      const auto exact = exact_betweenness(g);
      const double top = *std::max_element(exact.begin(), exact.end());
      const PostprocessConfig post{};
      // Every state is a vertex (fully observed map), so vertex v is state v.
      REQUIRE(n == map->num_states());
      const SubgoalList exact_subgoals = detect_subgoals(exact, map->cells(), map->rows(), map->cols(), post).subgoals;
      double previous_max = 1e300;
      for (int k : {16, 64, 256, 1024}) {
        double rho = 0.0;
        double max_error = 0.0;
        double mean_error = 0.0;
        double recall = 0.0;
        for (int d = 0; d < draws; ++d) {
          Rng rng(derive_seed(77, static_cast<std::uint64_t>(d)));
          const auto est = pivot_betweenness(g, draw_pivots(n, k, rng));
          rho += spearman(est, exact) / draws;
          double worst = 0.0;
          double total = 0.0;
          for (int v = 0; v < n; ++v) {
            const double e = std::abs(est[static_cast<std::size_t>(v)] - exact[static_cast<std::size_t>(v)]);
            worst = std::max(worst, e);
            total += e;
          }
          max_error += worst / top / draws;
          mean_error += total / n / top / draws;
          // Subgoal agreement: the share of exact subgoals with an estimated subgoal within one cell.
          const SubgoalList found = detect_subgoals(est, map->cells(), map->rows(), map->cols(), post).subgoals;
          int near = 0;
          for (StateId s : exact_subgoals) {
            near += std::any_of(found.begin(), found.end(),
                                [&](StateId f) { return chebyshev(map->cell(f), map->cell(s)) <= 1; })
                        ? 1
                        : 0;
          }
          recall += exact_subgoals.empty()
                        ? 1.0
                        : static_cast<double>(near) / static_cast<double>(exact_subgoals.size()) / draws;
        }
        MESSAGE(c.name << " n=" << n << " K=" << k << ": spearman " << rho << ", max |err|/max " << max_error
                       << ", mean |err|/max " << mean_error << ", exact subgoals (" << exact_subgoals.size()
                       << ") recovered within 1 cell " << recall);
        // The error falls with K (1/sqrt(K) in expectation) and the ranking is kept.
        CHECK(max_error < previous_max);
        previous_max = max_error;
        if (k >= 256) CHECK(rho > 0.9);
      }
    }
  }
}

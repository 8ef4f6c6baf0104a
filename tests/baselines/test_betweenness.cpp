// Betweenness: hand-computed corridor and two-room values, Boost vs a naive all-pairs count,
// the sampled-pivot estimate vs the exact values.
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

#include "helpers.hpp"
#include "subgoal/baselines/betweenness.hpp"
#include "subgoal/random.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// Naive betweenness: BFS from every vertex for distances and path counts, then for every ordered
// pair (s, t) and every v: sigma_st(v) = sigma_sv sigma_vt when d(s,v) + d(v,t) = d(s,t).
// O(n^3); normalised like exact_betweenness.
std::vector<double> naive_betweenness(const CompactGraph& g) {
  const int n = g.num_vertices();
  std::vector<std::vector<int>> dist(static_cast<std::size_t>(n));
  std::vector<std::vector<double>> sigma(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    auto& d = dist[static_cast<std::size_t>(s)];
    auto& c = sigma[static_cast<std::size_t>(s)];
    d.assign(static_cast<std::size_t>(n), -1);
    c.assign(static_cast<std::size_t>(n), 0.0);
    d[static_cast<std::size_t>(s)] = 0;
    c[static_cast<std::size_t>(s)] = 1.0;
    std::vector<int> queue{s};
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const int u = queue[h];
      for (int v : g.neighbours(u)) {
        if (d[static_cast<std::size_t>(v)] < 0) {
          d[static_cast<std::size_t>(v)] = d[static_cast<std::size_t>(u)] + 1;
          queue.push_back(v);
        }
        if (d[static_cast<std::size_t>(v)] == d[static_cast<std::size_t>(u)] + 1)
          c[static_cast<std::size_t>(v)] += c[static_cast<std::size_t>(u)];
      }
    }
  }
  std::vector<double> out(static_cast<std::size_t>(n), 0.0);
  for (int s = 0; s < n; ++s) {
    for (int t = 0; t < n; ++t) {
      const int dst = dist[static_cast<std::size_t>(s)][static_cast<std::size_t>(t)];
      if (s == t || dst < 0) continue;
      for (int v = 0; v < n; ++v) {
        if (v == s || v == t) continue;
        const int a = dist[static_cast<std::size_t>(s)][static_cast<std::size_t>(v)];
        const int b = dist[static_cast<std::size_t>(v)][static_cast<std::size_t>(t)];
        if (a >= 0 && b >= 0 && a + b == dst) {
          out[static_cast<std::size_t>(v)] += sigma[static_cast<std::size_t>(s)][static_cast<std::size_t>(v)] *
                                              sigma[static_cast<std::size_t>(v)][static_cast<std::size_t>(t)] /
                                              sigma[static_cast<std::size_t>(s)][static_cast<std::size_t>(t)];
        }
      }
    }
  }
  // Ordered pairs: directed normaliser (n-1)(n-2); for undirected graphs each unordered pair was
  // counted twice and the normaliser is halved, so the factor is the same.
  const double factor = n < 3 ? 0.0 : 1.0 / ((n - 1.0) * (n - 2.0));
  for (double& c : out) c *= factor;
  return out;
}

void check_close(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("vertex " << i << ": " << a[i] << " vs " << b[i]);
    CHECK(std::abs(a[i] - b[i]) <= tolerance * std::max(1.0, std::abs(b[i])));
  }
}

std::shared_ptr<const GridMap> open_grid(int rows, int cols) {
  return test::parse_map(test::open_grid_text(rows, cols), "<open grid>");
}

}  // namespace

TEST_CASE("betweenness: corridor walked once, hand-computed") {
  const auto map = test::parse_map(test::corridor_text);
  // Undirected path graph of 5 vertices: C(v) = v (4 - v) pairs, normaliser (n-1)(n-2)/2 = 6.
  BetweennessSource undirected(test::context_for(map));
  test::feed_path(undirected, {0, 1, 2, 3, 4}, true);
  const std::vector<double> expected_u{0.0, 3.0 / 6.0, 4.0 / 6.0, 3.0 / 6.0, 0.0};
  check_close({undirected.scores().begin(), undirected.scores().end()}, expected_u, 1e-15);
  CHECK(undirected.subgoals() == SubgoalList{2});

  // Directed chain 0 -> 1 -> ... -> 4: only pairs s < t connect, v (4 - v) of them through v,
  // normaliser (n-1)(n-2) = 12.
  BetweennessConfig config;
  config.directed = true;
  BetweennessSource directed(test::context_for(map), config);
  test::feed_path(directed, {0, 1, 2, 3, 4}, true);
  const std::vector<double> expected_d{0.0, 3.0 / 12.0, 4.0 / 12.0, 3.0 / 12.0, 0.0};
  check_close({directed.scores().begin(), directed.scores().end()}, expected_d, 1e-15);
}

TEST_CASE("betweenness: the door of two small rooms, hand-computed") {
  const auto map = test::parse_map(test::small_two_rooms_text);
  REQUIRE(map->num_states() == 19);
  BetweennessSource source(test::context_for(map));
  test::feed_all_moves(source);
  // The door (state 9) is a cut vertex between 9 cells on each side: every one of the 81 pairs
  // has all its shortest paths through it, and no other pair does. Normaliser 18 * 17 / 2.
  CHECK(source.scores()[9] == doctest::Approx(81.0 / 153.0).epsilon(1e-14));
  // A state never observed scores 0; here all are observed, the corners score least.
  CHECK(source.scores()[0] < source.scores()[8]);
  // Its two neighbours (8 and 10) carry 80 of those pairs (the other 8 cells of their room to
  // the door and the 9 cells beyond) plus 5 pairs' worth of their own room's paths: 1 for
  // (1,3)-(3,3), and 2/3 + 1/2 + 1/2 + 1/3 from each of (1,3) and (3,3) to (3,2)/(1,2), (3,1)/(1,1),
  // (2,2) and (2,1). So they outrank the door, and NMS keeps both (Chebyshev distance 2).
  CHECK(source.scores()[8] == doctest::Approx(85.0 / 153.0).epsilon(1e-14));
  CHECK(source.scores()[10] == doctest::Approx(85.0 / 153.0).epsilon(1e-14));
  CHECK(source.subgoals() == SubgoalList{8, 10});
}

TEST_CASE("betweenness: Boost equals a naive all-pairs count on observed graphs") {
  const auto map = test::parse_map(test::two_rooms_text);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto experience = test::record_experience(map, 10, seed);
    const TransitionCounts counts = test::counts_of(experience, map->num_states());
    for (GraphKind kind : {GraphKind::undirected, GraphKind::directed}) {
      INFO("seed " << seed << (kind == GraphKind::directed ? " directed" : " undirected"));
      const CompactGraph g = compact_graph(counts, kind);
      const auto exact = exact_betweenness(g);
      check_close(exact, naive_betweenness(g), 1e-12);
      // With every vertex a pivot, the sampled estimator is the exact algorithm.
      std::vector<int> all(static_cast<std::size_t>(g.num_vertices()));
      std::iota(all.begin(), all.end(), 0);
      check_close(pivot_betweenness(g, all), exact, 1e-12);
    }
  }
}

TEST_CASE("betweenness: no path-count overflow on a 40 x 40 open grid") {
  // Between opposite corners of a 40 x 40 grid there are C(78, 39) ~ 2.7e22 shortest paths: an
  // integer sigma (Boost's default) overflows; ours counts in double.
  const auto map = open_grid(40, 40);
  BetweennessSource source(test::context_for(map));
  test::feed_all_moves(source);
  const CompactGraph g = compact_graph(source.transitions(), GraphKind::undirected);
  std::vector<int> all(static_cast<std::size_t>(g.num_vertices()));
  std::iota(all.begin(), all.end(), 0);
  const auto exact = exact_betweenness(g);
  check_close(exact, pivot_betweenness(g, all), 1e-9);
  // The centre of an open square is the most central cell; corners are endpoints only.
  const int centre = *map->state_at({20, 20});
  const int corner = *map->state_at({1, 1});
  CHECK(exact[static_cast<std::size_t>(centre)] > 10 * exact[static_cast<std::size_t>(corner)]);
}

TEST_CASE("betweenness: pivots are distinct, sorted and seed-determined") {
  Rng a(5);
  Rng b(5);
  const auto p = draw_pivots(50, 10, a);
  CHECK(p == draw_pivots(50, 10, b));
  CHECK(p.size() == 10);
  CHECK(std::adjacent_find(p.begin(), p.end(), [](int x, int y) { return x >= y; }) == p.end());
  Rng c(6);
  CHECK(p != draw_pivots(50, 10, c));
  CHECK(draw_pivots(4, 10, c).size() == 4);
}

TEST_CASE("betweenness: sampled mode uses the context seed and falls back to exact") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 5, 11);
  BetweennessConfig sampled;
  sampled.pivots = 8;
  BetweennessSource a(test::context_for(map, 1), sampled);
  BetweennessSource b(test::context_for(map, 1), sampled);
  BetweennessSource c(test::context_for(map, 2), sampled);
  test::replay(a, experience);
  test::replay(b, experience);
  test::replay(c, experience);
  CHECK(std::equal(a.scores().begin(), a.scores().end(), b.scores().begin()));
  CHECK(!std::equal(a.scores().begin(), a.scores().end(), c.scores().begin()));
  BetweennessConfig many;
  many.pivots = 100000;
  BetweennessSource d(test::context_for(map, 1), many);
  BetweennessSource exact(test::context_for(map, 1));
  test::replay(d, experience);
  test::replay(exact, experience);
  CHECK(std::equal(d.scores().begin(), d.scores().end(), exact.scores().begin()));
}

TEST_SUITE("slow") {
  TEST_CASE("betweenness: the Brandes-Pich estimate is unbiased and its error shrinks with K") {
    // The graph SARSA observes in 30 episodes of 200 steps on an open 20 x 20 grid.
    const auto map = open_grid(20, 20);
    const auto experience = test::record_experience(map, 30, 4, 0.33, 200);
    const TransitionCounts counts = test::counts_of(experience, map->num_states());
    const CompactGraph g = compact_graph(counts, GraphKind::undirected);
    const int n = g.num_vertices();
    REQUIRE(n > 100);
    const auto exact = exact_betweenness(g);
    const double exact_sum = std::accumulate(exact.begin(), exact.end(), 0.0);
    // y_p = the single-pivot estimate from p. The K-pivot estimate is the mean of y_p over K pivots
    // drawn without replacement, so its exact mean is the mean of y_p over all p and its exact
    // variance var_p(y) / K * (n - K) / (n - 1) (finite-population correction).
    std::vector<std::vector<double>> single(static_cast<std::size_t>(n));
    for (int p = 0; p < n; ++p) {
      const int one[] = {p};
      single[static_cast<std::size_t>(p)] = pivot_betweenness(g, one);
    }
    std::vector<double> population_var(static_cast<std::size_t>(n), 0.0);
    for (int v = 0; v < n; ++v) {
      double m = 0.0;
      for (int p = 0; p < n; ++p) m += single[static_cast<std::size_t>(p)][static_cast<std::size_t>(v)];
      m /= n;
      CHECK(m == doctest::Approx(exact[static_cast<std::size_t>(v)]).epsilon(1e-12));
      double var = 0.0;
      for (int p = 0; p < n; ++p) {
        const double d = single[static_cast<std::size_t>(p)][static_cast<std::size_t>(v)] - m;
        var += d * d;
      }
      population_var[static_cast<std::size_t>(v)] = var / n;
    }
    const auto top = static_cast<int>(std::max_element(exact.begin(), exact.end()) - exact.begin());
    const int draws = 400;
    double previous_error = 1e300;
    for (int k : {4, 16, 64}) {
      std::vector<double> mean(static_cast<std::size_t>(n), 0.0);
      double relative_l1 = 0.0;
      int top_near = 0;
      for (int d = 0; d < draws; ++d) {
        Rng rng(derive_seed(99, static_cast<std::uint64_t>(d)));
        const auto est = pivot_betweenness(g, draw_pivots(n, k, rng));
        double err = 0.0;
        for (int v = 0; v < n; ++v) {
          mean[static_cast<std::size_t>(v)] += est[static_cast<std::size_t>(v)] / draws;
          err += std::abs(est[static_cast<std::size_t>(v)] - exact[static_cast<std::size_t>(v)]);
        }
        relative_l1 += err / exact_sum / draws;
        const auto arg = static_cast<int>(std::max_element(est.begin(), est.end()) - est.begin());
        if (chebyshev(map->cell(g.states[static_cast<std::size_t>(arg)]),
                      map->cell(g.states[static_cast<std::size_t>(top)])) <= 1)
          ++top_near;
      }
      // Unbiasedness: at every vertex the mean of 400 estimates lies within 5 exact standard errors
      // of the exact value (5 sigma keeps the family-wise false-alarm rate small for n ~ 400).
      int outside = 0;
      for (int v = 0; v < n; ++v) {
        const double se = std::sqrt(population_var[static_cast<std::size_t>(v)] / k * (n - k) / (n - 1.0) / draws);
        if (std::abs(mean[static_cast<std::size_t>(v)] - exact[static_cast<std::size_t>(v)]) > 5.0 * se + 1e-12)
          ++outside;
      }
      MESSAGE("pivots K=" << k << " of n=" << n << ": mean relative L1 error " << relative_l1
                          << ", argmax within 1 cell of the exact argmax in " << top_near << "/" << draws);
      CHECK(outside == 0);
      CHECK(relative_l1 < previous_error);
      previous_error = relative_l1;
    }
  }
}

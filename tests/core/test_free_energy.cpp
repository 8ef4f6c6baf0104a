// free_energy.hpp: pi_B, one space's evaluation by hand, the aggregation statistics (eq. 28),
// phi(s), the belief statistics n/S1/S2, the model-change counting rules (eq. 14), the
// configuration, and the pi* acting mode.
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>
#include <set>
#include <thread>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/thompson.hpp"

using namespace subgoal;
using subgoal::test::FakeLearner;
using subgoal::test::id;
using subgoal::test::map_from;
using subgoal::test::room;

namespace {

// Seven free cells in a row, ids 0..6 at columns 1..7; goal = 6. With L = 2, phi(k) = {k-1, k, k+1}.
const char* corridor_text = "name corridor\n#########\n#S.....G#\n#########\n";

// One space's evaluation written out from docs/specification.md, using the (separately tested) exact pi_TS.
SpaceEvaluation naive_space(const std::vector<ActionStats>& st, const double* main_ts, double eps,
                            const FreeEnergyConfig& cfg) {
  SpaceEvaluation out;
  const int n = static_cast<int>(st.size());
  out.num_actions = n;
  const double L = std::log(3.0 / cfg.nu);
  std::vector<double> lo(st.size()), hi(st.size()), ts(st.size());
  for (int a = 0; a < n; ++a) {
    const ActionStats& s = st[static_cast<std::size_t>(a)];
    double sd = 0.0;
    if (s.n >= 2) {
      const double r = (s.n * s.s2 - s.s1 * s.s1) / (s.n * (s.n - 1));
      sd = r > 0 ? std::sqrt(r) : 0.0;
    }
    const double cnt = s.n == 0 ? 1.0 : s.n;
    out.mu[static_cast<std::size_t>(a)] = sd * std::sqrt(2 * L / cnt) + 3 * L / cnt;
    lo[static_cast<std::size_t>(a)] = s.q - out.mu[static_cast<std::size_t>(a)];
    hi[static_cast<std::size_t>(a)] = s.q + out.mu[static_cast<std::size_t>(a)];
  }
  thompson_exact(lo, hi, ts);
  double best = st[0].q;
  for (const auto& s : st) best = std::max(best, s.q);
  int greedy = 0;
  for (const auto& s : st) greedy += s.q == best;
  double z = 0.0;
  for (int a = 0; a < n; ++a) {
    const auto k = static_cast<std::size_t>(a);
    out.pi_ts[k] = ts[k];
    out.pi_b[k] = eps / n + (st[k].q == best ? (1 - eps) / greedy : 0.0);
    const double u = std::log(ts[k]);
    const double um = main_ts ? std::log(main_ts[k]) : u;
    const double uhat = u - (1 / cfg.beta) * (u - um);
    out.pi_star[k] = out.pi_b[k] * std::exp(cfg.alpha * uhat);
    z += out.pi_star[k];
  }
  double f = 0.0;
  for (int a = 0; a < n; ++a) {
    const auto k = static_cast<std::size_t>(a);
    out.pi_star[k] /= z;
    const double p = out.pi_star[k];
    if (p == 0) continue;
    const double tm = main_ts ? main_ts[k] : ts[k];
    f += p * ((1 / cfg.alpha) * std::log(p / out.pi_b[k]) + (1 / cfg.beta) * std::log(p / tm) - std::log(ts[k]));
  }
  out.free_energy = f;
  return out;
}

SourceContext context_for(std::shared_ptr<const GridMap> m, int actions = 4, std::uint64_t seed = 0) {
  return SourceContext{std::move(m), actions, seed};
}

std::string parameter_of_error(const ParamMap& params) {
  try {
    (void)FreeEnergyConfig::from_params(params);
  } catch (const ConfigError& e) {
    return e.parameter();
  }
  return "no error";
}

}  // namespace

TEST_CASE("free energy: epsilon_greedy_probabilities (pi_B), with ties sharing the greedy mass") {
  std::vector<double> out(4);
  epsilon_greedy_probabilities(std::vector<double>{1, 2, 3, 0}, 0.3, out);
  const double expect[4] = {0.075, 0.075, 0.775, 0.075};
  for (int a = 0; a < 4; ++a) CHECK(out[static_cast<std::size_t>(a)] == doctest::Approx(expect[a]).epsilon(1e-15));
  // Two maxima share 1 - epsilon: 0.075 + 0.35 = 0.425 each.
  epsilon_greedy_probabilities(std::vector<double>{2, 2, 0, 1}, 0.3, out);
  CHECK(out[0] == doctest::Approx(0.425).epsilon(1e-15));
  CHECK(out[1] == doctest::Approx(0.425).epsilon(1e-15));
  CHECK(out[2] == doctest::Approx(0.075).epsilon(1e-15));
  CHECK(out[3] == doctest::Approx(0.075).epsilon(1e-15));
  // All equal: uniform for any epsilon.
  for (double eps : {0.0, 0.3, 1.0}) {
    epsilon_greedy_probabilities(std::vector<double>{-1, -1, -1, -1}, eps, out);
    for (double v : out) CHECK(v == doctest::Approx(0.25).epsilon(1e-15));
  }
  // epsilon 0: one-hot; epsilon 1: uniform.
  epsilon_greedy_probabilities(std::vector<double>{0, 5, 1, 1}, 0.0, out);
  CHECK(out == std::vector<double>{0, 1, 0, 0});
  epsilon_greedy_probabilities(std::vector<double>{0, 5, 1, 1}, 1.0, out);
  CHECK(out == std::vector<double>{0.25, 0.25, 0.25, 0.25});
  // Five actions.
  std::vector<double> five(5);
  epsilon_greedy_probabilities(std::vector<double>{0, 0, 0, 0, 1}, 0.5, five);
  CHECK(five[4] == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(five[0] == doctest::Approx(0.1).epsilon(1e-15));
}

TEST_CASE("free energy: evaluate_space on a hand-computed two-action example, both spaces") {
  // nu = 3/e makes ln(3/nu) = 1, so mu = sd sqrt(2/n) + 3/n (n -> 1 when 0). alpha 2, beta 4.
  FreeEnergyConfig cfg;
  cfg.alpha = 2.0;
  cfg.beta = 4.0;
  cfg.nu = 3.0 / std::exp(1.0);
  const double eps = 0.2;

  // Main space. a0: n = 0, Q = 0 -> mu = 3: X0 ~ U[-3, 3].
  //             a1: n = 6, S1 = 6, S2 = 21 -> sd^2 = (6*21 - 36)/(6*5) = 3, mu = sqrt(3) sqrt(2/6) + 3/6
  //                 = 1.5, Q = 1.5: X1 ~ U[0, 3].
  // pi_TS: P(X1 > X0) = int_0^3 (1/3)(x+3)/6 dx = 13.5/18 = 0.75 -> (0.25, 0.75).
  // pi_B (epsilon 0.2, a1 greedy) = (0.1, 0.9).
  // pi* ~ pi_B pi_TS^alpha = (0.1 * 0.0625, 0.9 * 0.5625) = (0.00625, 0.50625), z = 0.5125
  //     -> (1/82, 81/82).
  // F = sum_a pi*(a) [ (1/2) ln(pi*/pi_B) + (1/4) ln(pi*/pi_TS) - ln pi_TS ]
  //   = (1/82)  [0.5 ln((1/82)/0.1)  + 0.25 ln((1/82)/0.25)  - ln 0.25]
  //   + (81/82) [0.5 ln((81/82)/0.9) + 0.25 ln((81/82)/0.75) - ln 0.75]
  //   = 0.393031995821716...
  const std::vector<ActionStats> main_stats = {{0, 0, 0, 0.0}, {6, 6, 21, 1.5}};
  SpaceEvaluation m;
  evaluate_space(main_stats, nullptr, eps, cfg, m);
  CHECK(m.num_actions == 2);
  CHECK(m.n[0] == 0);
  CHECK(m.n[1] == 6);
  CHECK(m.q[1] == 1.5);
  CHECK(m.mu[0] == doctest::Approx(3.0).epsilon(1e-14));
  CHECK(m.mu[1] == doctest::Approx(1.5).epsilon(1e-14));
  CHECK(m.pi_ts[0] == doctest::Approx(0.25).epsilon(1e-13));
  CHECK(m.pi_ts[1] == doctest::Approx(0.75).epsilon(1e-13));
  CHECK(m.pi_b[0] == doctest::Approx(0.1).epsilon(1e-15));
  CHECK(m.pi_b[1] == doctest::Approx(0.9).epsilon(1e-15));
  CHECK(m.pi_star[0] == doctest::Approx(1.0 / 82).epsilon(1e-12));
  CHECK(m.pi_star[1] == doctest::Approx(81.0 / 82).epsilon(1e-12));
  CHECK(m.free_energy == doctest::Approx(0.3930319958217165).epsilon(1e-12));

  // Aggregation space. a0: n = 3, S1 = S2 = 0, Q = 0 -> sd = 0, mu = 3/3 = 1: U[-1, 1].
  //                    a1: n = 3, S1 = 3, S2 = 3 (three 1s), Q = 1 -> sd = 0, mu = 1: U[0, 2].
  // pi_TS_agg: P(X0 > X1) needs both in [0,1] (1/2 * 1/2) and X0 above (1/2) = 1/8 -> (0.125, 0.875).
  // pi_B_agg = (0.1, 0.9).
  // U^ = U_agg - (1/beta)(U_agg - U_main): pi* ~ pi_B pi_TS_agg^(alpha (1 - 1/beta)) pi_TS_main^(alpha/beta)
  //   a0: 0.1 * 0.125^1.5 * 0.25^0.5 = 0.00220970869...
  //   a1: 0.9 * 0.875^1.5 * 0.75^0.5 = 0.63794791249...
  //   -> pi*_agg = (0.0034518197051185, 0.9965481802948815).
  // F_agg = sum pi* [ (1/2) ln(pi*/pi_B_agg) + (1/4) ln(pi*/pi_TS_main) - ln pi_TS_agg ] = 0.2523290767...
  const std::vector<ActionStats> agg_stats = {{3, 0, 0, 0.0}, {3, 3, 3, 1.0}};
  SpaceEvaluation g;
  evaluate_space(agg_stats, &m, eps, cfg, g);
  CHECK(g.mu[0] == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(g.mu[1] == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(g.pi_ts[0] == doctest::Approx(0.125).epsilon(1e-13));
  CHECK(g.pi_ts[1] == doctest::Approx(0.875).epsilon(1e-13));
  CHECK(g.pi_star[0] == doctest::Approx(0.0034518197051185153).epsilon(1e-12));
  CHECK(g.pi_star[1] == doctest::Approx(0.9965481802948815).epsilon(1e-12));
  CHECK(g.free_energy == doctest::Approx(0.25232907674040533).epsilon(1e-12));
  // eq. 29: F_agg = 0.252 < F_main = 0.393, so m* = Agg here.
  CHECK(g.free_energy + cfg.tie_tolerance < m.free_energy);

  // The same statistics evaluated as a main space (no main pi_TS) give a different pi*: the
  // beta-weighted pull towards the main space's pi_TS is what differs.
  SpaceEvaluation as_main;
  evaluate_space(agg_stats, nullptr, eps, cfg, as_main);
  CHECK(as_main.pi_star[0] != doctest::Approx(g.pi_star[0]).epsilon(1e-6));
}

TEST_CASE("free energy: evaluate_space agrees with the formulas written out, on random statistics") {
  const std::uint64_t seed = 99;
  CAPTURE(seed);
  Rng rng(seed);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(4);
    FreeEnergyConfig cfg;
    cfg.alpha = 0.5 + 6 * rng.uniform();
    cfg.beta = 0.5 + 10 * rng.uniform();
    cfg.nu = 0.01 + 0.5 * rng.uniform();
    const double eps = rng.uniform();
    auto random_stats = [&] { return test::random_action_stats(rng, n); };
    const auto main_stats = random_stats();
    const auto agg_stats = random_stats();
    SpaceEvaluation m, g;
    evaluate_space(main_stats, nullptr, eps, cfg, m);
    evaluate_space(agg_stats, &m, eps, cfg, g);
    const SpaceEvaluation nm = naive_space(main_stats, nullptr, eps, cfg);
    const SpaceEvaluation ng = naive_space(agg_stats, m.pi_ts.data(), eps, cfg);
    for (int a = 0; a < n; ++a) {
      CAPTURE(a);
      const auto k = static_cast<std::size_t>(a);
      CHECK(m.mu[k] == doctest::Approx(nm.mu[k]).epsilon(1e-12));
      CHECK(m.pi_b[k] == doctest::Approx(nm.pi_b[k]).epsilon(1e-14));
      CHECK(m.pi_star[k] == doctest::Approx(nm.pi_star[k]).epsilon(1e-10));
      CHECK(g.pi_star[k] == doctest::Approx(ng.pi_star[k]).epsilon(1e-10));
    }
    CHECK(std::fabs(m.free_energy - nm.free_energy) < 1e-11);
    CHECK(std::fabs(g.free_energy - ng.free_energy) < 1e-11);
    CHECK(std::accumulate(m.pi_star.begin(), m.pi_star.begin() + n, 0.0) == doctest::Approx(1.0).epsilon(1e-13));
    CHECK(std::accumulate(g.pi_star.begin(), g.pi_star.begin() + n, 0.0) == doctest::Approx(1.0).epsilon(1e-13));
    CHECK(std::isfinite(m.free_energy));
    CHECK(std::isfinite(g.free_energy));
  }
}

TEST_CASE("free energy: evaluate_space gives the same bits whatever was evaluated before, on any thread") {
  // The hot path memoises ln and exp per thread for recurring arguments; no result may depend on
  // what the memo holds. Evaluate random pairs of spaces forward, then backward (other memo
  // contents), then backward on a fresh thread (an empty memo), and compare every field exactly.
  Rng rng(2024);
  struct Case {
    std::vector<ActionStats> main, agg;
    double eps;
  };
  std::vector<Case> cases;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + rng.below(8);
    auto random_stats = [&] {
      std::vector<ActionStats> st(static_cast<std::size_t>(n));
      for (auto& s : st) {
        s.n = static_cast<double>(rng.below(30));
        s.q = static_cast<double>(rng.below(3)) - 1 + (trial % 3 == 0 ? 0.0 : 0.1 * rng.uniform());
        s.s1 = s.n * s.q;
        s.s2 = s.n * (s.q * s.q + 0.01 * rng.uniform());
      }
      return st;
    };
    cases.push_back({random_stats(), random_stats(), trial % 2 == 0 ? 0.3 : rng.uniform()});
  }
  const FreeEnergyConfig cfg;
  auto evaluate_all = [&](bool backward) {
    std::vector<std::pair<SpaceEvaluation, SpaceEvaluation>> out(cases.size());
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const std::size_t i = backward ? cases.size() - 1 - k : k;
      evaluate_space(cases[i].main, nullptr, cases[i].eps, cfg, out[i].first);
      evaluate_space(cases[i].agg, &out[i].first, cases[i].eps, cfg, out[i].second);
    }
    return out;
  };
  const auto forward = evaluate_all(false);
  const auto backward = evaluate_all(true);
  std::vector<std::pair<SpaceEvaluation, SpaceEvaluation>> other_thread;
  std::thread([&] { other_thread = evaluate_all(true); }).join();
  auto same_bits = [](const SpaceEvaluation& x, const SpaceEvaluation& y) {  // == on doubles: exact
    return x.num_actions == y.num_actions && x.q == y.q && x.n == y.n && x.mu == y.mu && x.pi_ts == y.pi_ts &&
           x.log_pi_ts == y.log_pi_ts && x.pi_b == y.pi_b && x.pi_star == y.pi_star && x.free_energy == y.free_energy;
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CAPTURE(i);
    CHECK(same_bits(forward[i].first, backward[i].first));
    CHECK(same_bits(forward[i].second, backward[i].second));
    CHECK(same_bits(forward[i].first, other_thread[i].first));
    CHECK(same_bits(forward[i].second, other_thread[i].second));
  }
}

TEST_CASE("free energy: aggregate_stats, eq. 28 weighted mean, plain mean where n_Agg = 0") {
  // Two neighbours, two actions.
  //   action 0: n = (1, 3), Q = (2, 6) -> n_Agg = 4, Q_Agg = (1*2 + 3*6)/4 = 5; S sums add.
  //   action 1: n = (0, 0), Q = (1, 4) -> n_Agg = 0, Q_Agg = plain mean (1 + 4)/2 = 2.5.
  const ActionStats row_a[2] = {{1, 2, 4, 2}, {0, 0, 0, 1}};
  const ActionStats row_b[2] = {{3, 15, 80, 6}, {0, 0, 0, 4}};
  const ActionStats* rows[] = {row_a, row_b};
  ActionStats out[2];
  aggregate_stats(rows, 2, out);
  CHECK(out[0].n == 4);
  CHECK(out[0].s1 == 17);
  CHECK(out[0].s2 == 84);
  CHECK(out[0].q == doctest::Approx(5.0).epsilon(1e-15));
  CHECK(out[1].n == 0);
  CHECK(out[1].q == doctest::Approx(2.5).epsilon(1e-15));
  // Neighbours without updates do not pull the weighted mean: n = (0, 2), Q = (100, 1) -> 1.
  const ActionStats c[1] = {{0, 0, 0, 100}}, d[1] = {{2, 2, 2, 1}};
  const ActionStats* rows2[] = {c, d};
  ActionStats out2[1];
  aggregate_stats(rows2, 1, out2);
  CHECK(out2[0].q == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(out2[0].n == 2);
  // A single neighbour (s itself): the aggregate is its own statistics.
  const ActionStats* self[] = {d};
  aggregate_stats(self, 1, out2);
  CHECK(out2[0].n == d[0].n);
  CHECK(out2[0].s1 == d[0].s1);
  CHECK(out2[0].s2 == d[0].s2);
  CHECK(out2[0].q == d[0].q);
}

TEST_CASE("free energy: phi(s) for L = 2 is the 3x3 block of free cells, walls ignored") {
  const auto m = room("two-rooms");
  const FreeEnergySource src(context_for(m));
  auto phi = [&](int r, int c) {
    const auto span = src.neighbourhood(id(*m, r, c));
    return std::vector<StateId>(span.begin(), span.end());
  };
  // A corner cell: the border cuts the block to 2x2.
  CHECK(phi(1, 1) == std::vector<StateId>{id(*m, 1, 1), id(*m, 1, 2), id(*m, 2, 1), id(*m, 2, 2)});
  // An interior cell: the full 3x3 block.
  CHECK(phi(3, 3).size() == 9);
  // Beside the doorway: (5,5)'s block has (4,6) and (6,6) walls, keeps the doorway (5,6).
  std::vector<StateId> expect = {id(*m, 4, 4), id(*m, 4, 5), id(*m, 5, 4), id(*m, 5, 5),
                                 id(*m, 5, 6), id(*m, 6, 4), id(*m, 6, 5)};
  CHECK(phi(5, 5) == expect);
  // The doorway itself: both rooms' columns 5 and 7, rows 4..6.
  expect = {id(*m, 4, 5), id(*m, 4, 7), id(*m, 5, 5), id(*m, 5, 6), id(*m, 5, 7), id(*m, 6, 5), id(*m, 6, 7)};
  CHECK(phi(5, 6) == expect);
  // Next to the dividing wall, (4,5)'s block reaches (5,6) diagonally through the wall corner:
  // walls are ignored, only Euclidean distance counts.
  const std::vector<StateId> near_wall = phi(4, 5);
  CHECK(std::count(near_wall.begin(), near_wall.end(), id(*m, 5, 6)) == 1);
  CHECK(near_wall.size() == 7);
}

TEST_CASE("free energy: phi(s) equals a naive Euclidean search for several L on several maps") {
  for (const char* name : {"two-rooms", "four-rooms", "nine-rooms"}) {
    for (double L : {0.5, 1.0, 1.0001, 1.5, 2.0, 2.5, 3.0}) {
      CAPTURE(name);
      CAPTURE(L);
      const auto m = room(name);
      FreeEnergyConfig cfg;
      cfg.aggregation_radius = L;
      const FreeEnergySource src(context_for(m), cfg);
      for (StateId s = 0; s < m->num_states(); ++s) {
        CAPTURE(s);
        std::vector<StateId> naive;
        for (StateId t = 0; t < m->num_states(); ++t) {
          const double dr = m->cell(s).row - m->cell(t).row, dc = m->cell(s).col - m->cell(t).col;
          if (dr * dr + dc * dc < L * L) naive.push_back(t);
        }
        const auto got = src.neighbourhood(s);
        REQUIRE(std::vector<StateId>(got.begin(), got.end()) == naive);
      }
    }
  }
  // With L = 3, (2,5) in two-rooms sees (2,7) on the other side of the wall.
  const auto m = room("two-rooms");
  FreeEnergyConfig cfg;
  cfg.aggregation_radius = 3.0;
  const FreeEnergySource src(context_for(m), cfg);
  const auto phi = src.neighbourhood(id(*m, 2, 5));
  CHECK(std::count(phi.begin(), phi.end(), id(*m, 2, 7)) == 1);
}

TEST_CASE("free energy: the statistics n, S1, S2 after known updates") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4);
  src.begin_episode(0, fl.view());
  // Three updates of (0, 1); the statistics use the value Q(0,1) has right after each update
  // (the learner's table as the observer sees it), not the reward.
  for (double q : {1.0, 3.0, -2.0}) {
    fl.set(0, 1, q);
    src.observe({0, 1, -1.0, 1, false, false}, fl.view());
  }
  const ActionStats& st = src.stats(0, 1);
  CHECK(st.n == 3);
  CHECK(st.s1 == 2.0);   // 1 + 3 - 2
  CHECK(st.s2 == 14.0);  // 1 + 9 + 4
  CHECK(st.q == -2.0);
  // Other pairs are untouched.
  for (StateId s = 0; s < m->num_states(); ++s)
    for (ActionId a = 0; a < 4; ++a)
      if (!(s == 0 && a == 1)) {
        CHECK(src.stats(s, a).n == 0);
        CHECK(src.stats(s, a).s1 == 0);
        CHECK(src.stats(s, a).s2 == 0);
      }
  // The main-space interval of (0,1): sd^2 = (3*14 - 4)/(3*2) = 38/6.
  const StateEvaluation e = src.evaluate(0, 0.3);
  const double L = std::log(60.0);
  CHECK(e.main.mu[1] == doctest::Approx(std::sqrt(38.0 / 6.0) * std::sqrt(2 * L / 3) + L).epsilon(1e-13));
  CHECK(e.main.n[1] == 3);
  // The aggregation space of state 1 (phi = {0,1,2}) sums them: n_Agg(1, 1) = 3, Q_Agg = -2.
  const StateEvaluation e1 = src.evaluate(1, 0.3);
  CHECK(e1.aggregation.n[1] == 3);
  CHECK(e1.aggregation.q[1] == -2.0);
  CHECK(e1.main.n[1] == 0);
}

TEST_CASE("free energy: with a real learner, the statistics count its updates and track its Q") {
  const std::uint64_t seed = 12;
  CAPTURE(seed);
  const auto m = room("two-rooms");
  const GridWorld env(m);
  Sarsa learner(env.num_states(), 4);
  FreeEnergySource src(context_for(m, 4, seed));
  // Record, per (s,a), each value Q(s,a) takes right after its update.
  struct Recorder {
    std::vector<std::vector<double>> values;
    void on_episode_begin(StateId, const Sarsa&) {}
    void on_step(const Transition& t, const Sarsa& l) {
      values[static_cast<std::size_t>(t.state * 4 + t.action)].push_back(l.q(t.state, t.action));
    }
    void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
  } rec{std::vector<std::vector<double>>(static_cast<std::size_t>(env.num_states() * 4))};
  Rng rng(seed);
  for (int e = 0; e < 10; ++e) run_episode(env, learner, rng, 100, rec, src);
  int touched = 0;
  for (StateId s = 0; s < env.num_states(); ++s)
    for (ActionId a = 0; a < 4; ++a) {
      const auto& v = rec.values[static_cast<std::size_t>(s * 4 + a)];
      const ActionStats& st = src.stats(s, a);
      CHECK(st.n == static_cast<double>(v.size()));
      double s1 = 0, s2 = 0;
      for (double x : v) {
        s1 += x;
        s2 += x * x;
      }
      CHECK(st.s1 == doctest::Approx(s1).epsilon(1e-12));
      CHECK(st.s2 == doctest::Approx(s2).epsilon(1e-12));
      if (!v.empty()) {
        ++touched;
        CHECK(st.q == learner.q(s, a));
      }
    }
  CHECK(touched > 50);
}

TEST_CASE("free energy: a fresh source is exactly tied (F = ln 4 in both spaces) and m* = Main") {
  const auto m = room("two-rooms");
  const FreeEnergySource src(context_for(m));
  for (StateId s = 0; s < m->num_states(); ++s) {
    CAPTURE(s);
    const StateEvaluation e = src.evaluate(s, 0.3);
    // All intervals identical -> pi_TS uniform; Q all 0 -> pi_B uniform; so pi* uniform and
    // F = sum (1/4)[0 + 0 - ln(1/4)] = ln 4.
    CHECK(e.main.free_energy == doctest::Approx(std::log(4.0)).epsilon(1e-14));
    CHECK(e.aggregation.free_energy == e.main.free_energy);
    CHECK(e.best == Space::main);
    for (int a = 0; a < 4; ++a)
      CHECK(e.main.pi_star[static_cast<std::size_t>(a)] == doctest::Approx(0.25).epsilon(1e-14));
  }
  CHECK(std::all_of(src.model_changes().begin(), src.model_changes().end(), [](double v) { return v == 0.0; }));
}

TEST_CASE("free energy: the source's evaluate composes aggregate_stats and evaluate_space, m* uses the tolerance") {
  const std::uint64_t seed = 31;
  CAPTURE(seed);
  const auto m = room("two-rooms");
  const GridWorld env(m);
  Sarsa learner(env.num_states(), 4);
  FreeEnergySource src(context_for(m, 4, seed));
  Rng rng(seed);
  for (int e = 0; e < 15; ++e) run_episode(env, learner, rng, 100, src);
  const FreeEnergyConfig cfg;
  int agg = 0;
  // Several epsilons, revisited, so a stale main-space cache entry would show.
  for (const double eps : {0.3, 0.1, 0.3, 1.0, 0.0, 0.3})
    for (StateId s = 0; s < m->num_states(); ++s) {
      CAPTURE(eps);
      CAPTURE(s);
      const StateEvaluation e = src.evaluate(s, eps);
      std::vector<ActionStats> own(4);
      for (ActionId a = 0; a < 4; ++a) own[static_cast<std::size_t>(a)] = src.stats(s, a);
      std::vector<const ActionStats*> rows;
      for (StateId t : src.neighbourhood(s)) rows.push_back(&src.stats(t, 0));
      std::vector<ActionStats> pooled(4);
      aggregate_stats(rows, 4, pooled);
      const SpaceEvaluation nm = naive_space(own, nullptr, eps, cfg);
      const SpaceEvaluation ng = naive_space(pooled, nm.pi_ts.data(), eps, cfg);
      CHECK(std::fabs(e.main.free_energy - nm.free_energy) < 1e-11);
      CHECK(std::fabs(e.aggregation.free_energy - ng.free_energy) < 1e-11);
      for (int a = 0; a < 4; ++a)
        CHECK(e.aggregation.q[static_cast<std::size_t>(a)] ==
              doctest::Approx(pooled[static_cast<std::size_t>(a)].q).epsilon(1e-14));
      // eq. 29 with the tolerance: Main wins when F_main <= F_agg + 1e-9.
      const Space expect = e.main.free_energy <= e.aggregation.free_energy + 1e-9 ? Space::main : Space::aggregation;
      CHECK(e.best == expect);
      agg += e.best == Space::aggregation && eps == 0.3;
    }
  CHECK(agg > 0);  // both choices occur
  CHECK(agg < 3 * m->num_states());
}

TEST_CASE("free energy: model changes, hand-made - the first state counts nothing, a change counts at s'") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4);
  const auto& mc = src.model_changes();
  auto all_zero = [&] { return std::all_of(mc.begin(), mc.end(), [](double v) { return v == 0.0; }); };

  // Episode 1 starts at 0 and (artificially) makes 40 updates of (3, right) with Q = 12, each
  // stepping into the goal 6. phi(6) = {5, 6} holds no statistics, so m*(6) = Main = m*(0):
  // nothing is counted.
  src.begin_episode(0, fl.view());
  for (int k = 0; k < 40; ++k) {
    fl.set(3, 3, 12.0);
    src.observe({3, 3, -1.0, 6, true, false}, fl.view());
  }
  src.end_episode();
  CHECK(all_zero());
  CHECK(src.stats(3, 3).n == 40);
  // Now (hand reasoning): state 3's main and aggregation statistics are identical (it is the only
  // state with updates in phi(3)), so they tie and Main wins; states 2 and 4 have no statistics of
  // their own (pi_TS uniform, F = ln 4) but their aggregation space sees the confident (3, right),
  // so F_Agg < F_Main there; states 0, 1, 5, 6 see nothing.
  const Space expect[7] = {Space::main,        Space::main, Space::aggregation, Space::main,
                           Space::aggregation, Space::main, Space::main};
  for (StateId s = 0; s < 7; ++s) {
    CAPTURE(s);
    CHECK(src.evaluate(s, fl.epsilon).best == expect[s]);
  }
  const StateEvaluation e3 = src.evaluate(3, fl.epsilon);
  CHECK(e3.main.free_energy == e3.aggregation.free_energy);

  // Episode 2 starts at 2 (m* = Agg) after episode 1 ended at 6 (m* = Main): the first state of an
  // episode is evaluated, not counted.
  src.begin_episode(2, fl.view());
  CHECK(all_zero());
  CHECK(src.last_choice(2) == Space::aggregation);
  // 2 -> 1 (left, Q(2,left) = 0 afterwards): m*(1) = Main != Agg: MC(1) = 1.
  fl.set(2, 2, 0.0);
  src.observe({2, 2, -1.0, 1, false, false}, fl.view());
  CHECK(mc[1] == 1.0);
  CHECK(src.last_choice(1) == Space::main);
  // 1 -> 2 (right): m*(2) is still Agg != Main: MC(2) = 1.
  fl.set(1, 3, 0.0);
  src.observe({1, 3, -1.0, 2, false, false}, fl.view());
  CHECK(mc[2] == 1.0);
  // 2 -> 2, a bump with Q(2, up) = 0: statistics of a zero value with n = 1 give the same interval
  // as no update, so nothing changes and nothing is counted.
  fl.set(2, 0, 0.0);
  src.observe({2, 0, -10.0, 2, false, false}, fl.view());
  CHECK(mc[2] == 1.0);
  CHECK(std::accumulate(mc.begin(), mc.end(), 0.0) == 2.0);
}

TEST_CASE("free energy: model changes, hand-made - a wall bump is evaluated and counted") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4);
  src.begin_episode(0, fl.view());
  for (int k = 0; k < 40; ++k) {
    fl.set(3, 3, 12.0);
    src.observe({3, 3, -1.0, 6, true, false}, fl.view());
  }
  src.end_episode();
  src.begin_episode(2, fl.view());
  REQUIRE(src.last_choice(2) == Space::aggregation);
  // Bumps at 2 with Q(2, right) = -12 (40 times). Main(2) becomes confident that "right" is bad,
  // while Agg(2) pools (2, right) at -12 with (3, right) at +12 into a wide interval: by the end
  // (hand estimate F_Main ~ 1.10 < F_Agg ~ 1.31) Main wins. Each flip of m*(2) is a model change
  // at the bumped state.
  int flips = 0;
  Space previous = Space::aggregation;
  for (int k = 0; k < 40; ++k) {
    fl.set(2, 3, -12.0);
    const double before = src.model_changes()[2];
    src.observe({2, 3, -10.0, 2, false, false}, fl.view());
    const Space now = src.evaluate(2, fl.epsilon).best;
    CHECK(src.last_choice(2) == now);
    CHECK(src.model_changes()[2] - before == (now != previous ? 1.0 : 0.0));
    flips += now != previous;
    previous = now;
  }
  CHECK(previous == Space::main);
  CHECK(flips % 2 == 1);
  CHECK(src.model_changes()[2] == flips);
}

TEST_CASE("free energy: model changes, hand-made - the step into the goal is counted") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4);
  // Five one-step episodes 5 -> 6 (the goal) with Q(5, right) = 10 after each update.
  // m*(5) = Main (only state 5 has statistics in phi(5): the spaces tie); m*(6) = Agg (phi(6)
  // = {5, 6} sees the confident (5, right), its own table is empty): each goal step is a change.
  for (int e = 0; e < 5; ++e) {
    CAPTURE(e);
    src.begin_episode(5, fl.view());
    CHECK(src.last_choice(5) == Space::main);
    fl.set(5, 3, 10.0);
    src.observe({5, 3, 10.0, 6, true, false}, fl.view());
    CHECK(src.last_choice(6) == Space::aggregation);
    src.end_episode();
    CHECK(src.model_changes()[6] == e + 1);
  }
  for (StateId s = 0; s < 6; ++s) CHECK(src.model_changes()[s] == 0.0);
}

TEST_CASE("free energy: model-change counting matches eq. 14 step by step on real runs") {
  // Replicates the rule around the source: remember m* of the current state (evaluated at the
  // episode start, then at each s'), evaluate m*(s') after the update, and expect MC(s') += 1
  // exactly when they differ; nothing else may change.
  const std::uint64_t seed = 4;
  CAPTURE(seed);
  for (const char* preset : {"default", "paper-literal"}) {
    CAPTURE(preset);
    const auto m = room("two-rooms");
    const GridWorld env(m);
    SarsaConfig sc;
    sc.schedule = Schedule::preset(preset);
    Sarsa learner(env.num_states(), 4, sc);
    struct Checker {
      FreeEnergySource src;
      Space current = Space::main;
      int counted_bumps = 0, counted_goals = 0, counted = 0, steps = 0;
      void on_episode_begin(StateId s, const Sarsa& l) {
        const std::vector<double> before = src.model_changes();
        src.begin_episode(s, l.view());
        CHECK(src.model_changes() == before);  // the first state counts nothing
        current = src.evaluate(s, l.epsilon()).best;
        CHECK(src.last_choice(s) == current);
      }
      void on_step(const Transition& t, const Sarsa& l) {
        std::vector<double> expect = src.model_changes();
        src.observe(t, l.view());
        const Space next = src.evaluate(t.next_state, l.epsilon()).best;
        if (next != current) {
          expect[static_cast<std::size_t>(t.next_state)] += 1.0;
          ++counted;
          counted_bumps += t.next_state == t.state;
          counted_goals += t.terminated;
        }
        REQUIRE(src.model_changes() == expect);
        current = next;
        ++steps;
      }
      void on_episode_end(const EpisodeSummary&, const Sarsa&) { src.end_episode(); }
    } checker{FreeEnergySource(context_for(m, 4, seed))};
    Rng rng(seed);
    for (int e = 0; e < 30; ++e) run_episode(env, learner, rng, 100, checker);
    CAPTURE(checker.counted);
    CAPTURE(checker.counted_bumps);
    CAPTURE(checker.counted_goals);
    CHECK(checker.counted > 0);
    CHECK(checker.counted_bumps > 0);  // wall bumps are evaluated and counted
    CHECK(checker.steps > 1000);
  }
}

TEST_CASE("free energy: model changes at the goal occur in real runs") {
  // Over 40 seeds of 30 episodes, the goal step produces counted changes (not excluded).
  const auto m = room("two-rooms");
  const GridWorld env(m);
  double goal_mc = 0.0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    CAPTURE(seed);
    Sarsa learner(env.num_states(), 4);
    FreeEnergySource src(context_for(m, 4, seed));
    Rng rng(seed);
    for (int e = 0; e < 30; ++e) run_episode(env, learner, rng, 100, src);
    goal_mc += src.model_changes()[static_cast<std::size_t>(m->goal())];
  }
  CHECK(goal_mc > 0);
}

TEST_CASE("free energy: FreeEnergyConfig::from_params reads the keys and rejects bad values and unknown keys") {
  const FreeEnergyConfig def = FreeEnergyConfig::from_params({});
  CHECK(def.alpha == 4.0);
  CHECK(def.beta == 7.0);
  CHECK(def.nu == 0.05);
  CHECK(def.aggregation_radius == 2.0);
  CHECK(def.tie_tolerance == 1e-9);
  CHECK(def.postprocess.nms_radius == 1);
  CHECK(def.postprocess.nms == NmsMode::local_maximum);
  CHECK(def.postprocess.use_otsu);

  const FreeEnergyConfig c = FreeEnergyConfig::from_params({{"alpha", "2.5"},
                                                            {"beta", "3"},
                                                            {"nu", "0.1"},
                                                            {"L", "3"},
                                                            {"nms-radius", "2"},
                                                            {"nms", "greedy"},
                                                            {"otsu", "false"}});
  CHECK(c.alpha == 2.5);
  CHECK(c.beta == 3.0);
  CHECK(c.nu == 0.1);
  CHECK(c.aggregation_radius == 3.0);
  CHECK(c.postprocess.nms_radius == 2);
  CHECK(c.postprocess.nms == NmsMode::greedy);
  CHECK_FALSE(c.postprocess.use_otsu);

  struct Bad {
    const char* key;
    const char* value;
  };
  const Bad bad[] = {{"alpha", "0"},        {"alpha", "-1"}, {"alpha", "abc"},  {"alpha", "nan"},
                     {"alpha", "inf"},      {"beta", "0"},   {"nu", "0"},       {"nu", "3"},
                     {"nu", "-0.1"},        {"L", "0"},      {"L", "-2"},       {"nms-radius", "-1"},
                     {"nms-radius", "1.5"}, {"nms", "fast"}, {"otsu", "maybe"}, {"tie-tolerance", "-1"},
                     {"alpha", ""}};
  for (const Bad& b : bad) {
    CAPTURE(b.key);
    CAPTURE(b.value);
    const std::string p = parameter_of_error({{b.key, b.value}});
    CHECK(p.find(b.key) != std::string::npos);
  }
  // Unknown keys are rejected by name (a misspelt parameter must not be ignored).
  const std::string p = parameter_of_error({{"alpah", "4"}});
  CHECK(p.find("alpah") != std::string::npos);
  CHECK(parameter_of_error({{"gamma", "0.9"}, {"alpha", "4"}}).find("gamma") != std::string::npos);
  // validate() on a hand-built config.
  FreeEnergyConfig v;
  v.alpha = 0;
  CHECK_THROWS_AS(v.validate(), ConfigError);
  v = {};
  v.nu = 3.0;
  CHECK_THROWS_AS(v.validate(), ConfigError);
  v = {};
  v.postprocess.nms_radius = -1;
  CHECK_THROWS_AS(v.validate(), ConfigError);
  CHECK_THROWS_AS(FreeEnergySource(context_for(room("two-rooms")), v), ConfigError);
}

TEST_CASE("free energy: sample_action draws one uniform and follows pi*(.|s, m*)") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4, 0.3);
  src.begin_episode(0, fl.view());
  for (int k = 0; k < 40; ++k) {
    fl.set(3, 3, 12.0);
    src.observe({3, 3, -1.0, 6, true, false}, fl.view());
  }
  for (StateId s : {2, 3, 0}) {
    CAPTURE(s);
    const StateEvaluation e = src.evaluate(s, fl.epsilon);
    const SpaceEvaluation& space = e.best == Space::main ? e.main : e.aggregation;
    const std::uint64_t seed = 100 + static_cast<std::uint64_t>(s);
    CAPTURE(seed);
    Rng rng(seed), copy(seed);
    const int n = 100000;
    int counts[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
      const ActionId a = src.sample_action(s, fl.view(), rng);
      // Inverse CDF of one uniform, in action order.
      const double u = copy.uniform();
      double cum = 0;
      ActionId want = 3;
      for (ActionId b = 0; b < 4; ++b) {
        cum += space.pi_star[static_cast<std::size_t>(b)];
        if (u < cum) {
          want = b;
          break;
        }
      }
      REQUIRE(a == want);
      ++counts[a];
    }
    for (int a = 0; a < 4; ++a) {
      const double p = space.pi_star[static_cast<std::size_t>(a)];
      CHECK(std::fabs(static_cast<double>(counts[a]) / n - p) <= 5 * std::sqrt(p * (1 - p) / n) + 1e-9);
    }
    CHECK(subgoal::test::same_stream(rng, copy));
  }
  Rng rng(1);
  CHECK_THROWS_AS((void)src.sample_action(-1, fl.view(), rng), std::out_of_range);
  CHECK_THROWS_AS((void)src.sample_action(7, fl.view(), rng), std::out_of_range);
}

TEST_CASE("free energy: the pi* acting mode in run_detection, and its requirement") {
  const std::uint64_t seed = 9;
  CAPTURE(seed);
  const auto m = room("two-rooms");
  const GridWorld env(m);
  Sarsa learner(env.num_states(), 4);
  DetectionRunConfig cfg;
  cfg.episodes = 3;
  cfg.acting = ActingMode::free_energy;
  Rng rng(seed);
  // Without a free-energy source the mode is a configuration error.
  try {
    (void)run_detection(env, learner, {}, cfg, rng);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "acting");
  }
  FreeEnergySource src(context_for(m, 4, seed));
  SubgoalSource* sources[] = {&src};
  const auto history = run_detection(env, learner, sources, cfg, rng);
  CHECK(history.size() == 3);
  CHECK(learner.updates() > 0);
  // Afterwards the learner acts epsilon-greedily again (its override is removed): an all-zero
  // fresh state row with epsilon 0.3 draws like epsilon_greedy.
  for (int i = 0; i < 20; ++i) {
    Rng a(static_cast<std::uint64_t>(i)), b(static_cast<std::uint64_t>(i));
    const ActionId got = learner.act(50, a);
    const ActionId want = epsilon_greedy(learner.view().row(50), learner.epsilon(), b);
    CHECK(got == want);
  }
}

namespace {

// The source's evaluation of s, recomputed from its public statistics with the naive formulas.
void check_against_naive(const FreeEnergySource& src, StateId s, double eps) {
  CAPTURE(s);
  CAPTURE(eps);
  const int na = 4;
  std::vector<ActionStats> own(na);
  for (ActionId a = 0; a < na; ++a) own[static_cast<std::size_t>(a)] = src.stats(s, a);
  std::vector<const ActionStats*> rows;
  for (StateId t : src.neighbourhood(s)) rows.push_back(&src.stats(t, 0));
  std::vector<ActionStats> pooled(na);
  aggregate_stats(rows, na, pooled);
  const SpaceEvaluation nm = naive_space(own, nullptr, eps, src.config());
  const SpaceEvaluation ng = naive_space(pooled, nm.pi_ts.data(), eps, src.config());
  const StateEvaluation e = src.evaluate(s, eps);
  CHECK(std::fabs(e.main.free_energy - nm.free_energy) < 1e-11);
  CHECK(std::fabs(e.aggregation.free_energy - ng.free_energy) < 1e-11);
  for (int a = 0; a < na; ++a) {
    CHECK(e.main.n[static_cast<std::size_t>(a)] == own[static_cast<std::size_t>(a)].n);
    CHECK(e.main.pi_b[static_cast<std::size_t>(a)] ==
          doctest::Approx(nm.pi_b[static_cast<std::size_t>(a)]).epsilon(1e-14));
  }
}

}  // namespace

TEST_CASE("free energy: evaluate_free_energy from a given pi_TS (as a Monte-Carlo-dropout source would)") {
  FreeEnergyConfig cfg;
  SpaceEvaluation main;
  main.num_actions = 3;
  main.q = {1.0, 0.0, 1.0};
  main.pi_ts = {0.5, 0.2, 0.3};
  for (int a = 0; a < 3; ++a)
    main.log_pi_ts[static_cast<std::size_t>(a)] = std::log(main.pi_ts[static_cast<std::size_t>(a)]);
  evaluate_free_energy(nullptr, 0.3, cfg, main);
  // pi_B: two greedy actions share 0.7: (0.45, 0.1, 0.45). pi* ~ pi_B pi_TS^4:
  //   (0.45 * 0.0625, 0.1 * 0.0016, 0.45 * 0.0081) = (0.028125, 0.00016, 0.003645), z = 0.03193.
  CHECK(main.pi_b[0] == doctest::Approx(0.45).epsilon(1e-15));
  CHECK(main.pi_b[1] == doctest::Approx(0.1).epsilon(1e-15));
  const double z = 0.028125 + 0.00016 + 0.003645;
  CHECK(main.pi_star[0] == doctest::Approx(0.028125 / z).epsilon(1e-13));
  CHECK(main.pi_star[1] == doctest::Approx(0.00016 / z).epsilon(1e-13));
  CHECK(main.pi_star[2] == doctest::Approx(0.003645 / z).epsilon(1e-13));
  double f = 0;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    const double p = main.pi_star[k];
    f += p * (0.25 * std::log(p / main.pi_b[k]) + (1.0 / 7) * std::log(p / main.pi_ts[k]) - std::log(main.pi_ts[k]));
  }
  CHECK(main.free_energy == doctest::Approx(f).epsilon(1e-13));
  // An aggregation space against that main space.
  SpaceEvaluation agg;
  agg.num_actions = 3;
  agg.q = {0.0, 2.0, 0.0};
  agg.pi_ts = {0.1, 0.8, 0.1};
  for (int a = 0; a < 3; ++a)
    agg.log_pi_ts[static_cast<std::size_t>(a)] = std::log(agg.pi_ts[static_cast<std::size_t>(a)]);
  evaluate_free_energy(&main, 0.3, cfg, agg);
  std::vector<double> w(3);
  double zz = 0;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    const double u = std::log(agg.pi_ts[k]), um = std::log(main.pi_ts[k]);
    w[k] = agg.pi_b[k] * std::exp(4.0 * (u - (u - um) / 7.0));
    zz += w[k];
  }
  double fa = 0;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    const double p = w[k] / zz;
    CHECK(agg.pi_star[k] == doctest::Approx(p).epsilon(1e-13));
    fa += p * (0.25 * std::log(p / agg.pi_b[k]) + (1.0 / 7) * std::log(p / main.pi_ts[k]) - std::log(agg.pi_ts[k]));
  }
  CHECK(agg.free_energy == doctest::Approx(fa).epsilon(1e-13));
  // epsilon = 0: non-greedy actions have pi_B = 0, hence pi* = 0 and contribute nothing (0 log 0).
  SpaceEvaluation g = agg;
  evaluate_free_energy(&main, 0.0, cfg, g);
  CHECK(g.pi_star[0] == 0.0);
  CHECK(g.pi_star[1] == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(std::isfinite(g.free_energy));
  // F = 1 * [0.25 ln(1/1) + (1/7) ln(1/0.2) - ln 0.8]
  CHECK(g.free_energy == doctest::Approx(std::log(5.0) / 7 - std::log(0.8)).epsilon(1e-13));
}

TEST_CASE("free energy: evaluations stay fresh as statistics and epsilon change (no stale cache)") {
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m));
  FakeLearner fl(m->num_states(), 4);
  src.begin_episode(0, fl.view());
  const std::uint64_t seed = 71;
  CAPTURE(seed);
  Rng rng(seed);
  for (int step = 0; step < 300; ++step) {
    CAPTURE(step);
    const StateId s = rng.below(6), next = rng.below(7);
    const ActionId a = rng.below4();
    fl.set(s, a, static_cast<double>(rng.below(25)) - 12.0);
    fl.epsilon = rng.below(3) == 0 ? 0.3 * rng.uniform() : 0.3;
    src.observe({s, a, -1.0, next, next == 6, false}, fl.view());
    // The state just updated, its neighbours and a random state, at the current and another epsilon.
    for (StateId t : {s, std::max(0, s - 1), std::min(6, s + 1), rng.below(7)}) {
      check_against_naive(src, t, fl.epsilon);
      check_against_naive(src, t, 0.5);
    }
  }
  // reset() forgets everything, the cache included.
  src.reset();
  const FreeEnergySource fresh(context_for(m));
  for (StateId t = 0; t < 7; ++t) {
    const StateEvaluation a = src.evaluate(t, 0.3), b = fresh.evaluate(t, 0.3);
    CHECK(a.main.free_energy == b.main.free_energy);
    CHECK(a.aggregation.free_energy == b.aggregation.free_energy);
    CHECK(a.best == b.best);
    CHECK(src.stats(t, 0).n == 0);
  }
}

TEST_CASE("free energy: a large accepted alpha keeps F finite") {
  // BUG: evaluate_free_energy (lib/src/free_energy.cpp, the loop `out.pi_star[a] = out.pi_b[a] *
  // std::exp(config.alpha * hat)` and `log_z = std::log(z)`) normalises pi* without shifting the
  // exponent. from_params accepts alpha up to 1e9 (validate: any positive alpha), but already at
  // alpha = 1000 on a fresh table (pi_TS = 1/4, so exp(1000 ln 0.25) underflows to 0 for every
  // action) z = 0, pi* = 0/0 = NaN and F = NaN; m* then compares NaN (Main never wins). Expected:
  // pi* = pi_B (uniform) and F = ln 4, as for any alpha; a log-sum-exp shift by max_a alpha U^
  // would fix it.
  const FreeEnergyConfig cfg = FreeEnergyConfig::from_params({{"alpha", "1000"}});
  const FreeEnergySource src(context_for(room("two-rooms")), cfg);
  const StateEvaluation e = src.evaluate(0, 0.3);
  CHECK(std::isfinite(e.main.free_energy));
  CHECK(e.main.free_energy == doctest::Approx(std::log(4.0)).epsilon(1e-12));
  CHECK(e.main.pi_star[0] == doctest::Approx(0.25).epsilon(1e-12));
  CHECK(e.best == Space::main);
}

TEST_CASE("free energy: exact ties go to Main even with tie tolerance 0") {
  FreeEnergyConfig cfg;
  cfg.tie_tolerance = 0.0;
  const auto m = map_from(corridor_text);
  FreeEnergySource src(context_for(m), cfg);
  FakeLearner fl(m->num_states(), 4);
  // Fresh tables: both spaces are bit-identical (F = ln 4), so F_Main <= F_Agg holds exactly.
  for (StateId s = 0; s < 7; ++s) CHECK(src.evaluate(s, 0.3).best == Space::main);
  src.begin_episode(3, fl.view());
  CHECK(src.last_choice(3) == Space::main);
  // State 3 after 40 updates of (3, right) in the corridor: its main and aggregation statistics
  // coincide (no other state in phi(3) has updates), an exact tie again.
  for (int k = 0; k < 40; ++k) {
    fl.set(3, 3, 12.0);
    src.observe({3, 3, -1.0, 3, false, false}, fl.view());
    CHECK(src.last_choice(3) == Space::main);
  }
  const StateEvaluation e = src.evaluate(3, 0.3);
  CHECK(e.main.free_energy == e.aggregation.free_energy);
  CHECK(e.best == Space::main);
  CHECK(src.model_changes()[3] == 0.0);
  // The neighbours see the confident action: Agg there, whatever the tolerance.
  CHECK(src.evaluate(2, 0.3).best == Space::aggregation);
}

TEST_CASE("free energy: the main-space Q of never-updated actions is the learner's initial Q") {
  // The source mirrors the learner's table at its first episode (SarsaConfig::initial_q may be
  // non-zero; the paper's is 0), then follows every update through observe().
  const auto m = map_from(corridor_text);
  SarsaConfig sc;
  sc.initial_q = 5.0;
  Sarsa learner(m->num_states(), 4, sc);
  FreeEnergySource src(context_for(m));
  learner.begin_episode(0);
  src.begin_episode(0, learner.view());
  const Transition t{0, 3, -1.0, 1, false, false};
  learner.learn(t, 0);
  src.observe(t, learner.view());
  const StateEvaluation e = src.evaluate(0, learner.epsilon());
  for (int a = 0; a < 4; ++a) {
    CAPTURE(a);
    CHECK(e.main.q[static_cast<std::size_t>(a)] == learner.q(0, a));
  }
}

TEST_CASE("free energy: a large neighbourhood (L = 6, up to 113 cells) is evaluated correctly") {
  const std::uint64_t seed = 44;
  CAPTURE(seed);
  const auto m = room("four-rooms");
  const GridWorld env(m);
  FreeEnergyConfig cfg;
  cfg.aggregation_radius = 6.0;
  FreeEnergySource src(context_for(m, 4, seed), cfg);
  std::size_t largest = 0;
  for (StateId s = 0; s < m->num_states(); ++s) largest = std::max(largest, src.neighbourhood(s).size());
  CHECK(largest > 64);
  Sarsa learner(env.num_states(), 4);
  Rng rng(seed);
  for (int e = 0; e < 3; ++e) run_episode(env, learner, rng, 500, src);
  for (StateId s = 0; s < m->num_states(); ++s) check_against_naive(src, s, 0.3);
}

TEST_CASE("free energy: mirroring the learner's initial Q refreshes evaluations made before it") {
  // Regression: the mirror of the learner's initial Q at the first episode once left the main
  // space cached from an earlier evaluate() (made with Q = 0) in place. After begin_episode with
  // initial_q = 5, main.q[a] must be 5 for every action, as for a source never evaluated before.
  const auto m = map_from(corridor_text);
  SarsaConfig sc;
  sc.initial_q = 5.0;
  Sarsa learner(m->num_states(), 4, sc);
  FreeEnergySource src(context_for(m));
  learner.begin_episode(0);
  (void)src.evaluate(2, learner.epsilon());  // fills the cache for state 2 at this epsilon
  src.begin_episode(0, learner.view());      // mirrors Q = 5 everywhere
  const StateEvaluation e = src.evaluate(2, learner.epsilon());
  for (int a = 0; a < 4; ++a) {
    CAPTURE(a);
    CHECK(e.main.q[static_cast<std::size_t>(a)] == 5.0);
    CHECK(e.aggregation.q[static_cast<std::size_t>(a)] == 5.0);
  }
}

TEST_CASE("free energy: an L whose aggregation space would explode is refused before it is built") {
  // A 300 x 300 open room: 90,000 states. L = 60 gives each state up to 11,277 neighbours (the
  // lattice points of the open disc, counted independently in Python), 1.01e9 in all, beyond the
  // 2^28 limit; L = 2 gives 9.
  std::string text;
  for (int r = 0; r < 302; ++r) {
    std::string row(302, r == 0 || r == 301 ? '#' : '.');
    row.front() = row.back() = '#';
    if (r == 1) row[1] = 'S';
    if (r == 300) row[300] = 'G';
    text += row + "\n";
  }
  const auto open = test::map_from(text, "open-300");
  FreeEnergyConfig wide;
  wide.aggregation_radius = 60;
  try {
    FreeEnergySource source(SourceContext{open, 4, 1}, wide);
    FAIL("no exception");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "L");
    CHECK(std::string(e.what()) ==
          "L: 60 gives each of the map's 90000 states up to 11277 aggregation neighbours (1.01e+09 in all), more "
          "than the 2.68e+08 the aggregation space may hold; choose a smaller L");
  }
  FreeEnergyConfig narrow;
  FreeEnergySource source(SourceContext{open, 4, 1}, narrow);
  CHECK(source.neighbourhood(open->state_at({150, 150}).value()).size() == 9);
}

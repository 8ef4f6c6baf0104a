// The opt-in fast kernel (free_energy_fast.hpp, kernel=fast): its vector ln/exp against the C
// library, its evaluations against the exact kernel's on random statistics and on every
// evaluation of fixed-seed runs (the stated bound of docs/performance.md), its selection and
// fallback. Where the fast kernel cannot run, the cases that need it are reported as skipped by
// CTest (test::fast_kernel_or_skip); the fallback is tested everywhere.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/grid_world.hpp"

using namespace subgoal;
using subgoal::test::room;

namespace {

/// The bound stated in docs/performance.md: per evaluation, |F_fast - F_exact| <= 1e-9 (1 + |F|).
constexpr double free_energy_bound = 1e-9;
bool within_bound(double fast, double exact) {
  return std::fabs(fast - exact) <= free_energy_bound * (1.0 + std::fabs(exact));
}

/// Distance in units in the last place of `exact`.
double ulps(double value, double exact) {
  if (value == exact) return 0.0;
  const double ulp = std::nextafter(std::fabs(exact), std::numeric_limits<double>::infinity()) - std::fabs(exact);
  return std::fabs(value - exact) / ulp;
}

std::vector<ActionStats> random_stats(Rng& rng) { return test::random_action_stats(rng, 4); }

#define SKIP_WITHOUT_FAST_KERNEL() \
  if (!test::fast_kernel_or_skip()) return

}  // namespace

TEST_CASE("fast kernel: vector ln and exp within 2 ulp of the C library, special values exact") {
  SKIP_WITHOUT_FAST_KERNEL();
  Rng rng(17);
  double worst_log = 0.0, worst_exp = 0.0;
  double in[4], out[4];
  for (int trial = 0; trial < 200000; ++trial) {
    for (double& x : in) {
      switch (rng.below(4)) {
        case 0:
          x = std::ldexp(1.0 + rng.uniform(), static_cast<int>(rng.below(2040)) - 1020);
          break;  // any normal
        case 1:
          x = 1.0 + (rng.uniform() - 0.5) * 1e-3;
          break;  // near 1, where ln is near 0
        case 2:
          x = rng.uniform();
          break;  // probabilities
        default:
          x = std::ldexp(rng.uniform(), -1030);
          break;  // subnormals
      }
    }
    detail::fast_log4(in, out);
    for (int k = 0; k < 4; ++k) worst_log = std::max(worst_log, ulps(out[k], std::log(in[k])));
    for (double& x : in) x = rng.below(2) ? -40.0 * rng.uniform() : -708.0 + 1417.7 * rng.uniform();
    detail::fast_exp4(in, out);
    for (int k = 0; k < 4; ++k) worst_exp = std::max(worst_exp, ulps(out[k], std::exp(in[k])));
  }
  MESSAGE("worst error: ln " << worst_log << " ulp, exp " << worst_exp << " ulp");
  CHECK(worst_log <= 2.0);
  CHECK(worst_exp <= 2.0);

  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double log_in[4] = {0.0, -1.0, inf, nan};
  detail::fast_log4(log_in, out);
  CHECK(out[0] == -inf);
  CHECK(std::isnan(out[1]));
  CHECK(out[2] == inf);
  CHECK(std::isnan(out[3]));
  const double one_in[4] = {1.0, 2.0, 0.5, 8.0};
  detail::fast_log4(one_in, out);
  CHECK(out[0] == 0.0);
  CHECK(ulps(out[1], std::log(2.0)) <= 1.0);
  const double exp_in[4] = {-inf, -800.0, 800.0, nan};
  detail::fast_exp4(exp_in, out);
  CHECK(out[0] == 0.0);
  CHECK(out[1] == 0.0);
  CHECK(out[2] == inf);
  CHECK(std::isnan(out[3]));
  const double zero_in[4] = {0.0, 1.0, -1.0, 709.7};
  detail::fast_exp4(zero_in, out);
  CHECK(out[0] == 1.0);
  CHECK(ulps(out[3], std::exp(709.7)) <= 2.0);
}

TEST_CASE("fast kernel: evaluate_space_fast and aggregation_space_fast against the exact kernel, random statistics") {
  SKIP_WITHOUT_FAST_KERNEL();
  const std::uint64_t seed = 99;
  CAPTURE(seed);
  Rng rng(seed);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    CAPTURE(trial);
    FreeEnergyConfig cfg;
    cfg.alpha = 0.5 + 6 * rng.uniform();
    cfg.beta = 0.5 + 10 * rng.uniform();
    cfg.nu = 0.01 + 0.5 * rng.uniform();
    const double eps = trial % 10 == 0 ? 0.0 : rng.uniform();  // epsilon 0: pi_B = 0 off the greedy actions
    const auto main_stats = random_stats(rng);
    SpaceEvaluation exact_main, fast_main;
    evaluate_space(main_stats, nullptr, eps, cfg, exact_main);
    detail::evaluate_space_fast(main_stats, nullptr, eps, cfg, fast_main);
    // The aggregation space over three neighbour rows, through both paths.
    std::vector<std::vector<ActionStats>> rows{random_stats(rng), random_stats(rng), random_stats(rng)};
    const ActionStats* pointers[3] = {rows[0].data(), rows[1].data(), rows[2].data()};
    ActionStats agg[4];
    aggregate_stats(pointers, 4, agg);
    SpaceEvaluation exact_agg, fast_agg;
    evaluate_space(agg, &exact_main, eps, cfg, exact_agg);
    detail::aggregation_space_fast(pointers, fast_main, eps, cfg, fast_agg);
    for (int a = 0; a < 4; ++a) {
      CAPTURE(a);
      CHECK(fast_main.q[a] == exact_main.q[a]);
      // n S2 - S1^2 cancels (the fast kernel fuses it into one FMA), so sd keeps fewer digits.
      CHECK(fast_main.mu[a] == doctest::Approx(exact_main.mu[a]).epsilon(1e-10));
      CHECK(fast_agg.q[a] == doctest::Approx(exact_agg.q[a]).epsilon(1e-14));
      CHECK(fast_agg.n[a] == exact_agg.n[a]);
      CHECK(fast_main.pi_ts[a] == doctest::Approx(exact_main.pi_ts[a]).epsilon(1e-12));
      CHECK(fast_agg.pi_ts[a] == doctest::Approx(exact_agg.pi_ts[a]).epsilon(1e-12));
      CHECK(fast_main.pi_b[a] == exact_main.pi_b[a]);
      CHECK(std::fabs(fast_main.pi_star[a] - exact_main.pi_star[a]) <= 1e-12);
      CHECK(std::fabs(fast_agg.pi_star[a] - exact_agg.pi_star[a]) <= 1e-12);
    }
    CHECK(within_bound(fast_main.free_energy, exact_main.free_energy));
    CHECK(within_bound(fast_agg.free_energy, exact_agg.free_energy));
    // The fused path (a stale main space evaluated together with the aggregation space).
    SpaceEvaluation fused_main, fused_agg;
    fused_main.num_actions = 4;
    fused_main.q = exact_main.q;
    fused_main.n = exact_main.n;
    fused_main.mu = exact_main.mu;
    detail::both_spaces_fast(pointers, eps, cfg, fused_main, fused_agg);
    CHECK(within_bound(fused_main.free_energy, exact_main.free_energy));
    CHECK(within_bound(fused_agg.free_energy, exact_agg.free_energy));
    for (int a = 0; a < 4; ++a) {
      CAPTURE(a);
      CHECK(std::fabs(fused_main.pi_star[a] - exact_main.pi_star[a]) <= 1e-12);
      CHECK(std::fabs(fused_agg.pi_star[a] - exact_agg.pi_star[a]) <= 1e-12);
      CHECK(fused_agg.mu[a] == doctest::Approx(exact_agg.mu[a]).epsilon(1e-10));
    }
    worst = std::max({worst, std::fabs(fast_main.free_energy - exact_main.free_energy),
                      std::fabs(fast_agg.free_energy - exact_agg.free_energy)});
  }
  MESSAGE("largest |F_fast - F_exact| on random statistics: " << worst);
}

TEST_CASE("fast kernel: every evaluation of fixed-seed 50-episode runs within the bound of the exact kernel") {
  SKIP_WITHOUT_FAST_KERNEL();
  const std::uint64_t seed = 3;
  CAPTURE(seed);
  for (const std::string name : {"two-rooms", "four-rooms"}) {
    CAPTURE(name);
    const auto m = room(name.c_str());
    GridWorldConfig world;
    world.slip = 0.1;
    const GridWorld env(m, world);
    Sarsa learner(env.num_states(), 4);
    FreeEnergyConfig fast_config;
    fast_config.kernel = FreeEnergyKernel::fast;
    // Both sources see the same transitions, so their statistics are equal; at every step both
    // spaces at s' are evaluated by each kernel and compared.
    struct Pair {
      FreeEnergySource exact, fast;
      long long evaluations = 0, same_choice = 0;
      double worst = 0.0;
      void compare(StateId s, double epsilon) {
        const StateEvaluation e = exact.evaluate(s, epsilon), f = fast.evaluate(s, epsilon);
        for (int a = 0; a < 4; ++a) REQUIRE(e.main.n[a] == f.main.n[a]);
        CHECK(within_bound(f.main.free_energy, e.main.free_energy));
        CHECK(within_bound(f.aggregation.free_energy, e.aggregation.free_energy));
        worst = std::max({worst, std::fabs(f.main.free_energy - e.main.free_energy),
                          std::fabs(f.aggregation.free_energy - e.aggregation.free_energy)});
        ++evaluations;
        same_choice += e.best == f.best;
      }
      void on_episode_begin(StateId s, const Sarsa& l) {
        exact.begin_episode(s, l.view());
        fast.begin_episode(s, l.view());
        compare(s, l.epsilon());
      }
      void on_step(const Transition& t, const Sarsa& l) {
        exact.observe(t, l.view());
        fast.observe(t, l.view());
        compare(t.next_state, l.epsilon());
      }
      void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
    } pair{FreeEnergySource(SourceContext{m, 4, seed}), FreeEnergySource(SourceContext{m, 4, seed}, fast_config)};
    REQUIRE(pair.exact.kernel() == FreeEnergyKernel::exact);
    REQUIRE(pair.fast.kernel() == FreeEnergyKernel::fast);
    Rng rng(seed);
    for (int e = 0; e < 50; ++e) run_episode(env, learner, rng, m->episode_cap(), pair);
    MESSAGE(name << ": " << pair.evaluations << " evaluations, largest |F_fast - F_exact| " << pair.worst
                 << ", same m* in " << pair.same_choice << ", model changes exact "
                 << std::accumulate(pair.exact.model_changes().begin(), pair.exact.model_changes().end(), 0.0)
                 << " fast "
                 << std::accumulate(pair.fast.model_changes().begin(), pair.fast.model_changes().end(), 0.0));
    CHECK(pair.evaluations > 1000);
    // m* differs only where the two spaces are within the rounding of each other (eq. 29's tolerance).
    CHECK(static_cast<double>(pair.same_choice) >= 0.999 * static_cast<double>(pair.evaluations));
  }
}

TEST_CASE("fast kernel: selected by kernel=fast, exact by default, exact where it cannot run") {
  CHECK(FreeEnergyConfig{}.kernel == FreeEnergyKernel::exact);
  CHECK(FreeEnergyConfig::from_params({}).kernel == FreeEnergyKernel::exact);
  CHECK(FreeEnergyConfig::from_params({{"kernel", "exact"}}).kernel == FreeEnergyKernel::exact);
  const FreeEnergyConfig fast = FreeEnergyConfig::from_params({{"kernel", "fast"}});
  CHECK(fast.kernel == FreeEnergyKernel::fast);
  try {
    (void)FreeEnergyConfig::from_params({{"kernel", "avx"}});
    FAIL("kernel=avx was accepted");
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    CAPTURE(message);
    CHECK(e.parameter().find("kernel") != std::string::npos);
    CHECK(message.find("exact") != std::string::npos);
    CHECK(message.find("fast") != std::string::npos);
  }
  const auto m = room("two-rooms");
  CHECK(FreeEnergySource(SourceContext{m, 4, 1}).kernel() == FreeEnergyKernel::exact);
  const FreeEnergyKernel four = FreeEnergySource(SourceContext{m, 4, 1}, fast).kernel();
  CHECK(four == (fast_kernel_available() ? FreeEnergyKernel::fast : FreeEnergyKernel::exact));
  // Eight actions do not fit four lanes: the exact kernel runs, and gives the exact kernel's bits.
  FreeEnergySource eight(SourceContext{m, 8, 1}, fast);
  CHECK(eight.kernel() == FreeEnergyKernel::exact);
  FreeEnergySource reference(SourceContext{m, 8, 1});
  const StateEvaluation a = eight.evaluate(3, 0.1), b = reference.evaluate(3, 0.1);
  CHECK(a.main.free_energy == b.main.free_energy);
  CHECK(a.aggregation.free_energy == b.aggregation.free_energy);
}

TEST_CASE("fast kernel: SUBGOAL_FAST_KERNEL=off switches it off for the sources made while it is set") {
  const auto m = room("two-rooms");
  const FreeEnergyConfig fast = FreeEnergyConfig::from_params({{"kernel", "fast"}});
  ::setenv("SUBGOAL_FAST_KERNEL", "off", 1);
  CHECK(fast_kernel_switched_off());
  CHECK_FALSE(fast_kernel_available());
  const FreeEnergySource off(SourceContext{m, 4, 1}, fast);
  ::setenv("SUBGOAL_FAST_KERNEL", "on", 1);  // any other value leaves it on
  CHECK_FALSE(fast_kernel_switched_off());
  ::unsetenv("SUBGOAL_FAST_KERNEL");
  CHECK_FALSE(fast_kernel_switched_off());
  CHECK(fast_kernel_available() == cpu_has_fast_kernel());
  CHECK(off.kernel() == FreeEnergyKernel::exact);  // chosen at construction, kept
  const StateEvaluation a = off.evaluate(3, 0.1), b = FreeEnergySource(SourceContext{m, 4, 1}).evaluate(3, 0.1);
  CHECK(a.main.free_energy == b.main.free_energy);
  CHECK(a.aggregation.free_energy == b.aggregation.free_energy);
}

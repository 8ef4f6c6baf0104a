// free-energy-margin and free-energy-aliasing: scores recomputed from an independent faithful
// detector fed the same experience (a differential test against the formulas of the header),
// the visit rule, the goal exclusion, the per-visit average, parameters and reset.
#include <doctest/doctest.h>

#include <cmath>

#include "helpers.hpp"
#include "subgoal/baselines/free_energy_contrast.hpp"
#include "subgoal/error.hpp"
#include "subgoal/free_energy.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// The naive statistic of the header at s from a faithful detector's evaluations.
double naive_statistic(const FreeEnergySource& fe, ContrastStatistic statistic, StateId s, double epsilon) {
  const StateEvaluation e = fe.evaluate(s, epsilon);
  if (statistic == ContrastStatistic::margin) return std::max(0.0, e.aggregation.free_energy - e.main.free_energy);
  double total = 0.0;
  for (StateId m : fe.neighbourhood(s))
    for (int a = 0; a < 4; ++a) total += fe.stats(m, a).n;
  double score = 0.0;
  for (StateId m : fe.neighbourhood(s)) {
    double nm = 0.0;
    for (int a = 0; a < 4; ++a) nm += fe.stats(m, a).n;
    if (nm == 0.0) continue;
    const SpaceEvaluation own = fe.evaluate(m, epsilon).main;
    double kl = 0.0;
    for (int a = 0; a < 4; ++a)
      if (own.pi_ts[a] > 0.0) kl += own.pi_ts[a] * std::log(own.pi_ts[a] / e.aggregation.pi_ts[a]);
    score += nm / total * std::max(0.0, kl);
  }
  return score;
}

struct Reference {
  std::vector<double> snapshot, per_visit, entries;
  StateId goal = -1;
};

// Steps a faithful detector through the experience, evaluating the statistic the way each mode
// defines it.
Reference reference(const std::shared_ptr<const GridMap>& map, const test::Experience& experience,
                    ContrastStatistic statistic) {
  FreeEnergySource fe(test::context_for(map));
  const auto n = static_cast<std::size_t>(map->num_states());
  Reference r;
  r.per_visit.assign(n, 0.0);
  r.entries.assign(n, 0.0);
  std::vector<double> table(n * 4, 0.0);
  double epsilon = 0.0;
  for (const auto& episode : experience) {
    QTableView view{table.data(), map->num_states(), 4, episode.epsilon};
    fe.begin_episode(episode.start, view);
    for (const auto& step : episode.steps) {
      const Transition& t = step.transition;
      table[static_cast<std::size_t>(t.state * 4 + t.action)] = step.q_after;
      view.epsilon = epsilon = step.epsilon;
      fe.observe(t, view);
      r.entries[static_cast<std::size_t>(t.next_state)] += 1.0;
      if (t.terminated) r.goal = t.next_state;
      r.per_visit[static_cast<std::size_t>(t.next_state)] += naive_statistic(fe, statistic, t.next_state, epsilon);
    }
    fe.end_episode();
  }
  for (StateId s = 0; s < map->num_states(); ++s) r.snapshot.push_back(naive_statistic(fe, statistic, s, epsilon));
  return r;
}

}  // namespace

TEST_CASE("free-energy contrast: scores are the stated statistics of the faithful detector's evaluations") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 12, 21, 0.33, 500);
  for (ContrastStatistic statistic : {ContrastStatistic::margin, ContrastStatistic::aliasing}) {
    const Reference r = reference(map, experience, statistic);
    REQUIRE(r.goal == map->goal());  // the goal was reached, so exclude-goal has something to do
    for (bool per_visit : {false, true}) {
      for (bool exclude_goal : {false, true}) {
        FreeEnergyContrastConfig config;
        config.statistic = statistic;
        config.min_visits = 3;
        config.per_visit = per_visit;
        config.exclude_goal = exclude_goal;
        FreeEnergyContrastSource source(test::context_for(map), config);
        test::replay(source, experience);
        FreeEnergySource goal_probe(test::context_for(map));
        const auto goal_hood = goal_probe.neighbourhood(map->goal());
        int positive = 0;
        for (StateId s = 0; s < map->num_states(); ++s) {
          const auto k = static_cast<std::size_t>(s);
          double expected = 0.0;
          if (r.entries[k] >= 3) expected = per_visit ? r.per_visit[k] / r.entries[k] : r.snapshot[k];
          if (exclude_goal && std::find(goal_hood.begin(), goal_hood.end(), s) != goal_hood.end()) expected = 0.0;
          CAPTURE(s);
          CAPTURE(per_visit);
          CHECK(source.scores()[k] == doctest::Approx(expected).epsilon(1e-12));
          CHECK(source.scores()[k] >= 0.0);
          positive += source.scores()[k] > 0.0;
        }
        CHECK(positive > 0);
      }
    }
  }
}

TEST_CASE("free-energy contrast: log scale, reset and unvisited states") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 5, 3);
  FreeEnergyContrastConfig plain, logged;
  logged.log_scale = true;
  FreeEnergyContrastSource a(test::context_for(map), plain), b(test::context_for(map), logged);
  test::replay(a, experience);
  test::replay(b, experience);
  for (std::size_t s = 0; s < a.scores().size(); ++s)
    CHECK(b.scores()[s] == doctest::Approx(std::log1p(a.scores()[s])));
  a.reset();
  for (double v : a.scores()) CHECK(v == 0.0);
  test::replay(a, experience);  // after reset it recomputes the same scores
  for (std::size_t s = 0; s < a.scores().size(); ++s)
    CHECK(std::log1p(a.scores()[s]) == doctest::Approx(b.scores()[s]));
}

TEST_CASE("free-energy contrast: parameters are split between the variant and the detector") {
  const auto c = FreeEnergyContrastConfig::from_params(
      ContrastStatistic::margin,
      {{"min-visits", "9"}, {"alpha", "3"}, {"exclude-goal", "true"}, {"per-visit", "true"}, {"log", "true"}});
  CHECK(c.min_visits == 9);
  CHECK(c.free_energy.alpha == 3.0);
  CHECK(c.exclude_goal);
  CHECK(c.per_visit);
  CHECK(c.log_scale);
  CHECK_THROWS_AS(FreeEnergyContrastConfig::from_params(ContrastStatistic::aliasing, {{"min-visits", "0"}}),
                  ConfigError);
  CHECK_THROWS_AS(FreeEnergyContrastConfig::from_params(ContrastStatistic::aliasing, {{"minvisits", "3"}}),
                  ConfigError);
  CHECK_THROWS_AS(FreeEnergyContrastConfig::from_params(ContrastStatistic::margin, {{"exclude-goal", "maybe"}}),
                  ConfigError);
}

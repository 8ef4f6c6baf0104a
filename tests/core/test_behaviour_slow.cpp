// Behaviour, measured not assumed (issue 2, docs/specification.md "Schedules"): how often the free-energy
// detector puts a subgoal within one cell of the 2-rooms doorway after episode 50, over seeds
// 1..1000 at slip 0.33, under both schedule presets, beside the chance rate of as many uniformly
// random non-goal free cells. The rates are pinned at what the library measured, with a tolerance
// of 3 standard errors; nothing in the method is tuned to them.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

namespace {

// C(a, k) / C(b, k) for a <= b, as a product (no overflow).
double binomial_ratio(int a, int b, int k) {
  double r = 1.0;
  for (int i = 0; i < k; ++i) r *= static_cast<double>(a - i) / static_cast<double>(b - i);
  return k > a ? 0.0 : r;
}

struct Measured {
  int runs = 0;
  int hits = 0;                                // a subgoal within Chebyshev distance 1 of the doorway
  int door_hits = 0;                           // a subgoal on the doorway cell itself
  double chance = 0.0;                         // expected hit rate of as many random non-goal free cells
  double precision = 0.0;                      // mean over runs of precision at tolerance 1 (0 when nothing detected)
  double precision_sd = 0.0, chance_sd = 0.0;  // per-run standard deviations
  long long detected = 0, correct = 0;         // pooled over runs
  long long non_goal_detected = 0;
  int goal_detected = 0;
  int empty = 0;
};

Measured measure(const std::string& preset, int seeds) {
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms"));
  GridWorldConfig world;
  world.slip = 0.33;
  const GridWorld env(map, world);
  const GroundTruth truth = GroundTruth::from(env);
  REQUIRE(truth.doorways.size() == 1);
  // Free non-goal cells within one cell of the doorway (5,6): rows 4..6 x cols 5..7 minus the walls
  // (4,6) and (6,6) = 7 of the 100 non-goal free cells.
  int near = 0;
  for (StateId s = 0; s < map->num_states(); ++s) near += s != map->goal() && chebyshev(map->cell(s), Cell{5, 6}) <= 1;
  REQUIRE(near == 7);
  const int pool = map->num_states() - 1;
  REQUIRE(pool == 100);

  SarsaConfig sarsa;
  sarsa.schedule = Schedule::preset(preset);
  DetectionRunConfig run;
  run.episodes = 50;
  Measured r;
  double precision2 = 0.0, chance2 = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Sarsa learner(env.num_states(), env.num_actions(), sarsa);
    FreeEnergySource source(SourceContext{map, env.num_actions(), static_cast<std::uint64_t>(seed)});
    SubgoalSource* sources[] = {&source};
    Rng rng(static_cast<std::uint64_t>(seed));
    const auto history = run_detection(env, learner, sources, run, rng);
    const SubgoalList& final_subgoals = history.back().sources[0].subgoals;
    std::vector<Cell> cells;
    int non_goal = 0;
    for (StateId s : final_subgoals) {
      cells.push_back(map->cell(s));
      if (s == map->goal())
        ++r.goal_detected;
      else
        ++non_goal;
    }
    ++r.runs;
    r.hits += hits_any_doorway(cells, truth, 1);
    r.door_hits += hits_any_doorway(cells, truth, 0);
    const DetectionScore score = score_detection(cells, truth, 1);
    r.precision += score.precision;
    precision2 += score.precision * score.precision;
    r.detected += score.detected;
    r.correct += score.correct;
    r.non_goal_detected += non_goal;
    r.empty += cells.empty();
    // Chance: `non_goal` distinct cells drawn uniformly from the 100 non-goal free cells hit one
    // of the 7 near-doorway cells with probability 1 - C(93, k) / C(100, k).
    const double chance = 1.0 - binomial_ratio(pool - near, pool, non_goal);
    r.chance += chance;
    chance2 += chance * chance;
  }
  r.precision /= r.runs;
  r.chance /= r.runs;
  r.precision_sd = std::sqrt(std::max(0.0, precision2 / r.runs - r.precision * r.precision));
  r.chance_sd = std::sqrt(std::max(0.0, chance2 / r.runs - r.chance * r.chance));
  return r;
}

double standard_error(double p, int n) { return std::sqrt(p * (1 - p) / n); }

void report_and_pin(const std::string& preset, const Measured& r, double pinned_hit, double pinned_door,
                    double pinned_chance, double pinned_precision) {
  const double hit = static_cast<double>(r.hits) / r.runs;
  const double door = static_cast<double>(r.door_hits) / r.runs;
  MESSAGE(preset << ": doorway hit (within 1 cell) " << hit << " +- " << standard_error(hit, r.runs)
                 << ", doorway cell itself " << door << ", chance for as many random non-goal cells " << r.chance
                 << ", mean precision (tol 1) " << r.precision << ", pooled precision "
                 << static_cast<double>(r.correct) / static_cast<double>(r.detected) << ", mean subgoals "
                 << static_cast<double>(r.detected) / r.runs << " (goal detected in " << r.goal_detected
                 << " runs, none in " << r.empty << ")");
  CAPTURE(preset);
  CAPTURE(hit);
  CAPTURE(door);
  CAPTURE(r.chance);
  CAPTURE(r.precision);
  // Pinned at the library's own measurement (seeds 1..1000), within 3 standard errors.
  CHECK(std::fabs(hit - pinned_hit) <= 3 * standard_error(pinned_hit, r.runs));
  CHECK(std::fabs(door - pinned_door) <= 3 * standard_error(std::max(pinned_door, 0.01), r.runs));
  // The chance rate and the precision are means of per-run values: 3 standard errors of the mean.
  const double root_n = std::sqrt(static_cast<double>(r.runs));
  CHECK(std::fabs(r.chance - pinned_chance) <= 3 * r.chance_sd / root_n);
  CHECK(std::fabs(r.precision - pinned_precision) <= 3 * r.precision_sd / root_n);
}

}  // namespace

TEST_SUITE("slow") {
  // (No commas in this name: doctest_discover_tests passes the name unescaped to --list-test-suites
  // when it collects labels, and a comma would lose the "slow" label.)
  TEST_CASE("behaviour: doorway hit rate on two-rooms after 50 episodes over 1000 seeds under both presets") {
    const int seeds = 1000;
    const auto t0 = std::chrono::steady_clock::now();
    const Measured literal = measure("paper-literal", seeds);
    const Measured constant = measure("default", seeds);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("2 x " << seeds << " runs x 50 episodes in " << seconds << " s");
    // Measured with the library (seeds 1..1000, Release, one run each), December 2026:
    //   paper-literal: hit 0.380, doorway cell 0.037, chance 0.342, mean precision (tol 1) 0.068
    //   default:       hit 0.745, doorway cell 0.035, chance 0.380, mean precision (tol 1) 0.132
    // (the golden run's independent implementation: 38% vs chance 34%, 74.5% vs chance 38%, doorway
    // cell < 4%, precision about 0.13.)
    report_and_pin("paper-literal", literal, 0.380, 0.037, 0.3419, 0.0684);
    report_and_pin("default", constant, 0.745, 0.035, 0.3804, 0.1315);
    // Under the default preset the detector beats chance by far more than the noise; under
    // paper-literal (epsilon decays to ~1e-7 by episode 50, so the agent stops exploring) it does
    // not clearly beat chance: 0.380 vs 0.342 is about 2.5 standard errors.
    const double default_hit = static_cast<double>(constant.hits) / constant.runs;
    CHECK(default_hit > constant.chance + 10 * standard_error(default_hit, constant.runs));
  }
}

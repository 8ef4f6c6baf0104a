// Behaviour, measured not assumed (issue 2, docs/specification.md "Schedules"): how often the free-energy
// detector puts a subgoal within one cell of the 2-rooms doorway after episode 50 at slip 0.33,
// under both schedule presets, beside the chance rate of as many uniformly random non-goal free
// cells. Seeds 1..1000 are deterministic, so their outcome is pinned exactly (a regression check,
// not a statistical one); the statistical claims are made on fresh seeds 1001..2000 with their own
// standard errors. Nothing in the method is tuned to them.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <string>
#include <utility>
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
  int hits = 0;                          // a subgoal within Chebyshev distance 1 of the doorway
  int door_hits = 0;                     // a subgoal on the doorway cell itself
  double chance = 0.0;                   // expected hit rate of as many random non-goal free cells
  double precision = 0.0;                // mean over runs of precision at tolerance 1 (0 when nothing detected)
  double excess = 0.0, excess_sd = 0.0;  // per run: hit (0 or 1) - its chance rate; mean and sd
  long long detected = 0, correct = 0;   // pooled over runs
  long long non_goal_detected = 0;
  int goal_detected = 0;
  int empty = 0;
};

Measured measure(const std::string& preset, int first_seed, int seeds) {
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
  double excess2 = 0.0;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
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
    r.detected += score.detected;
    r.correct += score.correct;
    r.non_goal_detected += non_goal;
    r.empty += cells.empty();
    // Chance: `non_goal` distinct cells drawn uniformly from the 100 non-goal free cells hit one
    // of the 7 near-doorway cells with probability 1 - C(93, k) / C(100, k).
    const double chance = 1.0 - binomial_ratio(pool - near, pool, non_goal);
    r.chance += chance;
    const double excess = (hits_any_doorway(cells, truth, 1) ? 1.0 : 0.0) - chance;
    r.excess += excess;
    excess2 += excess * excess;
  }
  r.precision /= r.runs;
  r.chance /= r.runs;
  r.excess /= r.runs;
  r.excess_sd = std::sqrt(std::max(0.0, (excess2 - r.runs * r.excess * r.excess) / (r.runs - 1)));
  return r;
}

double hit_rate(const Measured& r) { return static_cast<double>(r.hits) / r.runs; }

void report(const std::string& label, const Measured& r) {
  MESSAGE(std::setprecision(17) << label << ": doorway hit (within 1 cell) " << r.hits << " of " << r.runs
                                << ", doorway cell itself " << r.door_hits
                                << ", chance for as many random non-goal cells " << r.chance
                                << ", mean precision (tol 1) " << r.precision << ", detected " << r.detected
                                << " (correct " << r.correct << ", not the goal " << r.non_goal_detected
                                << "), goal detected in " << r.goal_detected << " runs, none in " << r.empty
                                << "; hit - chance per run " << r.excess << " (sd " << r.excess_sd << ")");
}

/// The exact outcome of the 1000 fixed-seed runs of one preset. The runs are deterministic (same
/// seed, same bits), so the counts are pinned exactly and the two means (sums of per-run doubles in
/// run order) to 1e-12, room for nothing but rounding.
struct Pinned {
  int hits = 0;
  int door_hits = 0;
  long long detected = 0, correct = 0, non_goal_detected = 0;
  int goal_detected = 0;
  int empty = 0;
  double chance = 0.0;
  double precision = 0.0;
};

void check_pinned(const std::string& preset, const Measured& r, const Pinned& p) {
  CAPTURE(preset);
  REQUIRE(r.runs == 1000);
  CHECK(r.hits == p.hits);
  CHECK(r.door_hits == p.door_hits);
  CHECK(r.detected == p.detected);
  CHECK(r.correct == p.correct);
  CHECK(r.non_goal_detected == p.non_goal_detected);
  CHECK(r.goal_detected == p.goal_detected);
  CHECK(r.empty == p.empty);
  CHECK(r.chance == doctest::Approx(p.chance).epsilon(1e-12));
  CHECK(r.precision == doctest::Approx(p.precision).epsilon(1e-12));
}

}  // namespace

TEST_SUITE("slow") {
  // (No commas in this name: doctest_discover_tests passes the name unescaped to --list-test-suites
  // when it collects labels, and a comma would lose the "slow" label.)
  TEST_CASE("behaviour: doorway hit rate on two-rooms after 50 episodes over 1000 seeds under both presets") {
    const int seeds = 1000;
    const auto t0 = std::chrono::steady_clock::now();
    const Measured literal = measure("paper-literal", 1, seeds);
    const Measured constant = measure("default", 1, seeds);
    // Fresh seeds for the statistical claims: none of them is pinned or was looked at before.
    const Measured fresh_literal = measure("paper-literal", 1001, seeds);
    const Measured fresh_constant = measure("default", 1001, seeds);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("4 x " << seeds << " runs x 50 episodes in " << seconds << " s");
    report("paper-literal, seeds 1..1000", literal);
    report("default, seeds 1..1000", constant);
    report("paper-literal, seeds 1001..2000", fresh_literal);
    report("default, seeds 1001..2000", fresh_constant);
    // Measured with the library (seeds 1..1000, Release, one run each), December 2026; the
    // golden run's independent implementation gave 38% vs chance 34% and 74.5% vs chance 38%, the
    // doorway cell under 4%, precision about 0.13. No run detects the goal or nothing.
    //   paper-literal: hit 380, doorway cell 37, chance 0.3419, mean precision (tol 1) 0.0684
    //   default:       hit 745, doorway cell 35, chance 0.3804, mean precision (tol 1) 0.1315
    check_pinned("paper-literal", literal,
                 Pinned{380, 37, 5703, 415, 5703, 0, 0, 0.34191287414944815, 0.068362337662337791});
    check_pinned("default", constant, Pinned{745, 35, 6474, 854, 6474, 0, 0, 0.38039913299783101, 0.13150277777777822});

    // Fresh seeds 1001..2000 (measured: paper-literal hit 0.426, chance 0.339; default hit 0.721,
    // chance 0.372). First, the pinned rates are not an accident of seeds 1..1000: the fresh rate
    // lies within 3 standard errors of the difference of two independent proportions (measured
    // z = 2.1 for paper-literal, 1.2 for default).
    for (const auto& pair : {std::pair{&literal, &fresh_literal}, std::pair{&constant, &fresh_constant}}) {
      // (Not a structured binding: clang 14 cannot capture one in CAPTURE's lambda.)
      const Measured* pinned = pair.first;
      const Measured* fresh = pair.second;
      const double p = (pinned->hits + fresh->hits) / static_cast<double>(pinned->runs + fresh->runs);
      const double se = std::sqrt(p * (1 - p) * (1.0 / pinned->runs + 1.0 / fresh->runs));
      CAPTURE(hit_rate(*pinned));
      CAPTURE(hit_rate(*fresh));
      CHECK(std::fabs(hit_rate(*fresh) - hit_rate(*pinned)) <= 3 * se);
    }
    // Second, under the default preset the detector beats chance by far more than the noise: per
    // run the hit (0 or 1) minus that run's chance rate, whose mean is more than 10 standard errors
    // above 0 (measured 0.349, standard error 0.0138: 25 standard errors). Under paper-literal
    // (epsilon decays to ~1e-7 by episode 50, so the agent stops exploring) the excess is much
    // smaller and depends on the seeds: 0.038 on seeds 1..1000 (2.6 standard errors), 0.087 on
    // seeds 1001..2000 (5.8); not asserted.
    const double excess_se = fresh_constant.excess_sd / std::sqrt(static_cast<double>(fresh_constant.runs));
    MESSAGE("default, fresh seeds: hit - chance "
            << fresh_constant.excess << " +- " << excess_se << " (standard error); paper-literal "
            << fresh_literal.excess << " +- "
            << fresh_literal.excess_sd / std::sqrt(static_cast<double>(fresh_literal.runs)));
    CHECK(fresh_constant.excess > 10 * excess_se);
  }
}

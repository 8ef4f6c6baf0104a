// Relative novelty: hand-computed RN scores, the likelihood-ratio decision rule (hand-computed and
// its shrinking fraction threshold), the former fraction rule, and the training-room estimates
// behind the rule's default constants.
#include <doctest/doctest.h>

#include <cmath>

#include "helpers.hpp"
#include "subgoal/baselines/relative_novelty.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// The training room of the decision rule's constants (not a benchmark room): two 5 x 7 rooms,
// one door at (3, 8).
constexpr std::string_view training_rooms_text =
    "#################\n"
    "#S......#.......#\n"
    "#.......#.......#\n"
    "#.......D.......#\n"
    "#.......#.......#\n"
    "#.......#......G#\n"
    "#################\n";

}  // namespace

TEST_CASE("relative novelty: hand-computed scores of a short trajectory") {
  // Trajectory 0 1 0 1 2 3, episode counts: novelty 1, 1, 1/sqrt2, 1/sqrt2, 1, 1. Lag 2: scores
  // at times 2..4: (nu2 + nu3) / (nu0 + nu1) = 1/sqrt2, (nu3 + nu4) / (nu1 + nu2) = 1,
  // (nu4 + nu5) / (nu2 + nu3) = sqrt2.
  const double r = 1.0 / std::sqrt(2.0);
  const std::vector<double> novelty{1, 1, r, r, 1, 1};
  const auto rn = relative_novelty_scores(novelty, 2);
  REQUIRE(rn.size() == 3);
  CHECK(rn[0] == doctest::Approx(r));
  CHECK(rn[1] == doctest::Approx(1.0));
  CHECK(rn[2] == doctest::Approx(std::sqrt(2.0)));
  CHECK(relative_novelty_scores(novelty, 4).empty());  // needs 2 * lag states

  // The same trajectory through the source, on the corridor (0 1 0 1 2 3).
  const auto map = test::parse_map(test::corridor_text);
  RelativeNoveltyConfig config;
  config.lag = 2;
  config.threshold = 1.2;
  config.min_scores = 1;
  config.rule = RelativeNoveltyRule::fraction;
  RelativeNoveltySource source(test::context_for(map), config);
  test::feed_path(source, {0, 1, 0, 1, 2, 3});
  // State 2 (time 4) scored sqrt2 > 1.2: ratio 1; states 0 (time 2) and 1 (time 3) scored
  // 1/sqrt2 and 1: ratio 0; state 3 has no complete window.
  CHECK(source.scores()[2] == 1.0);
  CHECK(source.scores()[0] == 0.0);
  CHECK(source.scores()[1] == 0.0);
  CHECK(source.score_counts()[0] == 1.0);
  CHECK(source.score_counts()[3] == 0.0);

  // A second identical episode: with per-episode memory the counts restart, so the same scores
  // recur and the ratios stay.
  test::feed_path(source, {0, 1, 0, 1, 2, 3});
  CHECK(source.score_counts()[2] == 2.0);
  CHECK(source.scores()[2] == 1.0);
}

TEST_CASE("relative novelty: run memory makes a repeated trajectory less novel") {
  const auto map = test::parse_map(test::corridor_text);
  RelativeNoveltyConfig config;
  config.lag = 2;
  config.threshold = 1.2;
  config.min_scores = 1;
  config.run_memory = true;
  config.rule = RelativeNoveltyRule::fraction;
  RelativeNoveltySource source(test::context_for(map), config);
  test::feed_path(source, {0, 1, 0, 1, 2, 3});
  test::feed_path(source, {0, 1, 0, 1, 2, 3});
  // Second episode, run counts: 0 -> 3, 1 -> 3, 0 -> 4, 1 -> 4, 2 -> 2, 3 -> 2. At time 4:
  // (1/sqrt2 + 1/sqrt2) / (1/2 + 1/2) = sqrt2 > 1.2 again; at time 2: (1/2 + 1/2)/(1/sqrt3 * 2) < 1.
  CHECK(source.score_counts()[2] == 2.0);
  CHECK(source.high_counts()[2] == 2.0);
  CHECK(source.high_counts()[0] == 0.0);
}

TEST_CASE("relative novelty: the likelihood-ratio rule, hand-computed") {
  RelativeNoveltyConfig config;
  config.p_target = 0.3;
  config.p_nontarget = 0.05;
  config.lambda = 1.0;
  // k = 3 high of n = 10: 3 ln(0.3 / 0.05) + 7 ln(0.7 / 0.95).
  CHECK(relative_novelty_log_likelihood_ratio(3, 10, config) ==
        doctest::Approx(3 * std::log(6.0) + 7 * std::log(0.7 / 0.95)));
  // The fraction threshold: ln(0.95/0.7) / (ln 6 + ln(0.95/0.7)) for lambda = 1, whatever n;
  // with lambda = 10 it is higher and shrinks with n towards that limit.
  const double limit = std::log(0.95 / 0.7) / (std::log(6.0) + std::log(0.95 / 0.7));
  CHECK(relative_novelty_fraction_threshold(10, config) == doctest::Approx(limit));
  config.lambda = 10.0;
  CHECK(relative_novelty_fraction_threshold(10, config) ==
        doctest::Approx((std::log(10.0) / 10 + std::log(0.95 / 0.7)) / (std::log(6.0) + std::log(0.95 / 0.7))));
  CHECK(relative_novelty_fraction_threshold(10, config) > relative_novelty_fraction_threshold(100, config));
  CHECK(relative_novelty_fraction_threshold(100, config) > limit);
  // The ratio's sign and the threshold agree: k / n above the threshold <=> ln LR > 0.
  for (int n = 1; n <= 40; ++n) {
    for (int k = 0; k <= n; ++k) {
      const bool above = k > relative_novelty_fraction_threshold(n, config) * n + 1e-9;
      const bool below = k < relative_novelty_fraction_threshold(n, config) * n - 1e-9;
      if (above) CHECK(relative_novelty_log_likelihood_ratio(k, n, config) > 0.0);
      if (below) CHECK(relative_novelty_log_likelihood_ratio(k, n, config) < 0.0);
    }
  }

  // Through the source: trajectory 0 1 0 1 2 3, lag 2, threshold 1.2 (as above): state 2 has one
  // high score of one, states 0 and 1 one low score each.
  const auto map = test::parse_map(test::corridor_text);
  RelativeNoveltyConfig source_config = config;
  source_config.lag = 2;
  source_config.threshold = 1.2;
  source_config.lambda = 1.0;
  RelativeNoveltySource source(test::context_for(map), source_config);
  test::feed_path(source, {0, 1, 0, 1, 2, 3});
  CHECK(source.scores()[2] == doctest::Approx(6.0 / 7.0));                 // 1 / (1 + 1 / LR), LR = 6
  CHECK(source.scores()[0] == doctest::Approx(1.0 / (1.0 + 0.95 / 0.7)));  // LR = 0.7 / 0.95 < 1
  CHECK(source.scores()[3] == 0.0);                                        // no RN score
  CHECK(source.subgoals() == SubgoalList{2});
  // lambda = 10: one high score is not enough (ln 6 < ln 10), two are (2 ln 6 > ln 10).
  source_config.lambda = 10.0;
  RelativeNoveltySource cautious(test::context_for(map), source_config);
  test::feed_path(cautious, {0, 1, 0, 1, 2, 3});
  CHECK(cautious.subgoals().empty());
  test::feed_path(cautious, {0, 1, 0, 1, 2, 3});
  CHECK(cautious.subgoals() == SubgoalList{2});
  CHECK(cautious.scores()[2] == doctest::Approx(1.0 / (1.0 + 10.0 / 36.0)));
}

TEST_CASE("relative novelty: parameters") {
  const auto lr = RelativeNoveltyConfig::from_params({{"rule", "fraction"}, {"p-target", "0.4"}, {"lambda", "3"}});
  CHECK(lr.rule == RelativeNoveltyRule::fraction);
  CHECK(lr.p_target == 0.4);
  CHECK(lr.lambda == 3.0);
  CHECK(RelativeNoveltyConfig::from_params({}).rule == RelativeNoveltyRule::likelihood_ratio);
  CHECK_THROWS_AS(RelativeNoveltyConfig::from_params({{"rule", "otsu"}}), ConfigError);
  CHECK_THROWS_AS(RelativeNoveltyConfig::from_params({{"p-target", "0.01"}, {"p-nontarget", "0.02"}}), ConfigError);
  CHECK_THROWS_AS(RelativeNoveltyConfig::from_params({{"p-nontarget", "1"}}), ConfigError);
  const auto c = RelativeNoveltyConfig::from_params({{"lag", "5"}, {"memory", "run"}, {"threshold", "1.5"}});
  CHECK(c.lag == 5);
  CHECK(c.run_memory);
  CHECK(c.threshold == 1.5);
  CHECK_THROWS_AS(RelativeNoveltyConfig::from_params({{"memory", "forever"}}), ConfigError);
  CHECK_THROWS_AS(RelativeNoveltyConfig::from_params({{"lags", "5"}}), ConfigError);
}

TEST_SUITE("slow") {
  TEST_CASE("relative novelty: the rule's default constants are the training-room estimates") {
    // As Simsek & Barto set their decision rule from RN scores of known targets and non-targets,
    // p-target and p-nontarget are the fractions of high RN scores (lag 7, threshold 2, episode
    // memory) at the door and at every other state of a training room that is not a benchmark
    // room: two 5 x 7 rooms joined by one door, p = 0.33, 20 runs (seeds 1-20), 50 episodes.
    // The defaults are these estimates rounded to 3 decimals (lambda to an integer).
    const auto map = test::parse_map(training_rooms_text);
    const StateId door = *map->state_at({3, 8});
    double target_high = 0.0, target_total = 0.0, other_high = 0.0, other_total = 0.0, other_states = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const auto experience = test::record_experience(map, 50, seed, 0.33, 0);
      RelativeNoveltySource source(test::context_for(map, seed));
      test::replay(source, experience);
      for (StateId s = 0; s < map->num_states(); ++s) {
        const double high = source.high_counts()[static_cast<std::size_t>(s)];
        const double total = source.score_counts()[static_cast<std::size_t>(s)];
        (s == door ? target_high : other_high) += high;
        (s == door ? target_total : other_total) += total;
        if (s != door && total > 0.0) other_states += 1.0 / 20.0;
      }
    }
    const double p_target = target_high / target_total;
    const double p_nontarget = other_high / other_total;
    // lambda: the prior odds of a non-target (equal costs of both errors): scored states other than
    // the door per scored door, averaged over the runs.
    MESSAGE("training rooms: p-target " << p_target << " (" << target_total << " scores), p-nontarget " << p_nontarget
                                        << " (" << other_total << " scores), non-target states scored per run "
                                        << other_states);
    const RelativeNoveltyConfig defaults;
    CHECK(std::abs(defaults.p_target - p_target) < 0.0005);
    CHECK(std::abs(defaults.p_nontarget - p_nontarget) < 0.0005);
    CHECK(std::abs(defaults.lambda - other_states) < 0.5);
  }
}

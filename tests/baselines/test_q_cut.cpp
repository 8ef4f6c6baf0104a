// Q-cut: hand-computed cuts on a corridor and two small rooms, max-flow = brute-force min cut;
// Segmented Q-Cut on three small rooms; wall bumps in the capacities.
#include <doctest/doctest.h>

#include "helpers.hpp"
#include "subgoal/baselines/q_cut.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// Three 3x3 rooms in a row joined by one-cell doors at (2,4) and (2,8).
constexpr std::string_view three_small_rooms_text =
    "#############\n"
    "#S..#...#...#\n"
    "#...D...D...#\n"
    "#...#...#..G#\n"
    "#############\n";

StateId state_at(const GridMap& map, int row, int col) { return *map.state_at({row, col}); }

}  // namespace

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

TEST_CASE("q-cut: Segmented Q-Cut finds both doors of three rooms in a row, basic Q-Cut one") {
  const auto map = test::parse_map(three_small_rooms_text);
  const StateId door1 = state_at(*map, 2, 4);
  const StateId door2 = state_at(*map, 2, 8);
  // c(u -> v) = 1 / deg(u). Source region: the start and its two neighbours; sink region: the
  // goal and its two neighbours. The arcs into either door cost 1/4 (their tails have four
  // neighbours), everything else more; the cut nearest the source is the first door's.
  QCutConfig basic_config;
  basic_config.segmented = false;
  QCutSource basic(test::context_for(map), basic_config);
  test::feed_all_moves(basic);
  CHECK(basic.subgoals() == SubgoalList{door1});
  CHECK(basic.accepted_cuts().size() == 1);

  QCutSource segmented(test::context_for(map));
  test::feed_all_moves(segmented);
  CHECK(segmented.subgoals() == SubgoalList{door1, door2});
  const auto& cuts = segmented.accepted_cuts();
  REQUIRE(cuts.size() == 2);
  // The top cut (29 states: 9 | 20), quality 9 * 20 / (29 * 1/4).
  CHECK(cuts[0].depth == 0);
  CHECK(cuts[0].cut.value == doctest::Approx(0.25));
  CHECK(cuts[0].quality == doctest::Approx(9.0 * 20.0 / (29.0 * 0.25)));
  // The sink segment (door 1, the middle room, door 2, the last room: 20 states), from door 1
  // and its neighbour (2,5) to the goal region: the arc (2,7) -> door 2, 1/4; 10 | 10 states.
  CHECK(cuts[1].depth == 1);
  REQUIRE(cuts[1].cut.cut.size() == 1);
  CHECK(cuts[1].cut.cut[0].from == state_at(*map, 2, 7));
  CHECK(cuts[1].cut.cut[0].to == door2);
  CHECK(cuts[1].quality == doctest::Approx(10.0 * 10.0 / (20.0 * 0.25)));
  CHECK(segmented.scores()[static_cast<std::size_t>(door2)] == doctest::Approx(0.25));
  // Every other segment is an open 3x3 room (plus a door): its best cut's quality is below 10,
  // so the recursion stops; a threshold of 0 accepts every cut of every segment.
  QCutConfig permissive;
  permissive.min_quality = 0.0;
  QCutSource everything(test::context_for(map), permissive);
  test::feed_all_moves(everything);
  CHECK(everything.accepted_cuts().size() > 2);
  for (const auto& accepted : everything.accepted_cuts()) {
    if (accepted.depth > 0 && accepted.cut.cut.front().to != door2) CHECK(accepted.quality < 10.0);
  }
}

TEST_CASE("q-cut: the segments of a cut are cut inside the segment only") {
  // Real SARSA experience (four rooms, 50 episodes): every accepted cut lists observed arcs with
  // their global capacities n(u -> v) / n(u) summing to its value, every sub-cut passed the
  // quality test, and the subgoals are exactly the heads of the accepted cuts' arcs.
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
  const auto experience = test::record_experience(map, 50, 1, 0.33, 0);
  QCutSource source(test::context_for(map));
  test::replay(source, experience);
  const auto& cuts = source.accepted_cuts();
  REQUIRE(!cuts.empty());
  const TransitionCounts counts = test::counts_of(experience, map->num_states());
  int arcs_checked = 0;
  for (const auto& accepted : cuts) {
    double listed = 0.0;
    for (const auto& arc : accepted.cut.cut) {
      listed += arc.weight;
      CHECK(counts.count(arc.from, arc.to) > 0.0);
      // Default bumps=exclude: n(u) counts the moves that left u.
      CHECK(arc.weight == counts.count(arc.from, arc.to) / (counts.out_total(arc.from) - counts.self_count(arc.from)));
      ++arcs_checked;
    }
    CHECK(listed == doctest::Approx(accepted.cut.value).epsilon(1e-12));
    if (accepted.depth > 0) CHECK(accepted.quality >= source.config().min_quality);
  }
  CHECK(cuts.size() >= 2);
  CHECK(arcs_checked >= 2);
  // The subgoals are exactly the heads of the accepted cuts' arcs.
  SubgoalList heads;
  for (const auto& accepted : cuts) {
    for (const auto& arc : accepted.cut.cut) heads.push_back(arc.to);
  }
  std::sort(heads.begin(), heads.end());
  heads.erase(std::unique(heads.begin(), heads.end()), heads.end());
  CHECK(source.subgoals() == heads);
}

TEST_CASE("q-cut: wall bumps at the door move the cut to the door's exit unless excluded") {
  // Two small rooms, every move once, and 3 wall bumps at the door (state 9, two neighbours):
  // with bumps counted c(9 -> 10) = 1 / (2 + 3) = 1/5 < c(8 -> 9) = 1/4, so the cut falls on the
  // door's exit and the state past the door (10) is reported; without them c(9 -> 10) = 1/2.
  const auto map = test::parse_map(test::small_two_rooms_text);
  QCutConfig with;
  with.segmented = false;
  with.count_bumps = true;
  QCutSource counted(test::context_for(map), with);
  test::feed_all_moves(counted, 9, 3);
  CHECK(counted.last_cut().value == doctest::Approx(0.2));
  CHECK(counted.subgoals() == SubgoalList{10});
  QCutConfig without = with;
  without.count_bumps = false;
  QCutSource excluded(test::context_for(map), without);
  test::feed_all_moves(excluded, 9, 3);
  CHECK(excluded.last_cut().value == doctest::Approx(0.25));
  CHECK(excluded.subgoals() == SubgoalList{9});
  // Two bumps: 1/4 against 1/4, two minimum cuts; the one nearest the source (into the door).
  QCutSource tie(test::context_for(map), with);
  test::feed_all_moves(tie, 9, 2);
  CHECK(tie.subgoals() == SubgoalList{9});
}

TEST_CASE("q-cut: parameters") {
  CHECK(QCutConfig::from_params({{"region-radius", "2"}, {"detect", "postprocess"}}).region_radius == 2);
  CHECK_FALSE(QCutConfig::from_params({{"cuts", "basic"}}).segmented);
  CHECK(QCutConfig::from_params({}).segmented);
  CHECK(QCutConfig::from_params({{"min-quality", "3.5"}}).min_quality == 3.5);
  CHECK_FALSE(QCutConfig::from_params({{"bumps", "exclude"}}).count_bumps);
  CHECK_THROWS_AS(QCutConfig::from_params({{"cuts", "recursive"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"min-quality", "-1"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"bumps", "yes"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"region-radius", "-1"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"regionradius", "1"}}), ConfigError);
  CHECK_THROWS_AS(QCutConfig::from_params({{"detect", "otsu"}}), ConfigError);
}

TEST_SUITE("slow") {
  TEST_CASE("q-cut: Segmented Q-Cut's recall on four-rooms is above basic Q-Cut's") {
    // Four-rooms at p = 0.33, 30 runs (seeds 1000-1029), 50 episodes, both forms on the same
    // experience; recall at tolerance 1 after episode 50, 95% intervals must not overlap.
    const auto map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
    GridWorldConfig world;
    world.slip = 0.33;
    const GridWorld env(map, world);
    const GroundTruth truth = GroundTruth::from(env);
    std::vector<double> basic_recall;
    std::vector<double> segmented_recall;
    for (int run = 0; run < 30; ++run) {
      const auto seed = static_cast<std::uint64_t>(1000 + run);
      QCutConfig basic_config;
      basic_config.segmented = false;
      QCutSource basic(test::context_for(map, seed), basic_config);
      QCutSource segmented(test::context_for(map, seed));
      std::vector<SubgoalSource*> sources{&basic, &segmented};
      Sarsa learner(env.num_states(), env.num_actions());
      DetectionRunConfig config;
      config.episodes = 50;
      Rng rng(seed);
      run_detection(env, learner, sources, config, rng);
      auto recall = [&](const SubgoalSource& source) {
        std::vector<Cell> cells;
        for (StateId s : source.subgoals()) cells.push_back(map->cell(s));
        return score_detection(cells, truth, 1).recall;
      };
      basic_recall.push_back(recall(basic));
      segmented_recall.push_back(recall(segmented));
    }
    const Interval b = mean_interval(basic_recall);
    const Interval s = mean_interval(segmented_recall);
    MESSAGE("four-rooms p = 0.33, recall@1: basic " << b.mean << " [" << b.lo << ", " << b.hi << "], segmented "
                                                    << s.mean << " [" << s.lo << ", " << s.hi << "]");
    CHECK(s.lo > b.hi);
  }
}

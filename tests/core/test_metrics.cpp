// metrics.hpp: ground truth (with shortest-path doorways), precision/recall/F1 at tolerance 0 and 1,
// detection latency, stability, and the mean with its 95% interval.
#include <doctest/doctest.h>

#include <stdexcept>

#include <cmath>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;
using subgoal::test::room;

namespace {
GroundTruth truth_of(const char* name) { return GroundTruth::from(GridWorld(room(name))); }
}  // namespace

TEST_CASE("metrics: ground truth of the built-in rooms, and which doorways lie on a shortest path") {
  SUBCASE("four-rooms: all four hallways") {
    // Start (1,1), goal (11,11): Manhattan distance 20. Through the top-right room:
    // (1,1)->(3,6) 7 moves, (3,6)->(7,9) 7, (7,9)->(11,11) 6 = 20. Through the bottom-left room:
    // (1,1)->(6,2) 6, (6,2)->(10,6) 8, (10,6)->(11,11) 6 = 20. Both routes are monotone, so all
    // four hallways lie on a shortest path.
    const GroundTruth t = truth_of("four-rooms");
    CHECK(t.goal == Cell{11, 11});
    REQUIRE(t.doorways.size() == 4);
    CHECK(t.on_shortest_path == std::vector<bool>{true, true, true, true});
    for (const auto& d : t.doorways) CHECK(d.size() == 1);
  }
  SUBCASE("two-rooms and hallway: the single doorway") {
    const GroundTruth t = truth_of("two-rooms");
    REQUIRE(t.doorways.size() == 1);
    CHECK(t.doorways[0] == std::vector<Cell>{{5, 6}});
    CHECK(t.on_shortest_path == std::vector<bool>{true});
    CHECK(t.goal == Cell{10, 11});
    CHECK(truth_of("hallway").on_shortest_path == std::vector<bool>{true});
  }
  SUBCASE("teleport-rooms and transfer-rooms: the jump is the short way, the doorway is not") {
    // Via the doorway (5,6): 19 moves (Manhattan from (1,1) to (10,11)). Via the teleport: 6 moves
    // to enter (4,4), landing on (8,8), then 5 to the goal = 11. The transfer: 6 moves, the
    // transfer action, 5 moves = 12. The doorway (5,6) is 9 from the start and at best 8 (teleport)
    // or 9 (transfer) from the goal: not on a shortest path.
    for (const char* name : {"teleport-rooms", "transfer-rooms"}) {
      CAPTURE(name);
      const GroundTruth t = truth_of(name);
      REQUIRE(t.doorways.size() == 2);
      CHECK(t.on_shortest_path == std::vector<bool>{false, true});
    }
  }
  SUBCASE("nine-rooms: every doorway lies on some monotone start-goal path") {
    const GroundTruth t = truth_of("nine-rooms");
    CHECK(t.doorways.size() == 12);
    CHECK(t.on_shortest_path == std::vector<bool>(12, true));
  }
  SUBCASE("a detour doorway is off the shortest path") {
    // Two doorways between the rooms: (2,4) on the direct line, (5,4) a detour.
    const auto m = subgoal::test::map_from(
        "name detour\n#########\n#S..#...#\n#...D..G#\n#...#...#\n#...#...#\n#...D...#\n#########\n");
    const GroundTruth t = GroundTruth::from(GridWorld(m));
    REQUIRE(t.doorways.size() == 2);
    CHECK(t.doorways[0] == std::vector<Cell>{{2, 4}});
    CHECK(t.on_shortest_path == std::vector<bool>{true, false});
    // A doorway only two moves longer than the shortest path is still off it: start (1,1), goal
    // (1,5), best 4; through (1,3): 2 + 2 = 4; through (2,3): 3 + 3 = 6.
    const auto near =
        subgoal::test::map_from("name near\n#######\n#S...G#\n#.....#\n#######\nbottleneck 1 3\nbottleneck 2 3\n");
    CHECK(GroundTruth::from(GridWorld(near)).on_shortest_path == std::vector<bool>{true, false});
  }
}

TEST_CASE("metrics: precision, recall and F1 at tolerance 0 and 1 on hand-made detections") {
  const GroundTruth t = truth_of("two-rooms");  // doorway (5,6), goal (10,11)
  // Detections: the doorway, a cell diagonal to it, a far cell, and the goal.
  const std::vector<Cell> d = {{5, 6}, {4, 7}, {1, 1}, {10, 11}};
  const DetectionScore s0 = score_detection(d, t, 0);
  CHECK(s0.detected == 4);
  CHECK(s0.correct == 1);
  CHECK(s0.doorways_hit == 1);
  CHECK(s0.precision == 0.25);
  CHECK(s0.recall == 1.0);
  CHECK(s0.f1 == doctest::Approx(0.4).epsilon(1e-15));  // 2 * 0.25 * 1 / 1.25
  CHECK(s0.path_recall == 1.0);
  const DetectionScore s1 = score_detection(d, t, 1);
  CHECK(s1.correct == 2);  // (4,7) is within one cell
  CHECK(s1.precision == 0.5);
  CHECK(s1.f1 == doctest::Approx(2.0 / 3.0).epsilon(1e-15));  // 2 * 0.5 * 1 / 1.5
  // Only off-target cells: everything 0.
  const std::vector<Cell> miss = {{1, 1}, {3, 3}};
  const DetectionScore m0 = score_detection(miss, t, 1);
  CHECK(m0.correct == 0);
  CHECK(m0.precision == 0.0);
  CHECK(m0.recall == 0.0);
  CHECK(m0.f1 == 0.0);
  // Nothing detected: all 0, no division by zero.
  const DetectionScore none = score_detection({}, t, 1);
  CHECK(none.detected == 0);
  CHECK(none.precision == 0.0);
  CHECK(none.recall == 0.0);
  CHECK(none.f1 == 0.0);
  // Four-rooms: two hallways and a room cell at tolerance 0: P = 2/3, R = 2/4, F1 = 4/7.
  const GroundTruth four = truth_of("four-rooms");
  const std::vector<Cell> f = {{3, 6}, {6, 2}, {1, 1}};
  const DetectionScore fs = score_detection(f, four, 0);
  CHECK(fs.precision == doctest::Approx(2.0 / 3.0).epsilon(1e-15));
  CHECK(fs.recall == 0.5);
  CHECK(fs.f1 == doctest::Approx(4.0 / 7.0).epsilon(1e-15));
  CHECK(fs.path_recall == 0.5);
  // Two detections next to the same hallway: both correct, one doorway hit.
  const std::vector<Cell> twice = {{3, 5}, {3, 7}};
  const DetectionScore tw = score_detection(twice, four, 1);
  CHECK(tw.correct == 2);
  CHECK(tw.doorways_hit == 1);
  CHECK(tw.precision == 1.0);
  CHECK(tw.recall == 0.25);
  CHECK(score_detection(twice, four, 0).correct == 0);
}

TEST_CASE("metrics: the goal is never a correct detection, even next to a doorway") {
  const GroundTruth t = truth_of("hallway");  // hallway (9,8)..(9,13), goal (9,14)
  const std::vector<Cell> goal = {{9, 14}};
  const DetectionScore s = score_detection(goal, t, 1);
  CHECK(s.detected == 1);
  CHECK(s.correct == 0);
  CHECK(s.doorways_hit == 0);
  CHECK(s.precision == 0.0);
  CHECK(s.recall == 0.0);
  CHECK_FALSE(hits_any_doorway(goal, t, 1));
  const std::vector<Cell> beside = {{9, 13}, {9, 14}};
  CHECK(score_detection(beside, t, 0).correct == 1);
  CHECK(score_detection(beside, t, 0).precision == 0.5);
  CHECK(hits_any_doorway(beside, t, 0));
}

TEST_CASE("metrics: path recall counts only shortest-path doorways") {
  const GroundTruth t = truth_of("teleport-rooms");  // doorways: (5,6) [off path], {(4,4),(8,8)} [on path]
  const std::vector<Cell> door = {{5, 6}};
  const DetectionScore a = score_detection(door, t, 0);
  CHECK(a.recall == 0.5);
  CHECK(a.path_recall == 0.0);
  const std::vector<Cell> jump = {{8, 8}};
  const DetectionScore b = score_detection(jump, t, 0);
  CHECK(b.recall == 0.5);
  CHECK(b.path_recall == 1.0);
}

TEST_CASE("metrics: hits_any_doorway at tolerance 0 and 1") {
  const GroundTruth t = truth_of("two-rooms");
  CHECK(hits_any_doorway(std::vector<Cell>{{5, 6}}, t, 0));
  CHECK_FALSE(hits_any_doorway(std::vector<Cell>{{5, 5}}, t, 0));
  CHECK(hits_any_doorway(std::vector<Cell>{{5, 5}}, t, 1));
  CHECK(hits_any_doorway(std::vector<Cell>{{6, 7}}, t, 1));
  CHECK_FALSE(hits_any_doorway(std::vector<Cell>{{5, 4}}, t, 1));  // two columns away
  CHECK_FALSE(hits_any_doorway(std::vector<Cell>{{3, 6}}, t, 1));  // two rows away
  CHECK_FALSE(hits_any_doorway({}, t, 1));
}

TEST_CASE("metrics: detection latency is the first episode from which a hit persists") {
  const GroundTruth t = truth_of("two-rooms");
  const std::vector<Cell> hit = {{5, 5}}, miss = {{1, 1}};
  using H = std::vector<std::vector<Cell>>;
  CHECK(detection_latency(H{miss, hit, miss, hit, hit}, t, 1) == 3);
  CHECK(detection_latency(H{hit, hit, hit}, t, 1) == 0);
  CHECK_FALSE(detection_latency(H{hit, hit, miss}, t, 1).has_value());
  CHECK_FALSE(detection_latency(H{}, t, 1).has_value());
  CHECK(detection_latency(H{{}, {}, hit}, t, 1) == 2);
  // Tolerance matters: (5,5) is not the doorway itself.
  CHECK_FALSE(detection_latency(H{hit, hit}, t, 0).has_value());
  // The goal alone is no hit.
  CHECK_FALSE(detection_latency(H{{{10, 11}}}, t, 1).has_value());
}

namespace {
/// The definition, cell by cell: O(|D| |G|), the reference the indexed scoring must agree with.
DetectionScore naive_score(const std::vector<Cell>& detected, const GroundTruth& truth, int tolerance) {
  auto near = [&](Cell c, std::size_t g) {
    for (Cell x : truth.doorways[g])
      if (chebyshev(c, x) <= tolerance) return true;
    return false;
  };
  DetectionScore s;
  s.detected = static_cast<int>(detected.size());
  for (Cell c : detected) {
    bool any = false;
    for (std::size_t g = 0; g < truth.doorways.size(); ++g) any = any || (!(c == truth.goal) && near(c, g));
    s.correct += any;
  }
  int path = 0, path_hits = 0;
  for (std::size_t g = 0; g < truth.doorways.size(); ++g) {
    bool hit = false;
    for (Cell c : detected) hit = hit || (!(c == truth.goal) && near(c, g));
    s.doorways_hit += hit;
    path += truth.on_shortest_path[g];
    path_hits += hit && truth.on_shortest_path[g];
  }
  s.precision = s.detected > 0 ? static_cast<double>(s.correct) / s.detected : 0.0;
  s.recall =
      truth.doorways.empty() ? 0.0 : static_cast<double>(s.doorways_hit) / static_cast<double>(truth.doorways.size());
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  s.path_recall = path > 0 ? static_cast<double>(path_hits) / path : 0.0;
  return s;
}
}  // namespace

TEST_CASE("metrics: indexed scoring agrees with the cell-by-cell definition on random truths and detections") {
  // Doorway groups of 1-4 cells that may share cells and contain the goal; detections with
  // repeats, the goal and cells outside the map; tolerances from -1 to far beyond the area.
  Rng rng(20261222);
  const int tolerances[] = {-1, 0, 1, 2, 5, 1 << 30};
  int compared = 0, nonzero = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int side = 2 + rng.below(30);
    auto cell = [&] { return Cell{rng.below(side + 4) - 2, rng.below(side + 4) - 2}; };
    GroundTruth truth;
    truth.goal = cell();
    const int groups = rng.below(12);
    for (int g = 0; g < groups; ++g) {
      std::vector<Cell> group;
      for (int k = rng.below(4); k >= 0; --k) group.push_back(rng.below(8) == 0 ? truth.goal : cell());
      truth.doorways.push_back(group);
      truth.on_shortest_path.push_back(rng.below(2) == 1);
    }
    std::vector<Cell> detected;
    for (int k = rng.below(20); k > 0; --k) {
      const int kind = rng.below(10);
      detected.push_back(kind == 0 ? truth.goal : kind == 1 && !detected.empty() ? detected.back() : cell());
    }
    const TruthIndex index(truth);
    for (int tol : tolerances) {
      const DetectionScore want = naive_score(detected, truth, tol), got = score_detection(detected, index, tol);
      CAPTURE(trial);
      CAPTURE(tol);
      CHECK(got.detected == want.detected);
      CHECK(got.correct == want.correct);
      CHECK(got.doorways_hit == want.doorways_hit);
      CHECK(got.precision == want.precision);  // the same integer ratios: the same bits
      CHECK(got.recall == want.recall);
      CHECK(got.f1 == want.f1);
      CHECK(got.path_recall == want.path_recall);
      CHECK(hits_any_doorway(detected, index, tol) == (want.correct > 0));
      ++compared;
      nonzero += want.correct > 0 && want.correct < want.detected;
    }
  }
  CHECK(compared == 400 * 6);
  CHECK(nonzero > 200);  // the random cases exercise partial hits, not only all-or-nothing
}

TEST_CASE("metrics: a truth index checks that every doorway has its shortest-path flag") {
  GroundTruth truth;
  truth.doorways = {{{1, 1}}, {{2, 2}}};
  truth.on_shortest_path = {true};
  CHECK_THROWS_WITH_AS(TruthIndex{truth}, "TruthIndex: 2 doorways but 1 on-shortest-path flags", std::invalid_argument);
}

TEST_CASE("metrics: subgoal_change_rate") {
  using H = std::vector<SubgoalList>;
  CHECK(subgoal_change_rate(H{{1}, {1}, {2}, {2}, {1}}) == 0.5);  // 2 changes in 4 pairs
  CHECK(subgoal_change_rate(H{{1, 2}, {1, 2}, {1, 2}}) == 0.0);
  CHECK(subgoal_change_rate(H{{1}, {2}}) == 1.0);
  CHECK(subgoal_change_rate(H{{1}, {1, 2}}) == 1.0);
  CHECK(subgoal_change_rate(H{{1}}) == 0.0);
  CHECK(subgoal_change_rate(H{}) == 0.0);
}

TEST_CASE("metrics: mean_interval is the Student-t 95% interval, NaN skipped, clipped to the range") {
  // t(0.975; 3) = 3.182446305284263 (tables); {1,2,3,4}: mean 2.5, sd = sqrt(5/3).
  CHECK(student_t_975(3) == doctest::Approx(3.182446305284263).epsilon(1e-12));
  CHECK(student_t_975(1) == doctest::Approx(12.706204736174698).epsilon(1e-12));
  CHECK(student_t_975(9) == doctest::Approx(2.2621571627982).epsilon(1e-12));
  CHECK(student_t_975(100000) == doctest::Approx(1.959963984540054).epsilon(1e-4));
  CHECK_THROWS_AS(student_t_975(0), std::invalid_argument);
  const double v[] = {1, 2, 3, 4};
  const Interval i = mean_interval(v);
  CHECK(i.n == 4);
  CHECK(i.mean == 2.5);
  const double half = 3.182446305284263 * std::sqrt(5.0 / 3.0) / 2.0;
  CHECK(i.lo == doctest::Approx(2.5 - half).epsilon(1e-12));
  CHECK(i.hi == doctest::Approx(2.5 + half).epsilon(1e-12));
  // The same values in [0, 4]: the interval is cut at 0 (2.5 - 2.05 = 0.45 stays), at 4 it is cut.
  const Interval c = mean_interval(v, Range{0.0, 4.0});
  CHECK(c.lo == doctest::Approx(2.5 - half).epsilon(1e-12));
  CHECK(c.hi == 4.0);
  CHECK(c.mean == i.mean);
  const double w[] = {1, std::nan(""), 2, 3, 4, std::nan("")};
  const Interval j = mean_interval(w);
  CHECK(j.n == 4);
  CHECK(j.mean == 2.5);
  CHECK(j.lo == doctest::Approx(i.lo).epsilon(1e-14));
  // One value: a mean but no interval.
  const double one[] = {7};
  const Interval k = mean_interval(one);
  CHECK(k.n == 1);
  CHECK(k.mean == 7);
  CHECK(std::isnan(k.lo));
  CHECK(std::isnan(k.hi));
  const Interval e = mean_interval({});
  CHECK(e.n == 0);
  CHECK(std::isnan(e.mean));
  const double only_nan[] = {std::nan("")};
  CHECK(std::isnan(mean_interval(only_nan).mean));
  // Precision-like values over 10 runs near 1: the normal approximation would pass 1, this does not.
  const double high[] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 0.2};
  const Interval h = mean_interval(high, unit_range);
  CHECK(h.hi == 1.0);
  CHECK(h.lo < h.mean);
  CHECK(h.lo >= 0.0);
}

TEST_CASE("metrics: proportion_interval is the Wilson 95% score interval, inside [0, 1]") {
  // 380 of 1000: Wilson (z = 1.96) from the textbook formula.
  std::vector<double> b(1000, 0.0);
  std::fill(b.begin(), b.begin() + 380, 1.0);
  const Interval bi = proportion_interval(b);
  CHECK(bi.mean == doctest::Approx(0.38).epsilon(1e-14));
  CHECK(bi.lo == doctest::Approx(0.3504293063571445).epsilon(1e-9));
  CHECK(bi.hi == doctest::Approx(0.4104891156793888).epsilon(1e-9));
  // 0 of 10 and 10 of 10: informative, never outside [0, 1]. Wilson 0/10: [0, 0.2775].
  const std::vector<double> none(10, 0.0), all(10, 1.0);
  const Interval z = proportion_interval(none), a = proportion_interval(all);
  CHECK(z.lo == 0.0);
  CHECK(z.hi == doctest::Approx(0.2775327998628892).epsilon(1e-9));
  CHECK(a.hi == 1.0);
  CHECK(a.lo == doctest::Approx(1 - 0.2775327998628892).epsilon(1e-9));
  // 1 of 2: symmetric around 0.5; a single outcome still has an interval.
  const double half[] = {1, 0};
  const Interval h = proportion_interval(half);
  CHECK(h.lo == doctest::Approx(1 - h.hi).epsilon(1e-12));
  const double single[] = {1};
  CHECK(proportion_interval(single).lo > 0.0);
  // The mean is the same number mean_interval gives (the point estimates do not depend on the interval).
  CHECK(proportion_interval(b).mean == mean_interval(b).mean);
  const double bad[] = {0.5};
  CHECK_THROWS_AS(proportion_interval(bad), std::invalid_argument);
  const double nan_only[] = {std::nan("")};
  CHECK(proportion_interval(nan_only).n == 0);
}

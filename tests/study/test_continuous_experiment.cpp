// The continuous experiment: bins, area shares, detection on the binned map, figure rendering,
// validation, and determinism whatever the thread count.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "subgoal/error.hpp"
#include "subgoal/study/continuous_experiment.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

TEST_CASE("bins: rows from the top, cells and rectangles round-trip") {
  const RoomsGeometry g = RoomsGeometry::two_rooms();
  const BinGrid b = BinGrid::over(g, 0.1);
  CHECK(b.cols == 10);
  CHECK(b.rows == 10);
  CHECK(b.cell_of({0.05, 0.95}) == Cell{0, 0});
  CHECK(b.cell_of({0.05, 0.05}) == Cell{9, 0});
  CHECK(b.cell_of({0.95, 0.05}) == Cell{9, 9});
  CHECK(b.cell_of({1.0, 1.0}) == Cell{0, 9});  // the far edges belong to the last bins
  const Rect r = b.rect(Cell{9, 0});
  CHECK(r.x0 == doctest::Approx(0.0));
  CHECK(r.y0 == doctest::Approx(0.0));
  CHECK(r.x1 == doctest::Approx(0.1));
  for (int row = 0; row < b.rows; ++row)
    for (int col = 0; col < b.cols; ++col) CHECK(b.cell_of(b.rect(Cell{row, col}).center()) == Cell{row, col});
  CHECK_THROWS_AS(BinGrid::over(g, 0.0), ConfigError);
}

TEST_CASE("area share within a radius of the doorway matches the rounded-rectangle area") {
  const RoomsGeometry g = RoomsGeometry::two_rooms();  // doorway 0.2 x 0.2 well inside a 1 x 1 arena
  for (const double r : {0.05, 0.1, 0.2}) {
    const double exact = (0.2 + 2 * r) * (0.2 + 2 * r) - (4.0 - std::numbers::pi) * r * r;
    CHECK(doorway_area_share(g, r) == doctest::Approx(exact).epsilon(2e-3));
  }
  // Solid walls are not free area.
  RoomsGeometry walled = g;
  walled.wall_segments.clear();
  walled.wall_rects = {Rect{0.45, 0.0, 0.55, 0.4}, Rect{0.45, 0.6, 0.55, 1.0}};
  walled.starts = {Vec2{0.05, 0.05}};
  const double free_area = 1.0 - 0.08;
  // Within 0.05 of the doorway: the 0.3 x 0.3 rounded square minus the wall parts inside it.
  const double rounded = 0.3 * 0.3 - (4.0 - std::numbers::pi) * 0.05 * 0.05;
  const double wall_inside = 2 * 0.1 * 0.05;
  CHECK(doorway_area_share(walled, 0.05) == doctest::Approx((rounded - wall_inside) / free_area).epsilon(5e-3));
  const std::vector<bool> mask = free_bin_mask(walled, BinGrid::over(walled, 0.1));
  CHECK(std::count(mask.begin(), mask.end(), true) == 100);  // every bin keeps some free area
}

TEST_CASE("Otsu + NMS on a binned map finds a doorway peak and scores it") {
  const RoomsGeometry g = RoomsGeometry::two_rooms();
  const BinGrid b = BinGrid::over(g, 0.1);
  const std::vector<bool> free_bins = free_bin_mask(g, b);
  std::vector<double> map(static_cast<std::size_t>(b.size()), 1.0);
  map[static_cast<std::size_t>(b.index(b.cell_of({0.45, 0.55})))] = 20.0;
  map[static_cast<std::size_t>(b.index(b.cell_of({0.55, 0.55})))] = 15.0;  // suppressed by its neighbour
  map[static_cast<std::size_t>(b.index(b.cell_of({0.05, 0.05})))] = 12.0;
  const auto [cells, threshold] = detect_regions(map, b, free_bins, PostprocessConfig{});
  REQUIRE(threshold.has_value());
  REQUIRE(cells.size() == 2);
  CHECK(cells[0] == b.cell_of({0.45, 0.55}));
  CHECK(cells[1] == b.cell_of({0.05, 0.05}));
}

TEST_CASE("experiment validation names the parameter") {
  {
    ContinuousExperimentConfig c;
    c.checkpoints = {10, 60};
    try {
      c.validate();
      FAIL("expected ConfigError");
    } catch (const ConfigError& e) {
      CHECK(e.parameter() == "checkpoints");
    }
  }
  {
    ContinuousExperimentConfig c;
    c.checkpoints = {20, 10};
    CHECK_THROWS_AS(c.validate(), ConfigError);
  }
  {
    ContinuousExperimentConfig c;
    c.runs = 0;
    CHECK_THROWS_AS(run_continuous_experiment(c), ConfigError);
  }
  {
    ContinuousExperimentConfig c;
    c.radii = {0.1, -0.2};
    CHECK_THROWS_AS(c.validate(), ConfigError);
  }
  {
    ContinuousExperimentConfig c;
    c.geometry.starts = {Vec2{0.9, 0.1}};  // inside the goal
    CHECK_THROWS_AS(c.validate(), ConfigError);
  }
}

namespace {
ContinuousExperimentConfig small_config() {
  ContinuousExperimentConfig c;
  c.episodes = 3;
  c.max_steps = 40;
  c.runs = 3;
  c.seed = 21;
  c.checkpoints = {2, 3};
  c.dqn.hidden = {16, 16};
  c.dqn.learning_starts = 20;
  c.detector.dropout_passes = 6;
  c.detector.neighbours = 4;
  return c;
}
}  // namespace

TEST_CASE("runs are deterministic whatever the thread count - run r uses seed + r") {
  ContinuousExperimentConfig c = small_config();
  c.threads = 1;
  long long calls = 0;
  long long last = 0;
  const ContinuousReport one = run_continuous_experiment(c, [&](long long done, long long total) {
    ++calls;
    last = done;
    CHECK(total == 9);
  });
  CHECK(calls == 9);
  CHECK(last == 9);
  c.threads = 2;
  const ContinuousReport two = run_continuous_experiment(c);
  REQUIRE(one.runs.size() == 3);
  for (std::size_t r = 0; r < one.runs.size(); ++r) {
    CHECK(one.runs[r].seed == 21 + r);
    REQUIRE(one.runs[r].events.size() == two.runs[r].events.size());
    for (std::size_t i = 0; i < one.runs[r].events.size(); ++i)
      CHECK(one.runs[r].events[i].position == two.runs[r].events[i].position);
    for (std::size_t e = 0; e < one.runs[r].episodes.size(); ++e)
      CHECK(one.runs[r].episodes[e].total_reward == two.runs[r].episodes[e].total_reward);
  }
  // A single run with the same index reproduces the experiment's run.
  const ContinuousRunResult alone = run_continuous_once(c, 1);
  CHECK(alone.events.size() == one.runs[1].events.size());
  CHECK(alone.steps == one.runs[1].steps);
  // Different seeds give different experience.
  CHECK(one.runs[0].steps + static_cast<long long>(one.runs[0].events.size()) !=
        one.runs[1].steps + static_cast<long long>(one.runs[1].events.size()));
}

TEST_CASE("checkpoints are cumulative and consistent with the events") {
  const ContinuousReport rep = run_continuous_experiment(small_config());
  const BinGrid& b = rep.bins;
  for (const ContinuousRunResult& run : rep.runs) {
    REQUIRE(run.checkpoints.size() == 2);
    long long prev = 0;
    for (const CheckpointResult& cp : run.checkpoints) {
      double total = 0;
      for (const double v : cp.binned) total += v;
      CHECK(total == static_cast<double>(cp.events));
      CHECK(cp.events >= prev);
      prev = cp.events;
      long long expected = 0;
      for (const ModelChangeEvent& e : run.events) expected += e.episode < cp.episode ? 1 : 0;
      CHECK(cp.events == expected);
      REQUIRE(cp.concentration.size() == 3);
      for (const Concentration& c : cp.concentration) {
        if (cp.events > 0) CHECK((c.mass_share >= 0.0 && c.mass_share <= 1.0));
        CHECK((c.visit_share >= 0.0 && c.visit_share <= 1.0));
      }
      for (const Cell sg : cp.subgoals) CHECK(cp.binned[static_cast<std::size_t>(b.index(sg))] > 0);
    }
  }
  REQUIRE(rep.checkpoints.size() == 2);
  CHECK(rep.returns.size() == 3);
  CHECK(rep.area_share.size() == 3);
  CHECK(rep.area_share[0] < rep.area_share[1]);
}

TEST_CASE("a statistic replaces the event mass and the binned map - events and experience stay the same") {
  ContinuousExperimentConfig c = small_config();
  c.radii = {0.1, 10.0};  // 10 covers the whole arena: share 1
  const ContinuousReport faithful = run_continuous_experiment(c);
  c.detector.statistic = ContinuousStatistic::margin;
  const ContinuousReport margin = run_continuous_experiment(c);
  c.min_visits = 1000000;  // no bin has that many evaluated states: the binned map is 0
  const ContinuousReport sparse = run_continuous_experiment(c);
  REQUIRE(margin.runs.size() == faithful.runs.size());
  for (std::size_t r = 0; r < margin.runs.size(); ++r) {
    CHECK(margin.runs[r].steps == faithful.runs[r].steps);
    CHECK(margin.runs[r].events.size() == faithful.runs[r].events.size());
    for (std::size_t k = 0; k < margin.runs[r].checkpoints.size(); ++k) {
      const CheckpointResult& cp = margin.runs[r].checkpoints[k];
      CHECK(cp.events == faithful.runs[r].checkpoints[k].events);
      const double share = cp.concentration[1].mass_share;
      if (!std::isnan(share)) CHECK(share == doctest::Approx(1.0));
      for (const double v : cp.binned) CHECK(v >= 0.0);
      for (const double v : sparse.runs[r].checkpoints[k].binned) CHECK(v == 0.0);
    }
  }
  c.min_visits = 0;
  CHECK_THROWS_AS(c.validate(), ConfigError);
}

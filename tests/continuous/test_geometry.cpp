// Continuous rooms: geometry, collisions, dynamics, validation and the episode loop.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "subgoal/continuous/continuous_rooms.hpp"
#include "subgoal/continuous/geometry.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

namespace {

// Expects a ConfigError whose parameter is `parameter` and whose message contains `text`.
template <class F>
void expect_config_error(F&& f, const std::string& parameter, const std::string& text) {
  try {
    f();
    FAIL("expected ConfigError(" << parameter << ")");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == parameter);
    CHECK_MESSAGE(std::string(e.what()).find(text) != std::string::npos, std::string(e.what()));
  }
}

}  // namespace

TEST_CASE("segment intersection covers crossings, touching and collinear overlap") {
  CHECK(segments_intersect({0, 0}, {1, 1}, {0, 1}, {1, 0}));              // proper crossing
  CHECK_FALSE(segments_intersect({0, 0}, {1, 0}, {0, 1}, {1, 1}));        // parallel, apart
  CHECK(segments_intersect({0, 0}, {1, 0}, {1, 0}, {1, 5}));              // touching an end point
  CHECK(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));              // collinear overlap
  CHECK_FALSE(segments_intersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));        // collinear, disjoint
  CHECK_FALSE(segments_intersect({0, 0}, {1, 0}, {0.5, 0.1}, {0.5, 1}));  // stops short
  CHECK(segments_intersect({0.5, 0.3}, {0.5, 0.3}, {0.5, 0}, {0.5, 1}));  // a point on a segment
}

TEST_CASE("segment against rectangle: through, inside, touching, missing") {
  const Rect r{1, 1, 2, 2};
  CHECK(segment_meets_rect({0, 1.5}, {3, 1.5}, r));  // passes through without an end inside
  CHECK(segment_meets_rect({1.5, 1.5}, {1.6, 1.6}, r));
  CHECK(segment_meets_rect({0, 1}, {0.5, 1}, Rect{0.5, 0, 1, 1}));  // touches a corner
  CHECK_FALSE(segment_meets_rect({0, 0}, {0.9, 0.9}, r));
  CHECK_FALSE(segment_meets_rect({0, 2.5}, {3, 2.5}, r));
  CHECK(r.contains({1, 2}));
  CHECK(r.distance_to({1.5, 1.5}) == 0.0);
  CHECK(r.distance_to({0, 1.5}) == doctest::Approx(1.0));
  CHECK(r.distance_to({3, 3}) == doctest::Approx(std::sqrt(2.0)));
  CHECK(r.overlaps(Rect{1.5, 1.5, 3, 3}));
  CHECK_FALSE(r.overlaps(Rect{2, 1, 3, 2}));  // shares an edge only
}

TEST_CASE("default two rooms: layout, blocked moves and the doorway") {
  const RoomsGeometry g = RoomsGeometry::two_rooms();
  CHECK_NOTHROW(g.validate(0.1));
  CHECK(g.width == 1.0);
  CHECK(g.height == 1.0);
  REQUIRE(g.starts.size() == 2);
  REQUIRE(g.doorways.size() == 1);
  // The wall at x = 0.5 blocks outside the doorway ...
  CHECK(g.blocked({0.45, 0.25}, {0.55, 0.25}));
  CHECK(g.blocked({0.55, 0.85}, {0.45, 0.85}));
  // ... and lets the agent through inside it.
  CHECK_FALSE(g.blocked({0.45, 0.45}, {0.55, 0.45}));
  CHECK_FALSE(g.blocked({0.55, 0.55}, {0.45, 0.55}));
  // The arena's edge blocks.
  CHECK(g.blocked({0.05, 0.05}, {-0.05, 0.05}));
  CHECK(g.blocked({0.95, 0.95}, {0.95, 1.05}));
  CHECK_FALSE(g.blocked({0.05, 0.05}, {0.15, 0.05}));
  CHECK(g.doorway_distance({0.5, 0.5}) == 0.0);
  CHECK(g.doorway_distance({0.25, 0.5}) == doctest::Approx(0.15));
}

TEST_CASE("rectangle walls block moves that would jump over them") {
  RoomsGeometry g = RoomsGeometry::two_rooms();
  g.wall_segments.clear();
  g.wall_rects = {Rect{0.49, 0.0, 0.51, 0.4}, Rect{0.49, 0.6, 0.51, 1.0}};  // thinner than a move
  CHECK_NOTHROW(g.validate(0.1));
  CHECK(g.blocked({0.45, 0.25}, {0.55, 0.25}));
  CHECK_FALSE(g.blocked({0.45, 0.45}, {0.55, 0.45}));
  CHECK_FALSE(g.is_free({0.5, 0.2}));
  CHECK(g.is_free({0.5, 0.5}));
}

TEST_CASE("steps: reward -1, wall bump -10 and stay, goal +10 and terminate") {
  ContinuousRoomsConfig cfg;
  cfg.slip = 0.0;
  const ContinuousRooms env(RoomsGeometry::two_rooms(), cfg);
  Rng rng(3);
  const ContinuousStep right = env.step({0.05, 0.05}, 3, rng);
  CHECK(right.next_state.x == doctest::Approx(0.15));
  CHECK(right.next_state.y == doctest::Approx(0.05));
  CHECK(right.reward == -1.0);
  CHECK_FALSE(right.terminated);
  CHECK_FALSE(right.bumped);
  const ContinuousStep up = env.step({0.05, 0.05}, 0, rng);
  CHECK(up.next_state.y == doctest::Approx(0.15));
  const ContinuousStep bump = env.step({0.05, 0.05}, 2, rng);  // left, into the arena's edge
  CHECK(bump.bumped);
  CHECK(bump.reward == -10.0);
  CHECK(bump.next_state == Vec2{0.05, 0.05});
  const ContinuousStep wall = env.step({0.45, 0.15}, 3, rng);  // right, into the wall
  CHECK(wall.bumped);
  CHECK(wall.next_state == Vec2{0.45, 0.15});
  const ContinuousStep goal = env.step({0.75, 0.15}, 3, rng);
  CHECK(goal.terminated);
  CHECK(goal.reward == 10.0);
  CHECK(env.is_terminal(goal.next_state));
}

TEST_CASE("slip follows the reference draw order: u = uniform() - u < p -> below4()") {
  ContinuousRoomsConfig cfg;
  cfg.slip = 0.5;
  const ContinuousRooms env(RoomsGeometry::two_rooms(), cfg);
  Rng rng(42);
  Rng mirror(42);
  int slipped = 0;
  const int n = 4000;
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const ContinuousStep s = env.step({0.25, 0.45}, 3, rng);
    const double u = mirror.uniform();
    const int expected = u < 0.5 ? mirror.below4() : 3;
    REQUIRE(s.direction == expected);
    if (u < 0.5) {
      ++slipped;
      ++counts[expected];
    }
  }
  CHECK(slipped > n / 2 - 150);
  CHECK(slipped < n / 2 + 150);
  for (const int c : counts) CHECK(c > slipped / 4 - 120);  // a uniformly random direction
}

TEST_CASE("reset draws one of the starts with below(k)") {
  const ContinuousRooms env;
  Rng rng(9);
  Rng mirror(9);
  bool seen[2] = {false, false};
  for (int i = 0; i < 50; ++i) {
    const Vec2 s = env.reset(rng);
    const int k = mirror.below(2);
    CHECK(s == env.geometry().starts[static_cast<std::size_t>(k)]);
    seen[k] = true;
  }
  CHECK(seen[0]);
  CHECK(seen[1]);
}

TEST_CASE("bad geometry is rejected with a clear message") {
  const RoomsGeometry base = RoomsGeometry::two_rooms();
  {
    RoomsGeometry g = base;
    g.width = 0.0;
    expect_config_error([&] { g.validate(0.1); }, "geometry.width", "must be in (0, 1e+06], got 0");
  }
  {
    RoomsGeometry g = base;
    g.height = -1.0;
    expect_config_error([&] { g.validate(0.1); }, "geometry.height", "must be in (0, 1e+06], got -1");
  }
  {
    RoomsGeometry g = base;
    g.wall_rects = {Rect{0.0, 0.0, 0.2, 0.2}};
    expect_config_error([&] { g.validate(0.1); }, "geometry.starts", "inside the wall rectangle");
  }
  {
    RoomsGeometry g = base;
    g.starts = {Vec2{0.5, 0.2}};
    expect_config_error([&] { g.validate(0.1); }, "geometry.starts", "on a wall segment");
  }
  {
    RoomsGeometry g = base;
    g.starts = {Vec2{1.5, 0.5}};
    expect_config_error([&] { g.validate(0.1); }, "geometry.starts", "outside the arena");
  }
  {
    RoomsGeometry g = base;
    g.wall_segments.push_back(Segment{{0.5, 0.4}, {0.5, 0.6}});  // closes the doorway
    expect_config_error([&] { g.validate(0.1); }, "geometry.goal", "unreachable");
  }
  {
    RoomsGeometry g = base;
    g.goal = Rect{0.8, 0.0, 1.2, 0.2};
    expect_config_error([&] { g.validate(0.1); }, "geometry.goal", "inside the arena");
  }
  {
    RoomsGeometry g = base;
    g.goal = Rect{0.8, 0.2, 1.0, 0.2};
    expect_config_error([&] { g.validate(0.1); }, "geometry.goal", "positive width and height");
  }
  {
    RoomsGeometry g = base;
    g.starts.clear();
    expect_config_error([&] { g.validate(0.1); }, "geometry.starts", "at least one");
  }
  expect_config_error([&] { base.validate(0.0); }, "step_length", "(0, ");
  expect_config_error([&] { base.validate(1.5); }, "step_length", "(0, ");
  ContinuousRoomsConfig bad;
  bad.slip = 1.5;
  expect_config_error([&] { ContinuousRooms(base, bad); }, "slip", "[0, 1]");
}

TEST_CASE("the goal is reached only through the doorway: a region cut off by walls is unreachable") {
  RoomsGeometry g = RoomsGeometry::two_rooms();
  g.wall_rects = {Rect{0.7, 0.2, 1.0, 0.3}, Rect{0.7, 0.0, 0.75, 0.2}};  // a box around the goal
  expect_config_error([&] { g.validate(0.1); }, "geometry.goal", "unreachable from start");
}

namespace {
// A learner that always moves right and records what the loop hands it.
struct RightMover {
  int begun = 0;
  int learned = 0;
  int ended = 0;
  ActionId last_next = 0;
  ContinuousTransition last{};
  void begin_episode(Vec2) { ++begun; }
  ActionId act(Vec2, Rng&) { return 3; }
  void learn(const ContinuousTransition& t, ActionId next) {
    ++learned;
    last = t;
    last_next = next;
  }
  void end_episode() { ++ended; }
};
struct Recorder {
  int begins = 0;
  int steps = 0;
  int ends = 0;
  int learned_at_step = -1;
  void on_episode_begin(Vec2, const RightMover&) { ++begins; }
  void on_step(const ContinuousTransition&, const RightMover& l) {
    ++steps;
    learned_at_step = l.learned;  // observers see the learner after its update
  }
  void on_episode_end(const EpisodeSummary&, const RightMover&) { ++ends; }
};
}  // namespace

TEST_CASE("episode loop: a time limit truncates (bootstrap), the goal terminates") {
  ContinuousRoomsConfig cfg;
  cfg.slip = 0.0;
  RoomsGeometry g = RoomsGeometry::two_rooms();
  g.starts = {Vec2{0.05, 0.05}};
  const ContinuousRooms env(g, cfg);
  Rng rng(1);
  RightMover learner;
  Recorder rec;
  // Moving right from (0.05, 0.05) hits the wall at x = 0.5 and stays: the cap ends the episode.
  const EpisodeSummary s = run_episode(env, learner, rng, 7, rec);
  CHECK(s.steps == 7);
  CHECK(s.truncated);
  CHECK_FALSE(s.terminated);
  CHECK(learner.last.truncated);
  CHECK_FALSE(learner.last.terminated);
  CHECK(learner.last_next == 3);  // a' is chosen at a truncation
  CHECK(rec.begins == 1);
  CHECK(rec.steps == 7);
  CHECK(rec.ends == 1);
  CHECK(rec.learned_at_step == 7);
  CHECK(s.total_reward == doctest::Approx(4 * -1.0 + 3 * -10.0));

  // From the bottom of the right room, moving right reaches the goal.
  g.starts = {Vec2{0.55, 0.05}};
  const ContinuousRooms env2(g, cfg);
  RightMover l2;
  const EpisodeSummary s2 = run_episode(env2, l2, rng, 100);
  CHECK(s2.terminated);
  CHECK_FALSE(s2.truncated);
  CHECK(s2.steps == 3);
  CHECK(l2.last.terminated);
  CHECK(l2.last_next == no_action);
  CHECK(s2.total_reward == doctest::Approx(-1.0 - 1.0 + 10.0));
}

TEST_CASE("every number of a geometry is bounded before any arithmetic: 1e300, -1e300, NaN and inf refused") {
  // Each entry writes one value into one numeric field of a valid geometry (two rooms plus one
  // wall rectangle) or its step; the huge values once overflowed the reachability lattice's casts.
  const double bad_values[] = {1e300, -1e300, std::nan(""), INFINITY, -INFINITY};
  const auto base = [] {
    RoomsGeometry g = RoomsGeometry::two_rooms();
    g.wall_rects = {Rect{0.7, 0.7, 0.75, 0.75}};
    return g;
  };
  REQUIRE_NOTHROW(base().validate(0.05));
  using Setter = void (*)(RoomsGeometry&, double, int);
  struct Case {
    const char* parameter;
    int coordinates;
    Setter set;
  };
  const Case cases[] = {
      {"geometry.width", 1, [](RoomsGeometry& g, double v, int) { g.width = v; }},
      {"geometry.height", 1, [](RoomsGeometry& g, double v, int) { g.height = v; }},
      {"geometry.wall_segments", 4,
       [](RoomsGeometry& g, double v, int k) {
         double* c[] = {&g.wall_segments[0].a.x, &g.wall_segments[0].a.y, &g.wall_segments[0].b.x,
                        &g.wall_segments[0].b.y};
         *c[k] = v;
       }},
      {"geometry.wall_rects", 4,
       [](RoomsGeometry& g, double v, int k) {
         double* c[] = {&g.wall_rects[0].x0, &g.wall_rects[0].y0, &g.wall_rects[0].x1, &g.wall_rects[0].y1};
         *c[k] = v;
       }},
      {"geometry.goal", 4,
       [](RoomsGeometry& g, double v, int k) {
         double* c[] = {&g.goal.x0, &g.goal.y0, &g.goal.x1, &g.goal.y1};
         *c[k] = v;
       }},
      {"geometry.starts", 2, [](RoomsGeometry& g, double v, int k) { (k == 0 ? g.starts[0].x : g.starts[0].y) = v; }},
      {"geometry.doorways", 4,
       [](RoomsGeometry& g, double v, int k) {
         double* c[] = {&g.doorways[0].x0, &g.doorways[0].y0, &g.doorways[0].x1, &g.doorways[0].y1};
         *c[k] = v;
       }},
  };
  int refused = 0;
  for (const Case& c : cases) {
    for (int k = 0; k < c.coordinates; ++k) {
      for (const double v : bad_values) {
        RoomsGeometry g = base();
        c.set(g, v, k);
        CAPTURE(c.parameter);
        CAPTURE(k);
        CAPTURE(v);
        expect_config_error([&] { g.validate(0.05); }, c.parameter, "");
        ++refused;
      }
    }
  }
  CHECK(refused == 5 * (1 + 1 + 4 + 4 + 4 + 2 + 4));
  for (const double v : bad_values) {
    CAPTURE(v);
    expect_config_error([&] { base().validate(v); }, "step_length", "must be in (0, min(width, height))");
  }
  // The fuzz finding itself (tests/fuzz/corpus/geometry/huge-height.json): a height of 7.8e42.
  RoomsGeometry tall = base();
  tall.height = 7.777777777777778e42;
  expect_config_error([&] { tall.validate(0.05); }, "geometry.height", "must be in (0, 1e+06], got 7.77778e+42");
  // Within the bounds, a lattice too large is refused by counting in doubles first.
  RoomsGeometry wide = base();
  wide.width = 1e6;
  wide.height = 1e6;
  expect_config_error([&] { wide.validate(0.05); }, "step_length", "more than 4 million reachable lattice points");
}

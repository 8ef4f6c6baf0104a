// The downstream comparison: its metrics by hand, the optimal path length from the model,
// transfer tasks, determinism across thread counts.
#include <cmath>

#include <doctest/doctest.h>

#include "../options/fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/core_sources.hpp"
#include "subgoal/error.hpp"
#include "subgoal/study/downstream.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;

TEST_CASE("area under the curve and episodes to near-optimal, by hand") {
  const std::vector<double> steps = {30, 20, 12, 11, 10, 13};
  CHECK(area_under_curve(steps) == doctest::Approx(16.0));
  CHECK(std::isnan(area_under_curve({})));
  // optimal 10, 10%: the 2-episode window means are 25, 16, 11.5, 10.5 (<= 11 first at episode 5).
  CHECK(episodes_to_near_optimal(steps, 10.0, 0.1, 2) == 5);
  CHECK(episodes_to_near_optimal(steps, 10.0, 0.1, 1) == 4);
  CHECK(episodes_to_near_optimal(steps, 10.0, 0.2, 1) == 3);
  CHECK_FALSE(episodes_to_near_optimal(steps, 5.0, 0.1, 1).has_value());
  CHECK_FALSE(episodes_to_near_optimal(steps, 10.0, 0.1, 7).has_value());
}

TEST_CASE("optimal expected steps: the corridor, and one step against slips") {
  CHECK(optimal_expected_steps(deterministic_corridor()) == doctest::Approx(4.0));
  // S next to G: "right" reaches G with probability 1 - 3p/4 and otherwise stays (a wall or the
  // left wall): T = 1 / (1 - 3p/4).
  const GridMap tiny = GridMap::parse("name tiny\n####\n#SG#\n####\n", "<tiny>");
  GridWorldConfig config;
  config.slip = 0.33;
  CHECK(optimal_expected_steps(GridWorld(tiny, config)) == doctest::Approx(1.0 / (1.0 - 0.75 * 0.33)).epsilon(1e-9));
  // Four rooms without slips: the shortest path from (1,1) to (11,11) has 20 steps.
  config.slip = 0.0;
  CHECK(optimal_expected_steps(GridWorld(load_benchmark_room("four-rooms"), config)) == doctest::Approx(20.0));
}

TEST_CASE("default transfer goals: the top-right and bottom-left corners, then the centre") {
  const GridMap map = load_benchmark_room("four-rooms");
  const auto goals = default_transfer_goals(map, 3);
  REQUIRE(goals.size() == 3);
  CHECK(goals[0] == Cell{1, 11});
  CHECK(goals[1] == Cell{11, 1});
  CHECK(goals[2] == Cell{6, 7});  // the centre (6,6) is a wall; (6,7) is next to it
  CHECK(default_transfer_goals(map, 0).empty());
  CHECK_THROWS_AS(default_transfer_goals(map, 4), ConfigError);
}

namespace {
DownstreamConfig small_config() {
  DownstreamConfig c;
  c.sources = {};
  c.runs = 3;
  c.episodes = 12;
  c.detection.episodes = 5;
  c.transfer_tasks = 1;
  c.near_optimal_window = 3;
  c.learners = {LearnerKind::intra_option_sarsa, LearnerKind::smdp_q_learning};
  return c;
}
}  // namespace

TEST_CASE("the downstream comparison is laid out by task, configuration and learner") {
  SourceRegistry registry;
  register_core_sources(registry);
  DownstreamConfig config = small_config();
  config.sources = {"free-energy"};
  const DownstreamResult r = run_downstream(load_benchmark_room("two-rooms"), registry, config);
  REQUIRE(r.tasks.size() == 2);
  CHECK(r.tasks[0].name == "detection");
  CHECK_FALSE(r.tasks[0].transfer);
  CHECK(r.tasks[1].name == "transfer-r1c11");
  CHECK(r.tasks[1].goal == Cell{1, 11});
  CHECK(r.configurations == std::vector<std::string>{"primitives", "free-energy", "ground-truth"});
  REQUIRE(r.results.size() == 2 * 3 * 2);
  CHECK(r.detected.size() == 3);
  const ConfigurationResult* gt = r.find(1, "ground-truth", LearnerKind::smdp_q_learning);
  REQUIRE(gt != nullptr);
  CHECK(gt->steps.size() == 3);
  CHECK(gt->steps[0].size() == 12);
  CAPTURE(gt->options_built);
  // The doorway, when the 5-episode detection run reached it (the initiation set comes from the
  // observed graph).
  for (int built : gt->options_built) CHECK(built <= 1);
  CHECK(gt->curve.size() == 12);
  CHECK(gt->curve[0].n == 3);
  CHECK(r.find(0, "primitives", LearnerKind::intra_option_sarsa)->options_built == std::vector<int>{0, 0, 0});
  CHECK(r.find(0, "nothing", LearnerKind::intra_option_sarsa) == nullptr);
  for (const ConfigurationResult& c : r.results)
    for (const auto& run : c.steps)
      for (double s : run) CHECK((s >= 1 && s <= 100));
}

TEST_CASE("the downstream comparison does not depend on the thread count") {
  SourceRegistry registry;
  register_core_sources(registry);
  DownstreamConfig config = small_config();
  config.sources = {"free-energy"};
  const GridMap map = load_benchmark_room("two-rooms");
  DownstreamResult one, two;
  long long last_done = 0, last_total = 0;
  config.threads = 1;
  one = run_downstream(map, registry, config, [&](long long done, long long total) {
    CHECK(done > last_done);
    last_done = done;
    last_total = total;
  });
  CHECK(last_done == last_total);
  CHECK(last_total == 3 * 5 + 12 * 3 * 12);
  config.threads = 2;
  two = run_downstream(map, registry, config);
  REQUIRE(one.results.size() == two.results.size());
  for (std::size_t i = 0; i < one.results.size(); ++i) CHECK(one.results[i].steps == two.results[i].steps);
  CHECK(one.detected == two.detected);
}

TEST_CASE("bad downstream configurations name the parameter") {
  SourceRegistry registry;
  register_core_sources(registry);
  const GridMap map = load_benchmark_room("two-rooms");
  auto fails_on = [&](DownstreamConfig c, const std::string& parameter) {
    try {
      run_downstream(map, registry, c);
      FAIL("no exception for ", parameter);
    } catch (const ConfigError& e) {
      CHECK(e.parameter() == parameter);
    }
  };
  DownstreamConfig c = small_config();
  c.runs = 0;
  fails_on(c, "runs");
  c = small_config();
  c.sources = {"no-such-source"};
  fails_on(c, "source");
  c = small_config();
  c.sources = {"ground-truth"};
  fails_on(c, "source");
  c = small_config();
  c.transfer_goals = {Cell{0, 0}};
  fails_on(c, "goal");
  c = small_config();
  c.transfer_goals = {Cell{10, 11}};
  fails_on(c, "transfer-goals");
  c = small_config();
  c.near_optimal_window = 13;
  fails_on(c, "near-optimal-window");
  c = small_config();
  c.learners.clear();
  fails_on(c, "learner");
}

// ---------------------------------------------------------------------------------------------
// Behaviour, measured with fixed seeds (docs/downstream-results.md reports the full runs).

TEST_SUITE("slow") {
  TEST_CASE("sparse reward: ground-truth hallway options learn a four-rooms transfer task faster than primitives") {
    SourceRegistry registry;
    register_core_sources(registry);
    DownstreamConfig c;
    c.sources = {"free-energy"};
    c.runs = 10;
    c.episodes = 100;
    c.detection_task = false;
    c.transfer_goals = {Cell{8, 9}};  // next to the east hallway, two rooms from the start
    c.world.step_reward = 0.0;        // Sutton, Precup & Singh (1999): 0 per step, +1 at the goal
    c.world.goal_reward = 1.0;
    c.world.wall_reward = 0.0;
    c.learner.sarsa.discount = 0.9;
    c.learner.sarsa.schedule = Schedule{0.1, 0.0, 0.0, 0.125, 0.0};
    const DownstreamResult r = run_downstream(load_benchmark_room("four-rooms"), registry, c);
    const Interval primitives = r.find(0, "primitives", LearnerKind::intra_option_sarsa)->area;
    const Interval truth = r.find(0, "ground-truth", LearnerKind::intra_option_sarsa)->area;
    const Interval fe = r.find(0, "free-energy", LearnerKind::intra_option_sarsa)->area;
    MESSAGE("steps/episode: primitives ", primitives.mean, ", ground truth ", truth.mean, ", free-energy ", fe.mean);
    CHECK(truth.hi < primitives.lo);  // the 95% intervals do not overlap
    // Measured, not assumed: the free-energy subgoals of 50-episode runs cluster in the first rooms,
    // and their region options pull the agent back there; they slow learning down.
    CHECK(fe.mean > primitives.mean);
  }

  TEST_CASE(
      "dense reward and optimistic learner (the earlier defaults): ground-truth options do not speed up the corner "
      "transfer tasks") {
    SourceRegistry registry;
    register_core_sources(registry);
    DownstreamConfig c;
    c.learner.sarsa.discount = 0.99;  // gamma 0.99 and Q = 0 under -1 per step: optimism directs exploration
    c.initial_values = InitialValues::given;
    c.learner.sarsa.initial_q = 0.0;
    c.runs = 10;
    c.episodes = 200;
    c.detection_task = false;
    const DownstreamResult r = run_downstream(load_benchmark_room("four-rooms"), registry, c);
    REQUIRE(r.tasks.size() == 2);
    for (std::size_t task = 0; task < 2; ++task) {
      const Interval primitives = r.find(task, "primitives", LearnerKind::intra_option_sarsa)->area;
      const Interval truth = r.find(task, "ground-truth", LearnerKind::intra_option_sarsa)->area;
      MESSAGE(r.tasks[task].name, ": primitives ", primitives.mean, ", ground truth ", truth.mean);
      CHECK(truth.mean > primitives.mean);
    }
  }
}

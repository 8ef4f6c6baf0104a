// The named downstream task families: the 1999 rooms benchmark's settings, the goal sweep's cells
// and its summary (by hand), and, in the slow suite, the 1999 benchmark's result.
#include <algorithm>
#include <cmath>

#include <doctest/doctest.h>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/core_sources.hpp"
#include "subgoal/error.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/source.hpp"
#include "subgoal/study/benchmarks.hpp"

using namespace subgoal;
using namespace subgoal::options;

TEST_CASE("sutton-1999: the slip gives the paper's 2/3 intended move and 1/9 for each other move") {
  const GridMap map = load_benchmark_room("four-rooms");
  GridWorldConfig config;
  config.slip = sutton_1999_slip;
  const GridWorld env(map, config);
  // (2,3) in the top-left room: no wall next to it, every move lands on a different cell.
  const StateId s = *map.state_at(Cell{2, 3});
  for (ActionId a = 0; a < 4; ++a) {
    const std::vector<Outcome> outcomes = env.outcomes(s, a);
    REQUIRE(outcomes.size() == 4);  // four distinct cells
    int intended = 0, others = 0;
    for (const Outcome& o : outcomes) {
      intended += std::abs(o.probability - 2.0 / 3.0) < 1e-12 ? 1 : 0;
      others += std::abs(o.probability - 1.0 / 9.0) < 1e-12 ? 1 : 0;
    }
    CHECK(intended == 1);
    CHECK(others == 3);
  }
}

TEST_CASE("sutton-1999: the configuration is the paper's task on four-rooms") {
  const DownstreamConfig c = sutton_1999_config();
  CHECK_NOTHROW(c.validate());
  CHECK(c.world.step_reward == 0.0);
  CHECK(c.world.goal_reward == 1.0);
  CHECK(c.learner.sarsa.discount == 0.9);
  CHECK(c.learner.sarsa.schedule.learning_rate0 == 0.125);
  CHECK(c.learner.sarsa.schedule.epsilon0 == 0.1);
  CHECK(c.runs == 30);
  const GridMap map = load_benchmark_room("four-rooms");
  // G1 is a ground-truth hallway, G2 a room cell that is not one.
  bool g1_hallway = false, g2_hallway = false;
  for (const auto& group : map.bottleneck_groups())
    for (StateId s : group) {
      g1_hallway = g1_hallway || map.cell(s) == sutton_1999_hallway_goal;
      g2_hallway = g2_hallway || map.cell(s) == sutton_1999_room_goal;
    }
  CHECK(g1_hallway);
  CHECK_FALSE(g2_hallway);
  CHECK(map.state_at(sutton_1999_room_goal).has_value());
}

TEST_CASE("goal sweep cells: every free cell but start and goal, or a seeded sample of them") {
  const GridMap map = load_benchmark_room("four-rooms");
  const std::vector<Cell> all = goal_sweep_goals(map, 0, 1);
  CHECK(all.size() == static_cast<std::size_t>(map.num_states() - 2));  // 104 - start - goal
  CHECK(std::find(all.begin(), all.end(), map.cell(map.start())) == all.end());
  CHECK(std::find(all.begin(), all.end(), map.cell(map.goal())) == all.end());
  CHECK(goal_sweep_goals(map, 500, 1) == all);  // more than there are: all of them
  const std::vector<Cell> sample = goal_sweep_goals(map, 12, 7);
  REQUIRE(sample.size() == 12);
  CHECK(goal_sweep_goals(map, 12, 7) == sample);  // same seed, same cells
  CHECK(goal_sweep_goals(map, 12, 8) != sample);
  for (std::size_t i = 0; i < sample.size(); ++i) {
    CHECK(std::find(all.begin(), all.end(), sample[i]) != all.end());
    if (i > 0) CHECK(*map.state_at(sample[i - 1]) < *map.state_at(sample[i]));  // id order, distinct
  }
  CHECK_THROWS_AS(goal_sweep_goals(map, -1, 1), ConfigError);
}

namespace {

ConfigurationResult cell(std::size_t task, const std::string& from, double mean, double lo, double hi) {
  ConfigurationResult r;
  r.task = task;
  r.options_from = from;
  r.learner = LearnerKind::smdp_q_learning;
  r.area = Interval{mean, lo, hi, 10};
  return r;
}

}  // namespace

TEST_CASE("goal sweep summary by hand: beat, Wilson share, median ratio") {
  CHECK(options_beat_primitives(Interval{10, 8, 12, 5}, Interval{20, 13, 27, 5}));
  CHECK_FALSE(options_beat_primitives(Interval{10, 8, 13, 5}, Interval{20, 13, 27, 5}));  // touching: no
  CHECK_FALSE(options_beat_primitives(Interval{10, NAN, NAN, 1}, Interval{20, 13, 27, 1}));
  DownstreamResult r;
  r.configurations = {"primitives", "ground-truth"};
  r.tasks.resize(3);
  r.results = {cell(0, "primitives", 100, 90, 110), cell(0, "ground-truth", 50, 40, 60),      // beat, ratio 0.5
               cell(1, "primitives", 100, 90, 110), cell(1, "ground-truth", 80, 60, 95),      // overlap, 0.8
               cell(2, "primitives", 100, 90, 110), cell(2, "ground-truth", 200, 150, 250)};  // slower, 2
  const LearnerKind learners[1] = {LearnerKind::smdp_q_learning};
  const std::vector<GoalSweepRow> rows = summarize_goal_sweep(r, learners);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].options_from == "ground-truth");
  CHECK(rows[0].goals == 3);
  CHECK(rows[0].beats == 1);
  CHECK(rows[0].share.mean == doctest::Approx(1.0 / 3.0));
  // Wilson 95%, 1 of 3: (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), z = 1.959964.
  const double z = 1.959963984540054, n = 3, p = 1.0 / 3.0;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
  CHECK(rows[0].share.lo == doctest::Approx(centre - half).epsilon(1e-6));
  CHECK(rows[0].share.hi == doctest::Approx(centre + half).epsilon(1e-6));
  CHECK(rows[0].median_ratio == doctest::Approx(0.8));
  CHECK(rows[0].ratio == std::vector<double>{0.5, 0.8, 2.0});
  // Geometric mean (0.5 * 0.8 * 2)^(1/3) = 0.8^(1/3); interval exp(mean ln +- t(0.975; 2) s / sqrt 3).
  const double logs[3] = {std::log(0.5), std::log(0.8), std::log(2.0)};
  const double mean_log = (logs[0] + logs[1] + logs[2]) / 3;
  double ss = 0;
  for (double l : logs) ss += (l - mean_log) * (l - mean_log);
  const double half_log = 4.302652729911275 * std::sqrt(ss / 2) / std::sqrt(3.0);
  CHECK(rows[0].geomean_ratio.mean == doctest::Approx(std::cbrt(0.8)));
  CHECK(rows[0].geomean_ratio.lo == doctest::Approx(std::exp(mean_log - half_log)));
  CHECK(rows[0].geomean_ratio.hi == doctest::Approx(std::exp(mean_log + half_log)));
  CHECK(rows[0].geomean_ratio.n == 3);
  r.configurations = {"ground-truth"};
  CHECK_THROWS_AS(summarize_goal_sweep(r, learners), Error);
}

TEST_CASE("pessimistic initial values: the return of never reaching the goal, a fixed point of the backup") {
  GridWorldConfig world;  // -1 per step
  const double v = pessimistic_initial_q(world, 0.9);
  CHECK(v == doctest::Approx(-10.0).epsilon(1e-14));
  CHECK(world.step_reward + 0.9 * v == v);  // bit for bit: a visited action stays tied with the untried ones
  for (double discount : {0.0, 0.5, 0.95, 0.99, 0.999}) {
    const double w = pessimistic_initial_q(world, discount);
    CAPTURE(discount);
    CHECK(w == doctest::Approx(-1.0 / (1.0 - discount)).epsilon(1e-12));
    CHECK(world.step_reward + discount * w == w);
  }
  world.step_reward = 0.0;  // the 1999 rewards: zero, whatever the discount
  CHECK(pessimistic_initial_q(world, 1.0) == 0.0);
  world.step_reward = -1.0;
  CHECK_THROWS_AS(pessimistic_initial_q(world, 1.0), ConfigError);  // infinite
  CHECK_THROWS_AS(pessimistic_initial_q(world, 1.5), ConfigError);
  CHECK_THROWS_AS(pessimistic_initial_q(world, std::nan("")), ConfigError);
  // The library's default training learner uses it for the default world.
  const OptionLearnerConfig defaults = default_training_learner();
  CHECK(defaults.sarsa.discount == 0.9);
  CHECK(defaults.sarsa.initial_q == pessimistic_initial_q(GridWorldConfig{}, 0.9));
  // A downstream configuration applies the rule to its own world and gamma.
  DownstreamConfig c;
  CHECK(c.initial_values == InitialValues::pessimistic);
  c.world.step_reward = -2.0;
  c.learner.sarsa.discount = 0.5;
  CHECK(c.initial_q() == -4.0);
  c.world.step_reward = 0.0;
  CHECK(c.initial_q() == 0.0);
  c.initial_values = InitialValues::given;
  c.learner.sarsa.initial_q = 3.0;
  CHECK(c.initial_q() == 3.0);
  CHECK(sutton_1999_config().initial_values == InitialValues::given);
  CHECK(sutton_1999_config().initial_q() == 0.0);
}

TEST_CASE("default training setting: ground-truth options beat primitives on four-rooms' default tasks (10 runs)") {
  SourceRegistry registry;
  register_core_sources(registry);
  DownstreamConfig c;  // the defaults of `subgoal train`: detection task + 2 transfer goals
  const DownstreamResult r = run_downstream(load_benchmark_room("four-rooms"), registry, c);
  REQUIRE(r.tasks.size() == 3);
  const std::vector<GoalSweepRow> rows = summarize_goal_sweep(r, c.learners);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].options_from == "ground-truth");
  MESSAGE("ground truth faster at ", rows[0].beats, " of 3 tasks, geometric mean ratio ", rows[0].geomean_ratio.mean);
  CHECK(rows[0].beats >= 2);  // non-overlapping 95% intervals at two of the three tasks
  for (double ratio : rows[0].ratio) CHECK(ratio < 1.0);
}

TEST_CASE("training regimes: the settings third-party agents ship with, by name") {
  CHECK(training_regime_names().size() == 4);
  DownstreamConfig c;
  apply_training_regime(c, parse_training_regime("goal-only"));
  CHECK(c.world.step_reward == 0.0);
  CHECK(c.world.wall_reward == 0.0);
  CHECK(c.world.goal_reward == 1.0);
  CHECK(c.learner.sarsa.discount == 0.99);
  CHECK(c.initial_q() == 0.0);
  CHECK(c.learner.sarsa.schedule.epsilon(0) == 0.1);
  CHECK(c.learner.sarsa.schedule.epsilon(500) == 0.1);  // constant
  CHECK(c.learner.sarsa.schedule.learning_rate(10000) == 0.1);
  apply_training_regime(c, parse_training_regime("step-cost"));
  CHECK(c.world.step_reward == -1.0);
  CHECK(c.world.goal_reward == 0.0);
  CHECK(c.initial_q() == 0.0);  // Q = 0 is optimistic under a step cost, as third-party agents start
  apply_training_regime(c, parse_training_regime("default"));
  CHECK(c.world.step_reward == DownstreamConfig{}.world.step_reward);
  CHECK(c.initial_q() == DownstreamConfig{}.initial_q());
  apply_training_regime(c, parse_training_regime("sutton-1999"));
  CHECK(c.learner.sarsa.schedule.learning_rate0 == 0.125);
  CHECK(c.world.slip == DownstreamConfig{}.world.slip);  // a regime leaves the slip alone
  CHECK_THROWS_AS(parse_training_regime("sparse"), ConfigError);
}

TEST_CASE("expected steps of the explored optimal policy, by hand on the corridor") {
  // 0 S 1 2 3 4 G, no slip. Greedy: right, 4 steps. Uniform (epsilon 1): at 0 three of four moves
  // stay, inside two of four; T0 = 4 + T1, Ti = 2 + (T(i-1) + T(i+1)) / 2, T4 = 0 give T0 = 40.
  GridWorldConfig deterministic;
  deterministic.slip = 0.0;
  const GridWorld env(GridMap::parse("name corridor\n#######\n#S...G#\n#######\n", "<corridor>"), deterministic);
  CHECK(epsilon_greedy_expected_steps(env, 0.0) == doctest::Approx(4.0));
  CHECK(optimal_expected_steps(env) == doctest::Approx(4.0));
  CHECK(epsilon_greedy_expected_steps(env, 1.0) == doctest::Approx(40.0));
  const double some = epsilon_greedy_expected_steps(env, 0.1);
  CHECK(some > 4.0);
  CHECK(some < epsilon_greedy_expected_steps(env, 0.2));
  CHECK_THROWS_AS(epsilon_greedy_expected_steps(env, 1.5), ConfigError);
}

TEST_CASE("unconverged learners: last-window mean above the multiple of the converged steps, by hand") {
  DownstreamResult r;
  // Optimal 8 and 15 steps; 10 and 20 with the final episode's exploration (the reference).
  r.tasks = {{"a", {1, 1}, false, 8.0, 10.0}, {"b", {1, 2}, true, 15.0, 20.0}};
  const auto result = [](std::size_t task, const char* from, double final_mean) {
    ConfigurationResult c;
    c.task = task;
    c.options_from = from;
    c.learner = LearnerKind::smdp_q_learning;
    c.final_steps = Interval{final_mean, final_mean, final_mean};
    return c;
  };
  r.results = {result(0, "primitives", 16.0), result(0, "ground-truth", 14.0), result(1, "primitives", 29.0),
               result(1, "ground-truth", 31.0)};
  DownstreamConfig config;  // multiple 1.5: limits 15 and 30
  const std::vector<Unconverged> u = unconverged(r, config);
  REQUIRE(u.size() == 2);
  CHECK(u[0].options_from == "primitives");
  CHECK(u[0].tasks == 1);
  CHECK(u[0].of_tasks == 2);
  CHECK(u[0].worst == 0);
  CHECK(u[0].worst_final == 16.0);
  CHECK(u[1].options_from == "ground-truth");
  CHECK(u[1].worst == 1);
  config.convergence_multiple = 2.0;
  CHECK(unconverged(r, config).empty());
  config.convergence_multiple = 0.5;
  CHECK_THROWS_AS(config.validate(), ConfigError);
}

TEST_SUITE("slow") {
  TEST_CASE("goal-only reward: task-independent hallway options near their hallways beat primitives on average") {
    // The regime third-party tabular agents ship with (0 per step, +1 at the goal, Q = 0, gamma
    // 0.99, epsilon 0.1): every goal of four-rooms, 10 runs; options offered only at the 6 states
    // nearest each hallway (docs/when-options-help.md). Both learners: the geometric-mean ratio's
    // whole 95% interval below 1.
    SourceRegistry registry;
    register_core_sources(registry);
    const GridMap map = load_benchmark_room("four-rooms");
    DownstreamConfig c;
    apply_training_regime(c, TrainingRegime::goal_only);
    c.learners = {LearnerKind::smdp_q_learning, LearnerKind::intra_option_q_learning};
    c.policy = PolicyMode::task_independent;
    c.build.initiation = InitiationKind::nearest;
    c.build.nearest_k = 6;
    c.transfer_goals = goal_sweep_goals(map, 0, c.seed);
    const DownstreamResult r = run_downstream(map, registry, c);
    const std::vector<GoalSweepRow> rows = summarize_goal_sweep(r, c.learners);
    REQUIRE(rows.size() == 2);
    for (const GoalSweepRow& row : rows) {
      MESSAGE(learner_name(row.learner), ": geometric-mean ratio ", row.geomean_ratio.mean, " [", row.geomean_ratio.lo,
              ", ", row.geomean_ratio.hi, "] over ", row.goals, " goals");
      CHECK(row.geomean_ratio.hi < 1.0);
    }
  }
  TEST_CASE("the paper's eight options beat primitives at G1 and G2 over the run and its last 50 episodes") {
    // 100 runs x 1000 episodes, so that primitives have converged (their last 50 episodes are
    // within 1.3x of the optimum); SMDP Q-learning uses the options as actions, intra-option
    // Q-learning interrupts them (docs/sutton-1999.md).
    SourceRegistry registry;
    register_core_sources(registry);
    DownstreamConfig c = sutton_1999_config();
    REQUIRE(c.build.initiation == InitiationKind::room);
    REQUIRE(c.policy == PolicyMode::task_independent);
    c.runs = 100;
    c.episodes = 1000;
    for (const bool interrupt : {false, true}) {
      const LearnerKind kind = interrupt ? LearnerKind::intra_option_q_learning : LearnerKind::smdp_q_learning;
      c.learners = {kind};
      c.learner.interrupt = interrupt;
      const DownstreamResult r = run_downstream(load_benchmark_room("four-rooms"), registry, c);
      for (std::size_t task = 0; task < 2; ++task) {
        const ConfigurationResult& primitives = *r.find(task, "primitives", kind);
        const ConfigurationResult& hallways = *r.find(task, "ground-truth", kind);
        CHECK(hallways.options_built.front() == 8);
        const auto last = [](const ConfigurationResult& x) {
          std::vector<double> means;
          for (const std::vector<double>& run : x.steps)
            means.push_back(area_under_curve(std::span<const double>(run).last(50)));
          return mean_interval(means);
        };
        const Interval p_last = last(primitives), h_last = last(hallways);
        MESSAGE(r.tasks[task].name, " ", learner_name(kind), ": all ", hallways.area.mean, " vs ", primitives.area.mean,
                "; last 50 ", h_last.mean, " [", h_last.lo, ", ", h_last.hi, "] vs ", p_last.mean, " [", p_last.lo,
                ", ", p_last.hi, "]");
        CHECK(options_beat_primitives(hallways.area, primitives.area));
        CHECK(options_beat_primitives(h_last, p_last));
      }
    }
  }

  TEST_CASE("default training setting: ground-truth options beat primitives on average over every goal (goal sweep)") {
    SourceRegistry registry;
    register_core_sources(registry);
    const GridMap map = load_benchmark_room("four-rooms");
    DownstreamConfig c;
    c.detection_task = true;
    c.transfer_goals = goal_sweep_goals(map, 0, c.seed);
    const DownstreamResult r = run_downstream(map, registry, c);
    const std::vector<GoalSweepRow> rows = summarize_goal_sweep(r, c.learners);
    REQUIRE(rows.size() == 1);
    MESSAGE("ground truth beats primitives at ", rows[0].beats, " of ", rows[0].goals, " goals, geometric mean ratio ",
            rows[0].geomean_ratio.mean, " [", rows[0].geomean_ratio.lo, ", ", rows[0].geomean_ratio.hi, "]");
    CHECK(rows[0].share.mean >= 0.4);       // the bar of the 1999 construction
    CHECK(rows[0].geomean_ratio.hi < 1.0);  // faster on average, the whole interval below 1
  }
  TEST_CASE("sutton-1999 benchmark: hallway options learn G1 and G2 faster than primitives (30 runs)") {
    SourceRegistry registry;
    register_core_sources(registry);
    const DownstreamConfig c = sutton_1999_config();
    const DownstreamResult r = run_downstream(load_benchmark_room("four-rooms"), registry, c);
    REQUIRE(r.tasks.size() == 2);
    for (std::size_t task = 0; task < 2; ++task)
      for (LearnerKind kind : c.learners) {
        const Interval primitives = r.find(task, "primitives", kind)->area;
        const Interval hallways = r.find(task, "ground-truth", kind)->area;
        MESSAGE(r.tasks[task].name, " ", learner_name(kind), ": primitives ", primitives.mean, " [", primitives.lo,
                ", ", primitives.hi, "], hallway options ", hallways.mean, " [", hallways.lo, ", ", hallways.hi, "]");
        CHECK(options_beat_primitives(hallways, primitives));  // non-overlapping 95% intervals
      }
  }
}

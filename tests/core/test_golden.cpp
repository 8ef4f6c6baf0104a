// Golden replay: with the reference random stream of docs/specification.md, the library reproduces the
// independent implementation's run in tests/golden exactly (per-episode subgoals and Otsu
// thresholds, the final model-change map, the tables) and evaluates the golden tables to the
// stated tolerances.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/io.hpp"

using namespace subgoal;
using nlohmann::json;

namespace {

json load_golden(const std::string& name) {
  return json::parse(read_file(std::string(SUBGOAL_GOLDEN_DIR) + "/" + name));
}

struct Replay {
  std::shared_ptr<const GridMap> map;
  std::unique_ptr<GridWorld> env;
  std::unique_ptr<Sarsa> learner;
  std::unique_ptr<FreeEnergySource> source;
  std::vector<EpisodeRecord> history;
};

Replay replay(const std::string& preset) {
  Replay r;
  r.map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms-v1"));
  r.env = std::make_unique<GridWorld>(r.map, GridWorldConfig{});
  SarsaConfig sarsa;
  sarsa.schedule = Schedule::preset(preset);
  r.learner = std::make_unique<Sarsa>(r.env->num_states(), r.env->num_actions(), sarsa);
  r.source = std::make_unique<FreeEnergySource>(SourceContext{r.map, r.env->num_actions(), 1});
  Rng rng(1);
  SubgoalSource* sources[] = {r.source.get()};
  DetectionRunConfig config;
  config.episodes = 50;
  r.history = run_detection(*r.env, *r.learner, sources, config, rng);
  return r;
}

void check_history(const std::string& tag, const std::string& preset) {
  const json golden = load_golden("two_rooms_seed1_" + tag + "_history.json");
  const Replay r = replay(preset);
  const auto& episodes = golden["history"];
  REQUIRE(episodes.size() == r.history.size());
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    CAPTURE(e);
    const auto& g = episodes[e];
    const EpisodeRecord& mine = r.history[e];
    CHECK(mine.summary.steps == g["steps"].get<int>());
    CHECK(mine.summary.total_reward == g["return"].get<double>());
    CHECK(mine.summary.terminated == g["reached_goal"].get<bool>());
    CHECK(mine.epsilon == doctest::Approx(g["eps"].get<double>()).epsilon(1e-15));
    const auto& threshold = mine.sources[0].threshold;
    if (g["otsu_threshold"].is_null()) {
      CHECK_FALSE(threshold.has_value());
    } else {
      REQUIRE(threshold.has_value());
      CHECK(*threshold == g["otsu_threshold"].get<double>());
    }
    std::vector<std::pair<int, int>> expected, actual;
    for (const auto& cell : g["subgoals"]) expected.emplace_back(cell[0].get<int>(), cell[1].get<int>());
    for (StateId s : mine.sources[0].subgoals) actual.emplace_back(r.map->cell(s).row, r.map->cell(s).col);
    CHECK(actual == expected);
  }
  const auto& mc = golden["mc"];
  REQUIRE(mc.size() == static_cast<std::size_t>(r.map->num_states()));
  for (StateId s = 0; s < r.map->num_states(); ++s) {
    CAPTURE(s);
    CHECK(r.source->model_changes()[s] == mc[s].get<double>());
    CHECK(r.map->cell(s).row == golden["coords"][s][0].get<int>());
    CHECK(r.map->cell(s).col == golden["coords"][s][1].get<int>());
  }
  // The tables after episode 50 (same arithmetic in the same order: exact).
  const json tables = load_golden("two_rooms_seed1_" + tag + "_ep50_tables.json");
  for (StateId s = 0; s < r.map->num_states(); ++s)
    for (ActionId a = 0; a < 4; ++a) {
      CAPTURE(s);
      CAPTURE(a);
      const ActionStats& st = r.source->stats(s, a);
      CHECK(st.n == tables["n"][s][a].get<double>());
      CHECK(st.s1 == doctest::Approx(tables["S1"][s][a].get<double>()).epsilon(1e-12));
      CHECK(st.s2 == doctest::Approx(tables["S2"][s][a].get<double>()).epsilon(1e-12));
      CHECK(r.learner->q(s, a) == doctest::Approx(tables["Q"][s][a].get<double>()).epsilon(1e-12));
    }
}

void check_evaluation(const std::string& tag) {
  const json tables = load_golden("two_rooms_seed1_" + tag + "_ep50_tables.json");
  const json eval = load_golden("two_rooms_seed1_" + tag + "_ep50_eval.json");
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms-v1"));
  FreeEnergyConfig config;
  config.alpha = tables["alpha"].get<double>();
  config.beta = tables["beta"].get<double>();
  config.nu = tables["nu"].get<double>();
  config.aggregation_radius = tables["L"].get<double>();
  const FreeEnergySource geometry(SourceContext{map, 4, 0}, config);
  const double epsilon = tables["epsilon"].get<double>();
  const int n = map->num_states();
  std::vector<ActionStats> stats(static_cast<std::size_t>(n * 4));
  for (StateId s = 0; s < n; ++s)
    for (int a = 0; a < 4; ++a)
      stats[s * 4 + a] = {tables["n"][s][a].get<double>(), tables["S1"][s][a].get<double>(),
                          tables["S2"][s][a].get<double>(), tables["Q"][s][a].get<double>()};
  int agg_count = 0;
  for (StateId s = 0; s < n; ++s) {
    CAPTURE(s);
    const json& g = eval["states"][s];
    SpaceEvaluation main, agg;
    evaluate_space({&stats[s * 4], 4}, nullptr, epsilon, config, main);
    std::vector<const ActionStats*> rows;
    for (StateId k : geometry.neighbourhood(s)) rows.push_back(&stats[k * 4]);
    std::array<ActionStats, 4> aggregated{};
    aggregate_stats(rows, 4, aggregated);
    evaluate_space(aggregated, &main, epsilon, config, agg);
    for (int a = 0; a < 4; ++a) {
      CAPTURE(a);
      CHECK(main.mu[a] == doctest::Approx(g["mu_main"][a].get<double>()).epsilon(1e-13));
      CHECK(std::fabs(main.pi_ts[a] - g["pi_ts_main"][a].get<double>()) < 1e-14);
      CHECK(std::fabs(agg.pi_ts[a] - g["pi_ts_agg"][a].get<double>()) < 1e-14);
      CHECK(main.pi_b[a] == doctest::Approx(g["pi_b_main"][a].get<double>()).epsilon(1e-15));
      CHECK(agg.pi_b[a] == doctest::Approx(g["pi_b_agg"][a].get<double>()).epsilon(1e-15));
      CHECK(aggregated[a].n == g["n_agg"][a].get<double>());
      CHECK(aggregated[a].q == doctest::Approx(g["q_agg"][a].get<double>()).epsilon(1e-13));
      CHECK(agg.mu[a] == doctest::Approx(g["mu_agg"][a].get<double>()).epsilon(1e-13));
      CHECK(std::fabs(main.pi_star[a] - g["pi_star_main"][a].get<double>()) < 1e-12);
      CHECK(std::fabs(agg.pi_star[a] - g["pi_star_agg"][a].get<double>()) < 1e-12);
    }
    CHECK(std::fabs(main.free_energy - g["F_main"].get<double>()) < 1e-12);
    CHECK(std::fabs(agg.free_energy - g["F_agg"].get<double>()) < 1e-12);
    const bool main_wins = main.free_energy <= agg.free_energy + config.tie_tolerance;
    CHECK((main_wins ? "Main" : "Agg") == g["m_star"].get<std::string>());
    agg_count += !main_wins;
  }
  CHECK(agg_count > 0);  // both spaces occur: the comparison is not vacuous
}

}  // namespace

TEST_CASE("golden: the built-in two-rooms map is the golden map") {
  const GridMap golden = GridMap::load(std::string(SUBGOAL_GOLDEN_DIR) + "/two-rooms.map");
  const GridMap builtin = load_benchmark_room("two-rooms");
  REQUIRE(golden.num_states() == builtin.num_states());
  CHECK(golden.num_states() == 101);
  for (StateId s = 0; s < golden.num_states(); ++s) CHECK(golden.cell(s) == builtin.cell(s));
  CHECK(golden.start() == builtin.start());
  CHECK(golden.goal() == builtin.goal());
  CHECK(golden.bottleneck_groups() == builtin.bottleneck_groups());
}

TEST_CASE("golden: seed 1, default preset (epsilon constant) replays exactly") { check_history("epsconst", "default"); }
TEST_CASE("golden: seed 1, paper-literal preset (epsilon 0.3 exp(-0.3 e)) replays exactly") {
  check_history("epsexp", "paper-literal");
}
TEST_CASE("golden: evaluation of the epsconst tables") { check_evaluation("epsconst"); }
TEST_CASE("golden: evaluation of the epsexp tables") { check_evaluation("epsexp"); }

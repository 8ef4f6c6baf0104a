// `subgoal train --preset sutton-1999` and `--goal-sweep`: the preset's settings reach the result,
// explicit flags override it, the sweep writes its summary, bad values are usage errors (exit 2).
#include <filesystem>
#include <fstream>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"

using subgoal::testing::fresh_dir;
using subgoal::testing::run_cli;

namespace {
nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST_CASE("train --preset sutton-1999: the paper's settings, explicit flags win") {
  const auto dir = fresh_dir("train-preset");
  const auto r = run_cli({"train", "--preset", "sutton-1999", "--runs", "2", "--episodes", "3", "--window", "2",
                          "--figure-format", "svg", "--no-progress", "--out", dir.string()});
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const nlohmann::json doc = read_json(dir / "results.json");
  const nlohmann::json& c = doc["config"];
  CHECK(c["runs"] == 2);  // explicit
  CHECK(c["world"]["slip"].get<double>() == doctest::Approx(4.0 / 9.0).epsilon(1e-15));
  CHECK(c["world"]["step_reward"] == 0.0);
  CHECK(c["world"]["goal_reward"] == 1.0);
  CHECK(c["learner"]["discount"] == 0.9);
  CHECK(c["learner"]["learning_rate0"] == 0.125);
  CHECK(c["learner"]["epsilon0"] == 0.1);
  CHECK(c["learners"] == nlohmann::json::array({"smdp-q", "intra-option-q"}));
  CHECK(c["options"]["policy"] == "task-independent");
  CHECK(c["options"]["initiation"] == "room");  // the paper's eight options
  CHECK(c["options"]["use"] == "actions");
  CHECK(c["options"]["interrupt"] == false);
  CHECK(c["detection_task"] == false);
  const nlohmann::json& tasks = doc["envs"][0]["tasks"];
  REQUIRE(tasks.size() == 2);
  CHECK(tasks[0]["goal"] == nlohmann::json::array({7, 9}));
  CHECK(tasks[1]["goal"] == nlohmann::json::array({9, 9}));
  CHECK(doc["envs"][0]["configurations"] == nlohmann::json::array({"primitives", "ground-truth"}));

  const auto slip = fresh_dir("train-preset-slip");
  const auto s = run_cli({"train", "--preset", "sutton-1999", "--slip", "0", "--runs", "2", "--episodes", "2",
                          "--window", "2", "--figure-format", "svg", "--no-progress", "--out", slip.string()});
  REQUIRE_MESSAGE(s.code == 0, s.err);
  CHECK(read_json(slip / "results.json")["config"]["world"]["slip"] == 0.0);
}

TEST_CASE("train --goal-sweep N: the summary table, goal-sweep.csv and one heatmap per option set") {
  const auto dir = fresh_dir("train-sweep");
  const auto r =
      run_cli({"train", "--envs", "two-rooms", "--sources", "none", "--goal-sweep", "3", "--runs", "2", "--episodes",
               "3", "--window", "2", "--figure-format", "svg", "--no-progress", "--out", dir.string()});
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("goal sweep over 4 goals") != std::string::npos);  // 3 sampled + the detection task
  const nlohmann::json env = read_json(dir / "results.json")["envs"][0];
  REQUIRE(env["goal_sweep"].size() == 1);
  CHECK(env["goal_sweep"][0]["options_from"] == "ground-truth");
  CHECK(env["goal_sweep"][0]["goals"] == 4);
  CHECK(env["goal_sweep"][0]["ratio"].size() == 4);
  CHECK(std::filesystem::exists(dir / "goal-sweep.csv"));
  CHECK(std::filesystem::exists(dir / "sweep-ground-truth-intra-option-sarsa-two-rooms-v1.svg"));
}

TEST_CASE("train --preset / --goal-sweep: bad values are usage errors") {
  CHECK(run_cli({"train", "--preset", "sutton-2000"}).code == 2);
  CHECK(run_cli({"train", "--goal-sweep", "0"}).code == 2);
  CHECK(run_cli({"train", "--goal-sweep", "ten"}).code == 2);
  const auto both = run_cli({"train", "--goal-sweep", "all", "--transfer-goals", "1,2"});
  CHECK(both.code == 2);
  CHECK(both.err.find("goal-sweep") != std::string::npos);
}

TEST_CASE("train defaults: pessimistic initial values, a versus-primitives summary - --initial-q checked first") {
  const auto dir = fresh_dir("train-defaults");
  const auto r = run_cli({"train", "--sources", "none", "--runs", "2", "--episodes", "3", "--window", "2",
                          "--figure-format", "svg", "--no-progress", "--out", dir.string()});
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const nlohmann::json doc = read_json(dir / "results.json");
  const nlohmann::json& learner = doc["config"]["learner"];
  CHECK(learner["discount"] == 0.9);
  CHECK(learner["initial_q"].get<double>() == doctest::Approx(-10.0).epsilon(1e-14));  // -1 / (1 - 0.9)
  CHECK(learner["initial_q_from"] == "pessimistic");
  const nlohmann::json& versus = doc["envs"][0]["versus_primitives"];
  REQUIRE(versus.size() == 1);
  CHECK(versus[0]["options_from"] == "ground-truth");
  CHECK(versus[0]["tasks"] == 3);
  CHECK(versus[0]["geomean_ratio"]["n"] == 3);
  CHECK(r.out.find("versus primitives over the 3 tasks") != std::string::npos);

  const auto given = run_cli({"train", "--sources", "none", "--runs", "1", "--episodes", "2", "--window", "1",
                              "--initial-q", "-2.5", "--format", "json", "--no-progress"});
  REQUIRE_MESSAGE(given.code == 0, given.err);
  const nlohmann::json g = nlohmann::json::parse(given.out);
  CHECK(g["config"]["learner"]["initial_q"] == -2.5);
  CHECK(g["config"]["learner"]["initial_q_from"] == "given");

  for (const char* bad : {"abc", "1,2", "nan", "", "1e13"}) {
    CAPTURE(bad);
    const auto e = run_cli({"train", "--initial-q", bad, "--no-progress"});
    CHECK(e.code == 2);
    CHECK(e.err.find("initial-q") != std::string::npos);
    CHECK(e.out.empty());
  }
  const auto infinite = run_cli({"train", "--discount", "1", "--no-progress"});
  CHECK(infinite.code == 2);
  CHECK(infinite.err.find("pessimistic is infinite with discount 1") != std::string::npos);
  CHECK(run_cli({"train", "--discount", "1", "--step-reward", "0", "--runs", "1", "--episodes", "2", "--window", "1",
                 "--sources", "none", "--format", "csv", "--no-progress"})
            .code == 0);
}

TEST_CASE("train --progress draws at once and advances per episode with an ETA - not per run") {
  // One run of 60 training episodes per configuration: reported per run, the bar would move in a
  // few big steps; per episode it starts at 0 and moves every 0.5%.
  const auto r = run_cli({"train", "--envs", "two-rooms", "--sources", "free-energy", "--runs", "1", "--episodes", "60",
                          "--detection-episodes", "40", "--progress", "--threads", "1"});
  REQUIRE(r.code == 0);
  CHECK(r.err.find("train [..............................]   0.0% (0/") != std::string::npos);
  int draws = 0;
  for (std::size_t at = r.err.find("\rtrain ["); at != std::string::npos; at = r.err.find("\rtrain [", at + 1)) ++draws;
  MESSAGE(draws << " progress lines");
  CHECK(draws > 100);
  CHECK(r.err.find(" ETA ") != std::string::npos);  // the time left at the rate so far
}

// Experience protocols through the CLI: compare, detect and train select them by name, every
// source sees the same experience, results record the protocol (absent for task), and bad
// selections exit with code 2 before any work.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"
#include "subgoal/io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using subgoal::testing::fresh_dir;

namespace {
const auto& cli = subgoal::testing::run_cli;
}  // namespace

TEST_CASE("experience CLI: compare records the protocol, task is the run without the flag, bad selections exit 2") {
  const fs::path dir = fresh_dir("experience-compare");
  const std::vector<std::string> base = {
      "compare", "--envs", "two-rooms",  "--sources", "free-energy,betweenness", "--slips",  "0.33",
      "--runs",  "2",      "--episodes", "6",         "--no-progress",           "--format", "json"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return cli(args);
  };
  const auto plain = with({});
  const auto task = with({"--experience", "task"});
  REQUIRE(plain.code == 0);
  CHECK(task.out == plain.out);  // the default protocol, byte for byte
  CHECK(json::parse(plain.out)["config"].count("experience") == 0);
  const auto multi = with({"--experience", "multi-goal", "--experience-param", "period=2"});
  INFO(multi.err);
  REQUIRE(multi.code == 0);
  const json doc = json::parse(multi.out);
  CHECK(doc["config"]["experience"]["name"] == "multi-goal");
  CHECK(doc["config"]["experience"]["params"]["period"] == "2");
  CHECK(doc["config"]["experience"]["params"]["goals"] == "10");
  CHECK(multi.out != plain.out);
  // Errors: exit 2, the flag named, nothing written.
  struct Bad {
    std::vector<std::string> extra;
    const char* message;
  };
  for (const Bad& bad :
       {Bad{{"--experience", "bogus"}, "experience"}, Bad{{"--experience", "logged"}, "--transitions"},
        Bad{{"--experience", "random-walk", "--experience-param", "bonus=1"}, "experience.bonus"},
        Bad{{"--experience", "explorer", "--experience-param", "bonus"}, "experience-param"},
        Bad{{"--experience", "explorer", "--experience-param", "bonus=1", "--experience-param", "bonus=2"},
            "given twice"},
        Bad{{"--experience", "multi-goal", "--experience-param", "period=0"}, "experience.period"},
        Bad{{"--experience", "random-walk", "--acting", "free-energy"}, "epsilon-greedy"},
        Bad{{"--experience", "explorer", "--out", dir.string()}, ""}}) {
    const auto r = with(bad.extra);
    CAPTURE(r.err);
    if (std::string(bad.message).empty()) {
      CHECK(r.code == 0);  // the last one is good: it writes the set
      continue;
    }
    CHECK(r.code == 2);
    CHECK(r.err.find(bad.message) != std::string::npos);
    CHECK(r.out.empty());
  }
  const json written = json::parse(subgoal::read_file((dir / "results.json").string()));
  CHECK(written["config"]["experience"]["params"]["bonus"] == "1");
  fs::remove_all(dir);
}

TEST_CASE("experience CLI: detect runs a protocol, refuses one with a replayed log, list shows every protocol") {
  const auto r = cli({"detect", "--env", "four-rooms", "--source", "free-energy,betweenness", "--episodes", "5",
                      "--experience", "random-starts", "--format", "json", "--states", "json", "--no-progress"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json doc = json::parse(r.out);
  CHECK(doc["config"]["experience"]["name"] == "random-starts");
  const auto console = cli({"detect", "--env", "two-rooms", "--episodes", "3", "--experience", "multi-goal",
                            "--experience-param", "goals=2", "--no-progress"});
  CHECK(console.out.find("experience multi-goal goals=2 period=5)") != std::string::npos);
  const auto task_console = cli({"detect", "--env", "two-rooms", "--episodes", "3", "--no-progress"});
  CHECK(task_console.out.find("experience") == std::string::npos);
  const fs::path dir = fresh_dir("experience-detect");
  fs::create_directories(dir);
  const std::string log = (dir / "log.csv").string();
  subgoal::write_file_atomically(
      log, "episode,state,action,reward,next_state,terminated,truncated\n0,0,1,-1,1,false,false\n");
  const auto refused = cli({"detect", "--env", "two-rooms", "--transitions", log, "--experience", "random-walk"});
  CHECK(refused.code == 2);
  CHECK(refused.err.find("--experience") != std::string::npos);
  fs::remove_all(dir);
  const auto list = cli({"list", "--format", "json"});
  REQUIRE(list.code == 0);
  std::vector<std::string> names;
  const json listing = json::parse(list.out);
  for (const json& p : listing["experience_protocols"]) names.push_back(p["name"].get<std::string>());
  CHECK(names == std::vector<std::string>{"task", "random-walk", "random-starts", "multi-goal", "explorer", "logged"});
}

TEST_CASE("experience CLI: train's detection runs take a protocol, recorded in its results") {
  const fs::path dir = fresh_dir("experience-train");
  const auto r = cli({"train",
                      "--envs",
                      "two-rooms",
                      "--sources",
                      "betweenness",
                      "--learner",
                      "intra-option-q",
                      "--runs",
                      "1",
                      "--episodes",
                      "5",
                      "--window",
                      "5",
                      "--detection-episodes",
                      "5",
                      "--detection-experience",
                      "explorer",
                      "--no-progress",
                      "--out",
                      dir.string()});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json doc = json::parse(subgoal::read_file((dir / "results.json").string()));
  CHECK(doc["config"]["detection"]["experience"]["name"] == "explorer");
  const auto bad = cli({"train", "--envs", "two-rooms", "--detection-experience", "nope", "--no-progress"});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("detection-experience") != std::string::npos);
  fs::remove_all(dir);
}

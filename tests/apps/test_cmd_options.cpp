// `subgoal options` and `subgoal train`, run in-process through cli::run.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/options/option_io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

using Result = subgoal::testing::CliResult;

namespace {
const auto& run_cli = subgoal::testing::run_cli;
std::string fresh_dir_path(const std::string& name) { return subgoal::testing::fresh_dir(name).string(); }

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

}  // namespace

TEST_CASE("subgoal options writes JSON and a PNG per option") {
  const std::string dir = fresh_dir_path("options-options");
  const Result r = run_cli({"options", "--env", "two-rooms", "--source", "free-energy,ground-truth", "--episodes", "30",
                            "--seed", "3", "--out", dir});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("ground-truth") != std::string::npos);
  CHECK(fs::exists(dir + "/options-free-energy.json"));
  CHECK(fs::exists(dir + "/manifest.json"));
  CHECK(fs::exists(dir + "/options.json"));
  // Ground truth on two-rooms: the doorway (5,6), one option, loadable for the map.
  const subgoal::GridMap map = subgoal::load_benchmark_room("two-rooms");
  const auto set = subgoal::options::load_options(dir + "/options-ground-truth.json", &map);
  REQUIRE(set.num_extended() == 1);
  CHECK(map.cell(set[4].subgoal()) == subgoal::Cell{5, 6});
  CHECK(fs::exists(dir + "/ground-truth/option-0-r5c6.png"));
  // The file is self-contained (docs/options-format.md): map, slip, source and settings recorded.
  const auto file = subgoal::options::load_option_file(dir + "/options-free-energy.json");
  CHECK(file.map->to_text() == map.to_text());
  CHECK(file.info.slip == 0.33);
  CHECK(file.info.provenance.producer == "subgoal options");
  CHECK(file.info.provenance.name == "free-energy");
  CHECK(file.info.provenance.settings.at("seed") == "3");
  // Options handed to other agents do not know the task by default.
  CHECK(file.info.provenance.settings.at("option_policy") == "task-independent");
  CHECK(static_cast<int>(file.info.values.size()) == file.options.num_extended());
  const json summary = read_json(dir + "/options.json");
  CHECK(summary["sources"].size() == 2);
  const json manifest = read_json(dir + "/manifest.json");
  CHECK(manifest["command"] == "options");
  CHECK(manifest["config"]["seed"] == 3);
  // Every option listed in the summary has its PNG.
  for (const json& source : summary["sources"])
    for (const json& option : source["options"]) CHECK(fs::exists(dir + "/" + option["png"].get<std::string>()));
  fs::remove_all(dir);
}

TEST_CASE("subgoal options: bad arguments name the parameter, exit 2 and write nothing") {
  const std::string dir = fresh_dir_path("options-options-bad");
  struct Case {
    std::vector<std::string> args;
    std::string parameter;
  };
  const std::vector<Case> cases = {
      {{"--env", "two-rooms", "--initiation", "bogus", "--out", dir}, "initiation"},
      {{"--env", "two-rooms", "--initiation", "nearest", "--k", "0", "--out", dir}, "k"},
      {{"--env", "two-rooms", "--source", "no-such-source", "--out", dir}, "source"},
      {{"--env", "two-rooms", "--option-policy", "guess", "--out", dir}, "option-policy"},
      {{"--env", "two-rooms", "--episodes", "0", "--out", dir}, "episodes"},
      {{"--env", "two-rooms", "--slip", "2", "--out", dir}, "slip"},
      {{"--env", "two-rooms"}, "out"},
      {{"--env", "nowhere", "--out", dir}, "env"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"options"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run_cli(args);
    CAPTURE(c.parameter);
    CHECK(r.code == 2);
    CHECK(r.err.rfind("error: " + c.parameter + ":", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir));
  }
}

TEST_CASE("subgoal train writes the table, results, manifest and a learning-curve PNG per room") {
  const std::string dir = fresh_dir_path("options-train");
  const Result r = run_cli({"train",
                            "--envs",
                            "two-rooms",
                            "--sources",
                            "free-energy",
                            "--learner",
                            "intra-option-sarsa,smdp-q",
                            "--runs",
                            "2",
                            "--episodes",
                            "6",
                            "--detection-episodes",
                            "10",
                            "--transfer",
                            "1",
                            "--window",
                            "3",
                            "--out",
                            dir,
                            "--no-progress"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("primitives") != std::string::npos);
  CHECK(r.out.find("ground-truth") != std::string::npos);
  CHECK(r.out.find("transfer-r1c11") != std::string::npos);
  CHECK(fs::exists(dir + "/results.csv"));
  CHECK(fs::exists(dir + "/curves.csv"));
  CHECK(fs::exists(dir + "/curves-two-rooms-v1.png"));
  const json results = read_json(dir + "/results.json");
  REQUIRE(results["envs"].size() == 1);
  // 2 tasks x 3 configurations x 2 learners.
  CHECK(results["envs"][0]["results"].size() == 12);
  CHECK(results["envs"][0]["results"][0]["curve"]["mean"].size() == 6);
  CHECK(results["envs"][0]["detected"].size() == 2);
  const json manifest = read_json(dir + "/manifest.json");
  CHECK(manifest["command"] == "train");
  CHECK(manifest["config"]["runs"] == 2);
  fs::remove_all(dir);
}

TEST_CASE("subgoal train gives the same numbers on 1 and 2 threads") {
  auto run_with = [](const std::string& threads) {
    const std::string dir = fresh_dir_path("options-train-threads-" + threads);
    const Result r = run_cli({"train",     "--envs",     "two-rooms",  "--sources", "free-energy",
                              "--runs",    "3",          "--episodes", "5",         "--detection-episodes",
                              "5",         "--transfer", "1",          "--window",  "2",
                              "--threads", threads,      "--out",      dir,         "--no-progress"});
    REQUIRE(r.code == 0);
    json doc = read_json(dir + "/results.json");
    fs::remove_all(dir);
    return doc["envs"];
  };
  CHECK(run_with("1") == run_with("2"));
}

TEST_CASE("subgoal train: bad arguments name the parameter, exit 2 and write nothing") {
  const std::string dir = fresh_dir_path("options-train-bad");
  struct Case {
    std::vector<std::string> args;
    std::string parameter;
  };
  const std::vector<Case> cases = {
      {{"--learner", "bogus"}, "learner"},   {{"--runs", "0"}, "runs"},
      {{"--episodes", "0"}, "episodes"},     {{"--sources", "nope"}, "sources"},
      {{"--transfer-goals", "0,0"}, "goal"}, {{"--transfer-goals", "1,x"}, "transfer-goals"},
      {{"--transfer", "4"}, "transfer"},     {{"--window", "500"}, "near-optimal-window"},
      {{"--format", "xml"}, "format"},       {{"--envs", "nowhere"}, "envs"},
      {{"--discount", "1.5"}, "discount"},   {{"--option-policy", "x"}, "option-policy"},
      {{"--threads", "-1"}, "threads"},
  };
  for (const Case& c : cases) {
    // Defaults for what the case does not set itself (CLI11 rejects an option given twice).
    std::vector<std::string> args = {"train", "--out", dir};
    for (const auto& [flag, value] : {std::pair{"--envs", "two-rooms"}, {"--runs", "1"}, {"--episodes", "10"}})
      if (std::find(c.args.begin(), c.args.end(), flag) == c.args.end()) args.insert(args.end(), {flag, value});
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run_cli(args);
    CAPTURE(c.parameter);
    CAPTURE(r.err);
    CHECK(r.code == 2);
    CHECK(r.err.rfind("error: " + c.parameter + ":", 0) == 0);
    CHECK_FALSE(fs::exists(dir));
  }
}

TEST_CASE("subgoal options --check validates an options file, and a bad one exits 2 naming the field") {
  const std::string dir = fresh_dir_path("options-check");
  REQUIRE(run_cli({"options", "--env", "two-rooms", "--source", "ground-truth", "--slip", "0", "--figure-format", "svg",
                   "--out", dir})
              .code == 0);
  const std::string good = dir + "/options-ground-truth.json";
  const Result ok = run_cli({"options", "--check", good});
  INFO(ok.err);
  REQUIRE(ok.code == 0);
  CHECK(ok.out.find("format_version 2, map two-rooms-v1 (12 x 13, 101 states, 4 actions), slip 0") !=
        std::string::npos);
  CHECK(ok.out.find("source ground-truth (written by subgoal options), 1 options, with values") != std::string::npos);
  CHECK(ok.out.find("(5,6)") != std::string::npos);
  // Broken copies: the message names the file and the field; nothing else runs.
  json doc = read_json(good);
  doc["options"][0]["policy"][0]["actions"] = json::array({9});
  const std::string bad = dir + "/bad.json";
  std::ofstream(bad) << doc.dump();
  const Result broken = run_cli({"options", "--check", bad});
  CHECK(broken.code == 2);
  CHECK(broken.err.find("options[0].policy.actions") != std::string::npos);
  const Result v1 = run_cli(
      {"options", "--check", std::string(SUBGOAL_SOURCE_DIR) + "/tests/fuzz/corpus/options_json/v1-free-energy.json"});
  CHECK(v1.code == 2);
  CHECK(v1.err.find("load_options") != std::string::npos);
  CHECK(run_cli({"options", "--check", dir + "/missing.json"}).code == 2);
  CHECK(run_cli({"options", "--check", good, "--out", dir + "/x"}).code == 2);
  fs::remove_all(dir);
}

TEST_CASE("subgoal train --envs reads generated maps with compare's parser - a bad seed exits 2 and writes nothing") {
  const std::string dir = fresh_dir_path("options-train-generated");
  const Result r =
      run_cli({"train", "--envs", "rooms-v1:seed=3,two-rooms", "--sources", "none", "--runs", "1", "--episodes", "2",
               "--detection-episodes", "2", "--window", "1", "--out", dir, "--no-progress"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json doc = read_json(dir + "/results.json");
  // compare's order: built-in rooms first (suite order), then generated maps.
  REQUIRE(doc["envs"].size() == 2);
  CHECK(doc["envs"][0]["env"] == "two-rooms-v1");
  CHECK(doc["envs"][1]["env"] == "rooms-v1:seed=3");
  fs::remove_all(dir);

  for (const std::string bad : {"rooms-v1:seed=-1", "rooms-v1:seed=x", "rooms-v1:seeds=5..2"}) {
    const std::string bad_dir = fresh_dir_path("options-train-generated-bad");
    const Result e = run_cli({"train", "--envs", bad, "--runs", "1", "--episodes", "2", "--out", bad_dir});
    CAPTURE(bad);
    CAPTURE(e.err);
    CHECK(e.code == 2);
    CHECK(e.err.rfind("error: env:", 0) == 0);
    CHECK(e.err.find("rooms-v1:seed=N") != std::string::npos);  // the allowed forms
    CHECK_FALSE(fs::exists(bad_dir));
  }
}

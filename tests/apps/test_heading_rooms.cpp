// Heading rooms through the CLI: compare and detect by name (built-in rooms and the rooms-v1
// family), the files they write for (cell, heading) states, and the commands that refuse them.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using subgoal::testing::fresh_dir;

namespace {
const auto& cli = subgoal::testing::run_cli;

double f1_of(const json& doc, const std::string& source, int tolerance) {
  for (const json& row : doc["metrics"])
    if (row["source"] == source) return row["f1_r" + std::to_string(tolerance)]["mean"].get<double>();
  FAIL("no metrics row for " << source);
  return -1.0;
}
}  // namespace

TEST_CASE(
    "heading rooms: compare runs every source on heading:four-rooms, the oracle scores 1, states carry headings") {
  const fs::path dir = fresh_dir("heading-compare");
  const auto r = cli({"compare", "--envs", "heading:four-rooms", "--sources", "all", "--slips", "0.33", "--runs", "2",
                      "--episodes", "20", "--no-progress", "--figure-format", "png", "--out", dir.string()});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("heading:four-rooms-v1") != std::string::npos);
  const json doc = json::parse(subgoal::read_file((dir / "results.json").string()));
  const int cells = subgoal::load_benchmark_room("four-rooms").num_states();
  // The oracle's subgoals are the doorway cells (one per doorway after NMS), scored on cells.
  CHECK(f1_of(doc, "oracle", 0) == 1.0);
  CHECK(f1_of(doc, "oracle", 1) == 1.0);
  for (const json& run : doc["runs"]) {
    CHECK(run["env"] == "heading:four-rooms-v1");
    const json& scores = run["sources"]["free-energy"]["scores"];
    REQUIRE(scores.is_array());
    CHECK(scores.size() == static_cast<std::size_t>(4 * cells));
    for (const json& subgoal : run["sources"]["betweenness"]["subgoals"]) {
      REQUIRE(subgoal.size() == 3);  // row, col, heading
      CHECK(subgoal[2].get<int>() >= 0);
      CHECK(subgoal[2].get<int>() <= 3);
    }
  }
  int figures = 0;  // the room's figure (the stem of a name with ':' carries a hash)
  for (const auto& entry : fs::directory_iterator(dir))
    figures += entry.path().filename().string().starts_with("figure-heading_four-rooms-v1-") ? 1 : 0;
  CHECK(figures == 1);
  fs::remove_all(dir);
}

TEST_CASE("heading rooms: the rooms-v1 family by name is pooled over its maps, after the compass maps") {
  const auto r = cli({"compare", "--envs", "heading:rooms-v1:seeds=0..2,two-rooms", "--sources", "betweenness,random",
                      "--slips", "0", "--runs", "1", "--episodes", "5", "--no-progress"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("pooled over the 3 generated maps") != std::string::npos);
  CHECK(r.out.find("4 rooms") != std::string::npos);
}

TEST_CASE("heading rooms: detect runs by name, and a log replay, options and train refuse heading motion (exit 2)") {
  const fs::path dir = fresh_dir("heading-detect");
  const auto d = cli({"detect", "--env", "heading:two-rooms", "--source", "oracle,betweenness,free-energy", "--runs",
                      "1", "--episodes", "10", "--no-progress", "--figure-format", "png", "--out", dir.string()});
  INFO(d.err);
  REQUIRE(d.code == 0);
  const json doc = json::parse(subgoal::read_file((dir / "result.json").string()));
  CHECK(doc["coords"]["shape"] == json({4 * subgoal::load_benchmark_room("two-rooms").num_states(), 3}));
  CHECK(doc["coords"]["columns"] == json({"row", "col", "heading"}));
  CHECK(doc["ground_truth"][0][0].size() == 2);  // doorway cells, whatever the heading
  // Each run's metrics score the subgoals' cells: the oracle's one doorway is found exactly.
  CHECK(doc["runs"][0]["sources"]["oracle"]["metrics"]["r0"]["f1"] == 1.0);
  CHECK(doc["runs"][0]["sources"]["oracle"]["metrics"]["r0"]["detected"] == 1);
  fs::remove_all(dir);

  const auto replay = cli({"detect", "--env", "heading:two-rooms", "--transitions", "no-such.csv"});
  CHECK(replay.code == 2);
  CHECK(replay.err.find("has heading motion") != std::string::npos);
  const auto options = cli({"options", "--env", "heading:two-rooms", "--source", "betweenness"});
  CHECK(options.code == 2);
  CHECK(options.err.find("`subgoal options` does not run on") != std::string::npos);
  const auto train = cli({"train", "--envs", "heading:two-rooms", "--runs", "1", "--episodes", "2"});
  CHECK(train.code == 2);
  CHECK(train.err.find("`subgoal train` does not run on") != std::string::npos);
  const auto large = cli({"compare", "--envs", "heading:open:20x20"});
  CHECK(large.code == 2);
  CHECK(large.err.find("not on large maps") != std::string::npos);
}

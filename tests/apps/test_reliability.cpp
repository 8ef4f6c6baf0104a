// Reliability of the CLI (issue 10, docs/cli-errors.md): every bad input exits 2 before any work
// and writes nothing; result sets are committed as a whole; stdout failures are failures; names
// become safe, unique file names; `--resume` continues a killed sweep byte-identically.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string_view>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include "cli/checkpoint.hpp"
#include "cli/npy.hpp"
#include "cli/output_set.hpp"
#include "cli/validate.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/error.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/io.hpp"

namespace fs = std::filesystem;
using subgoal::testing::fresh_dir;
using subgoal::testing::run_cli;

namespace {

/// Every file under `dir` (relative path -> bytes), hidden ones included.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) files[fs::relative(entry.path(), dir).string()] = subgoal::read_file(entry.path());
  return files;
}

/// Entries beside `target` whose name starts with ".<target name>." (staging, resume folders).
/// ".<name of target>" + suffix, built by appending (g++ 12 warns, falsely, about `"." + s + "x"`:
/// -Wrestrict, GCC bug 105329).
std::string dot_name(const fs::path& target, std::string_view suffix) {
  std::string name = ".";
  name += target.filename().string();
  name += suffix;
  return name;
}

std::vector<std::string> siblings(const fs::path& target) {
  std::vector<std::string> out;
  const std::string prefix = dot_name(target, ".");
  if (!fs::exists(target.parent_path())) return out;
  for (const auto& entry : fs::directory_iterator(target.parent_path()))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) out.push_back(entry.path().filename().string());
  return out;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

const std::string small_room = "#######\n#S....#\n#.....#\n#....G#\n#######\n";

}  // namespace

TEST_CASE("reliability: >= 60 bad inputs exit 2 with a clear one-line message and write nothing") {
  const fs::path root = fresh_dir("reliability-bad");
  fs::create_directories(root / "a-folder");
  const std::string good = (root / "good.map").string();
  write_text(good, small_room);
  const std::string named = (root / "named.map").string();
  write_text(named, "name same-name\n" + small_room);
  const std::string named2 = (root / "named2.map").string();
  write_text(named2, "name same-name\n" + small_room);
  const std::string long_name = (root / "long.map").string();
  write_text(long_name, "name " + std::string(100000, 'x') + "\n" + small_room);
  const std::string bom = (root / "bom.map").string();
  write_text(bom, "\xEF\xBB\xBF" + small_room);
  const std::string nul = (root / "nul.map").string();
  write_text(nul, std::string("#######\n#S..\0.#\n#....G#\n#######\n", 32));
  const std::string tab_name = (root / "tab.map").string();
  write_text(tab_name, "name a\x1b[31mred\n" + small_room);
  const std::string bad_char = (root / "bad.map").string();
  write_text(bad_char, "#####\n#S.G#\n#.x.#\n#####\n");
  const std::string file = (root / "a-file").string();
  write_text(file, "not a folder");
  write_text(root / "a-folder" / "notes.txt", "the user's own file");
  const std::string bad_json = (root / "bad.json").string();
  write_text(bad_json, "{\"width\": ");
  const std::string missing = (root / "missing.map").string();
  const std::string folder = (root / "a-folder").string();

  struct Case {
    std::vector<std::string> args;
    std::string expected;  // a substring of the message
    bool add_out = true;   // append --out FRESH (checked absent afterwards)
  };
  const std::vector<std::string> detect = {"detect", "--env", "two-rooms", "--episodes", "2"};
  const std::vector<std::string> compare = {"compare", "--envs", "two-rooms",  "--sources", "free-energy",
                                            "--runs",  "1",      "--episodes", "2"};
  const std::vector<std::string> train = {
      "train", "--envs", "two-rooms", "--runs", "1", "--episodes", "2", "--detection-episodes", "2", "--window", "1"};
  const std::vector<std::string> options = {"options", "--env", "two-rooms", "--episodes", "2"};
  const std::vector<std::string> continuous = {"continuous", "--episodes", "1", "--max-steps", "5"};
  auto with = [](std::vector<std::string> base, std::vector<std::string> extra) {
    base.insert(base.end(), extra.begin(), extra.end());
    return base;
  };
  const std::vector<Case> cases = {
      // detect
      {with(detect, {"--seed", "-1"}), "non-negative integer"},
      {with(detect, {"--seed", "abc"}), "non-negative integer"},
      // Numbers are read as written: decimal digits only (issue 24), as --slips and map files.
      {with(detect, {"--episodes", "0x10"}), "'0x10' is not an integer (decimal digits"},
      {with(detect, {"--episodes", " 5"}), "' 5' is not an integer"},
      {with(detect, {"--episodes", "+5"}), "'+5' is not an integer"},
      {with(detect, {"--episodes", "99999999999999999999"}), "is not an integer"},
      {with(detect, {"--seed", "0x10"}), "'0x10' is not a non-negative integer (decimal digits"},
      {with(detect, {"--seed", "18446744073709551616"}), "at most 2^64 - 1"},
      {with(detect, {"--seed", " 1"}), "' 1' is not a non-negative integer"},
      {with(detect, {"--slip", "0x1p-2"}), "'0x1p-2' is not a number (decimal digits"},
      {with(detect, {"--slip", " 0.3"}), "' 0.3' is not a number"},
      {with(detect, {"--slip", "1e400"}), "'1e400' is not a number"},
      {with(detect, {"--seed", "18446744073709551615", "--runs", "2"}),
       "seed: 18446744073709551615 with 2 runs would pass 2^64 - 1 (run r uses seed + r); the largest seed for 2 runs "
       "is "
       "18446744073709551614"},
      {{"compare", "--envs", "two-rooms", "--sources", "free-energy", "--episodes", "2", "--seed",
        "18446744073709551610", "--runs", "7"},
       "would pass 2^64 - 1"},
      {{"train", "--envs", "two-rooms", "--episodes", "2", "--detection-episodes", "2", "--window", "1", "--seed",
        "18446744073709551615", "--runs", "2"},
       "would pass 2^64 - 1"},
      {with(continuous, {"--seed", "18446744073709551615", "--runs", "2"}), "would pass 2^64 - 1"},
      {with(detect, {"--epsilon", "nan"}), "finite"},
      {with(detect, {"--epsilon-decay", "nan"}), "finite"},
      {with(detect, {"--learning-rate", "NaN"}), "finite"},
      {with(detect, {"--learning-rate-decay", "inf"}), "finite"},
      {with(detect, {"--slip", ""}), "not a number"},
      {with(detect, {"--slip", "nan"}), "finite"},
      {with(detect, {"--slip", "1.5"}), "slip"},
      {with(detect, {"--slip", "0.3x"}), "not a number"},
      {with(detect, {"--discount", "2"}), "discount"},
      {with(detect, {"--episodes", "0"}), "episodes"},
      {with(detect, {"--episodes", "1.5"}), "episodes"},
      {with(detect, {"--runs", "0"}), "runs"},
      {with(detect, {"--threads", "-1"}), "threads"},
      {with(detect, {"--param", "alpha=1", "--param", "alpha=2"}), "set twice"},
      {with(detect, {"--param", "free-energy.alpha=1", "--param", "alpha=2"}), "set twice"},
      {with(detect, {"--param", "betweenness.pivots=4"}), "not selected"},
      {with(detect, {"--param", "no-equals-sign"}), "SOURCE.KEY=VALUE"},
      {with(detect, {"--param", "=1"}), "SOURCE.KEY=VALUE"},
      {with(detect, {"--source", "no-such-source"}), "unknown value"},
      {with(detect, {"--source", "free-energy,free-energy"}), "listed twice"},
      {with(detect, {"--source", ""}), "empty"},
      {with(detect, {"--format", "xml"}), "format"},
      {with(detect, {"--schedule", "fast"}), "schedule"},
      {with(detect, {"--start", "anywhere"}), "start"},
      {with(detect, {"--acting", "random"}), "acting"},
      {with(detect, {"--states", "hdf5"}), "states"},
      {{"detect", "--map", missing, "--episodes", "2"}, "does not exist"},
      {{"detect", "--map", folder, "--episodes", "2"}, "is a directory"},
      {{"detect", "--map", bad_char, "--episodes", "2"}, ":3:3:"},
      {{"detect", "--map", long_name, "--episodes", "2"}, "characters (allowed: at most 200)"},
      {{"detect", "--map", bom, "--episodes", "2"}, "unknown map character (byte 0xEF)"},
      {{"detect", "--map", nul, "--episodes", "2"}, "unknown map character (byte 0x00)"},
      {{"detect", "--map", tab_name, "--episodes", "2"}, "control character 0x1B"},
      {{"detect", "--map", "", "--episodes", "2"}, "empty"},
      {{"detect", "--env", "nowhere", "--episodes", "2"}, "env"},
      {{"detect", "--env", "two-rooms", "--map", good}, "not both"},
      {with(detect, {"--out", ""}), "empty", false},
      {with(detect, {"--out", file}), "is not a folder", false},
      {with(detect, {"--out", "/dev/null"}), "is not a folder", false},
      {with(detect, {"--out", "/proc/subgoal-test"}), "cannot", false},
      {with(detect, {"--out", folder}), "not a subgoal result set", false},
      {with(detect, {"--out", "."}), "does not name a folder", false},
      {with(detect, {"--out", folder + "/.."}), "does not name a folder", false},
      {with(detect, {"--resume"}), "resume"},
      // compare
      {with(compare, {"--slips", "0,0"}), "listed twice"},
      {with(compare, {"--slips", "0,nan"}), "slip"},
      {with(compare, {"--slips", ""}), "empty"},
      {with(compare, {"--slips", "0.1,x"}), "slips"},
      {with(compare, {"--checkpoints", "1.5"}), "episode number"},
      {with(compare, {"--checkpoints", "9"}), "checkpoints"},
      {with(compare, {"--checkpoints", "1,1"}), "listed twice"},
      {{"compare", "--envs", "none", "--map", named, "--map", named2, "--episodes", "2"},
       "two maps are named 'same-name'"},
      {with(compare, {"--map", missing}), "does not exist"},
      {with(compare, {"--map", long_name}), "at most 200"},
      {with(compare, {"--envs", "nowhere"}), "envs"},
      {with(compare, {"--sources", "free-energy,nope"}), "sources"},
      {with(compare, {"--seed", "-1"}), "non-negative integer"},
      {with(compare, {"--epsilon", "nan"}), "finite"},
      {with(compare, {"--param", "betweenness.pivots=4"}), "not selected"},
      {with(compare, {"--resume"}), "needs --out", false},
      // train
      {with(train, {"--transfer", "0", "--transfer-goals", "1,1;1,1"}), "listed twice"},
      {with(train, {"--transfer-goals", "x"}), "ROW,COL"},
      {with(train, {"--learner", "nope"}), "learner"},
      {with(train, {"--slip", "nan"}), "finite"},
      {with(train, {"--epsilon", "nan"}), "finite"},
      {with(train, {"--seed", "-1"}), "non-negative integer"},
      {with(train, {"--map", missing}), "does not exist"},
      {with(train, {"--map", folder}), "is a directory"},
      {with(train, {"--k", "0"}), "k"},
      {with(train, {"--sources", "free-energy,free-energy"}), "listed twice"},
      {with(train, {"--param", "betweenness.pivots=4"}), "not selected"},
      {with(train, {"--resume"}), "needs --out", false},
      {with(train, {"--out", file}), "is not a folder", false},
      // options
      {with(options, {"--out", ""}), "empty", false},
      {options, "--out DIR", false},
      {with(options, {"--source", "ground-truth,ground-truth"}), "listed twice"},
      {with(options, {"--param", "betweenness.pivots=4"}), "not selected"},
      {with(options, {"--initiation", "everywhere"}), "initiation"},
      {with(options, {"--slip", "nan"}), "finite"},
      {{"options", "--map", missing}, "does not exist"},
      // continuous
      {with(continuous, {"--geometry", missing}), "geometry"},
      {with(continuous, {"--geometry", bad_json}), "not valid JSON"},
      {with(continuous, {"--slip", "nan"}), "finite"},
      {with(continuous, {"--radii", "0.1,0.1"}), "listed twice"},
      {with(continuous, {"--hidden", "0"}), "hidden"},
      {with(continuous, {"--seed", "-3"}), "non-negative integer"},
      {with(continuous, {"--out", "/dev/null"}), "is not a folder", false},
      // list and the command itself
      {{"list", "--format", "xml"}, "format", false},
      {{"frob\x01nicate"}, "frob\\x01nicate", false},
  };
  CHECK(cases.size() >= 60);
  const auto before = snapshot(root);
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    const fs::path out = root / "out";
    if (c.add_out) {
      args.push_back("--out");
      args.push_back(out.string());
    }
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    CAPTURE(joined);
    const auto r = run_cli(args);
    CAPTURE(r.err);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(r.err.rfind("error: ", 0) == 0);
    CHECK(r.err.find(c.expected) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    // Control bytes never reach the terminal raw.
    CHECK(std::none_of(r.err.begin(), r.err.end() - 1, [](char ch) { return ch >= 0 && ch < 0x20; }));
    CHECK_FALSE(fs::exists(out));
    CHECK(siblings(out).empty());
    CHECK(snapshot(root) == before);  // nothing written, nothing changed
  }
  fs::remove_all(root);
}

TEST_CASE("reliability: escape_for_message escapes control bytes, the BOM and invalid UTF-8 only") {
  using subgoal::cli::escape_for_message;
  CHECK(escape_for_message("plain text, ok") == "plain text, ok");
  CHECK(escape_for_message("caf\xC3\xA9") == "caf\xC3\xA9");  // valid UTF-8 stays
  CHECK(escape_for_message(std::string("a\0b", 3)) == "a\\x00b");
  CHECK(escape_for_message("line\r\n\t") == "line\\x0D\\x0A\\x09");
  CHECK(escape_for_message("\xEF\xBB\xBFname") == "\\xEF\\xBB\\xBFname");
  CHECK(escape_for_message("\x1b[31m") == "\\x1B[31m");
  CHECK(escape_for_message("\xC2\x85") == "\\xC2\\x85");  // C1 control NEL
  CHECK(escape_for_message("\xFF\xC3") == "\\xFF\\xC3");
}

TEST_CASE("reliability: map names become safe, unique file names") {
  using subgoal::cli::file_stem;
  using subgoal::cli::unique_file_stems;
  CHECK(file_stem("two-rooms-v1") == "two-rooms-v1");  // built-in names are unchanged (compare's figures)
  for (const std::string name : {"../../x", "sub/dir", "./good.map", ".hidden", "a b", "", "\xC3\xA9t\xC3\xA9"}) {
    CAPTURE(name);
    const std::string stem = file_stem(name);
    CHECK_FALSE(stem.empty());
    CHECK(stem.front() != '.');
    CHECK(stem.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") ==
          std::string::npos);
    CHECK(stem.size() <= subgoal::cli::max_file_stem_length + 9);
  }
  CHECK(file_stem("a/b") != file_stem("a_b"));  // a changed name carries its hash
  CHECK(file_stem(std::string(100000, 'x')).size() == subgoal::cli::max_file_stem_length + 9);
  const auto stems = unique_file_stems({"a", "a", "b", "a"});
  CHECK(stems == std::vector<std::string>{"a", "a-2", "b", "a-3"});
}

TEST_CASE("reliability: a map name keeps no control characters and survives the text round trip") {
  const subgoal::GridMap map = subgoal::GridMap::parse("name trailing cr\r\r\n" + small_room, "<test>");
  CHECK(map.name() == "trailing cr");
  CHECK(subgoal::GridMap::parse(map.to_text(), "<again>").name() == map.name());
  CHECK_THROWS_AS(subgoal::GridMap::parse(std::string("name a\0b\n", 9) + small_room, "<test>"), subgoal::ParseError);
  CHECK_THROWS_AS(subgoal::GridMap::parse("name a\tb\n" + small_room, "<test>"), subgoal::ParseError);
}

TEST_CASE("reliability: --param is split by source, repeats and unselected sources are rejected") {
  using subgoal::cli::parse_source_params;
  const std::vector<std::string> registered = {"free-energy", "betweenness", "visit-frequency"};
  const auto one = parse_source_params({"alpha=4", "free-energy.beta=2"}, {"free-energy"}, registered);
  CHECK(one.at("free-energy").at("alpha") == "4");
  CHECK(one.at("free-energy").at("beta") == "2");
  const auto two = parse_source_params({"betweenness.pivots=4"}, {"free-energy", "betweenness"}, registered);
  CHECK(two.at("betweenness").at("pivots") == "4");
  CHECK_THROWS_WITH_AS(parse_source_params({"betweenness.pivots=4"}, {"free-energy"}, registered),
                       doctest::Contains("not selected"), subgoal::ConfigError);
  CHECK_THROWS_WITH_AS(parse_source_params({"alpha=1", "alpha=1"}, {"free-energy"}, registered),
                       doctest::Contains("set twice"), subgoal::ConfigError);
  CHECK_THROWS_AS(parse_source_params({"alpha=1"}, {"free-energy", "betweenness"}, registered), subgoal::ConfigError);
}

TEST_CASE("reliability: write errors carry the operating system's reason") {
  CHECK_THROWS_WITH_AS(subgoal::cli::write_whole_file("/dev/full", "some bytes"),
                       doctest::Contains("No space left on device"), subgoal::Error);
  CHECK_THROWS_WITH_AS(subgoal::write_file_atomically("/no-such-folder/x.json", "{}"),
                       doctest::Contains("No such file or directory"), subgoal::Error);
}

TEST_CASE("reliability: a result set replaces the previous one as a whole, stale temporaries are removed") {
  const fs::path out = fresh_dir("reliability-set");
  const fs::path parent = out.parent_path();
  // A staging folder of a dead process and one of a previous format (a per-file temporary).
  fs::create_directories(parent / dot_name(out, ".tmp-999999999"));
  const std::vector<std::string> base = {"detect", "--env",         "two-rooms", "--episodes",
                                         "2",      "--no-progress", "--out",     out.string()};
  auto two = base;
  two.insert(two.end(), {"--source", "free-energy,visit-frequency"});
  REQUIRE(run_cli(two).code == 0);
  CHECK(fs::exists(out / "heatmap-visit-frequency.png"));
  CHECK(fs::exists(out / "scores-visit-frequency.npy"));
  CHECK(siblings(out).empty());
  write_text(out / ".result.json.tmp-12345", "stale bytes of an old run");
  REQUIRE(run_cli(base).code == 0);
  // The new set only: nothing of the two-source set survives beside it.
  CHECK_FALSE(fs::exists(out / "heatmap-visit-frequency.png"));
  CHECK_FALSE(fs::exists(out / "scores-visit-frequency.npy"));
  CHECK_FALSE(fs::exists(out / ".result.json.tmp-12345"));
  CHECK(fs::exists(out / "result.json"));
  CHECK(siblings(out).empty());
  fs::remove_all(out);
}

TEST_CASE("reliability: compare and train accept map files without a name given by any path") {
  const fs::path out = fresh_dir("reliability-paths");
  fs::create_directories(out / "maps");
  write_text(out / "maps" / "good.map", small_room);
  write_text(out / "maps" / "evil.map", "name ../../escaped\n" + small_room);
  const fs::path results = out / "results";
  const std::string golden = std::string(SUBGOAL_SOURCE_DIR) + "/tests/golden/two-rooms.map";
  const auto r = run_cli({"compare",
                          "--envs",
                          "none",
                          "--map",
                          golden,
                          "--map",
                          (out / "maps" / "good.map").string(),
                          "--map",
                          (out / "maps" / "evil.map").string(),
                          "--sources",
                          "visit-frequency",
                          "--runs",
                          "1",
                          "--episodes",
                          "2",
                          "--slips",
                          "0",
                          "--no-progress",
                          "--out",
                          results.string()});
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  int figures = 0;
  for (const auto& entry : fs::directory_iterator(results))
    figures += entry.path().extension() == ".png" && entry.path().filename().string().rfind("figure-", 0) == 0;
  CHECK(figures == 3);
  CHECK_FALSE(fs::exists(out / "escaped-p0.png"));
  // The names stay as they are in the results.
  CHECK(subgoal::read_file((results / "results.csv").string()).find(golden) != std::string::npos);

  const fs::path trained = out / "trained";
  const auto t = run_cli({"train", "--envs", "none", "--map", (out / "maps" / "evil.map").string(), "--runs", "1",
                          "--episodes", "2", "--detection-episodes", "2", "--window", "1", "--transfer", "0",
                          "--no-progress", "--out", trained.string()});
  CAPTURE(t.err);
  REQUIRE(t.code == 0);
  CHECK(fs::exists(trained / "results.json"));
  fs::remove_all(out);
}

TEST_CASE("reliability: train with 60 tasks lays its figure out in rows and loses no result") {
  const fs::path out = fresh_dir("reliability-wide");
  std::string goals;
  for (int r = 2; r <= 7; ++r)
    for (const int c : {1, 2, 3, 4, 5, 7, 8, 9, 10, 11}) goals += std::to_string(r) + "," + std::to_string(c) + ";";
  const auto r = run_cli({"train", "--envs", "two-rooms", "--sources", "none", "--runs", "1", "--episodes", "1",
                          "--window", "1", "--max-steps", "5", "--no-detection-task", "--transfer-goals", goals,
                          "--no-progress", "--out", out.string()});
  CAPTURE(r.err);
  CHECK(r.code == 0);
  CHECK(fs::exists(out / "results.json"));
  CHECK(fs::exists(out / "results.csv"));
  CHECK(fs::exists(out / "curves.csv"));
  CHECK(fs::exists(out / "manifest.json"));
  CHECK(fs::exists(out / "curves-two-rooms-v1.png"));
  CHECK(r.out.find("task transfer-r7c11") != std::string::npos);  // the table is printed
  fs::remove_all(out);
}

TEST_CASE("reliability: a figure that cannot be drawn is reported and the rest of the set is committed") {
  const fs::path out = fresh_dir("reliability-figure-failure");
  {
    subgoal::cli::OutputSet set(out.string());
    set.write("results.json", "{}\n");
    set.write("manifest.json", "{}\n");
    const subgoal::figures::Format formats[] = {subgoal::figures::Format::png};
    CHECK_FALSE(set.write_figure(
        "broken", []() -> subgoal::figures::Figure { throw subgoal::Error("too large to draw"); }, formats));
    set.commit();
    std::ostringstream err;
    CHECK(subgoal::cli::report_figure_failures(set, err) == 1);
    CHECK(err.str().find("figure 'broken' not written: too large to draw") != std::string::npos);
  }
  CHECK(fs::exists(out / "results.json"));
  CHECK(fs::exists(out / "manifest.json"));
  CHECK_FALSE(fs::exists(out / "broken.png"));
  fs::remove_all(out);
}

TEST_CASE("reliability: detect keeps per-state arrays out of JSON, in .npy sidecars, or inline on request") {
  const fs::path out = fresh_dir("reliability-npy");
  const fs::path inline_out = fresh_dir("reliability-inline");
  const std::vector<std::string> base = {
      "detect",       "--env", "two-rooms", "--episodes", "3", "--runs", "2", "--source", "free-energy,betweenness",
      "--no-progress"};
  auto npy = base;
  npy.insert(npy.end(), {"--out", out.string()});
  REQUIRE(run_cli(npy).code == 0);
  auto json = base;
  json.insert(json.end(), {"--out", inline_out.string(), "--states", "json"});
  REQUIRE(run_cli(json).code == 0);
  const auto doc = nlohmann::json::parse(subgoal::read_file((out / "result.json").string()));
  const auto full = nlohmann::json::parse(subgoal::read_file((inline_out / "result.json").string()));
  const std::size_t n = full["coords"].size();
  CHECK(doc["coords"]["file"] == "coords.npy");
  CHECK(doc["coords"]["shape"] == nlohmann::json({n, 2}));
  CHECK(doc["runs"][1]["sources"]["free-energy"]["scores"]["file"] == "scores-free-energy.npy");
  CHECK(doc["runs"][1]["sources"]["free-energy"]["scores"]["row"] == 1);
  // The summaries are the same; the sidecar holds exactly the inline numbers.
  CHECK(doc["summary"] == full["summary"]);
  const std::string bytes = subgoal::read_file((out / "scores-free-energy.npy").string());
  REQUIRE(bytes.size() > 10);
  CHECK(bytes.compare(0, 6, "\x93NUMPY") == 0);
  const std::size_t header = 10 + static_cast<unsigned char>(bytes[8]) + 256u * static_cast<unsigned char>(bytes[9]);
  CHECK(header % 64 == 0);
  CHECK(bytes.find("'shape': (2, " + std::to_string(n) + ")") != std::string::npos);
  REQUIRE(bytes.size() == header + 2 * n * sizeof(double));
  for (std::size_t run = 0; run < 2; ++run)
    for (std::size_t s = 0; s < n; ++s) {
      double v = 0.0;
      std::memcpy(&v, bytes.data() + header + (run * n + s) * sizeof(double), sizeof(double));
      const auto& expected = full["runs"][run]["sources"]["free-energy"]["scores"][s];
      if (expected.is_null())
        CHECK_FALSE(std::isfinite(v));
      else
        CHECK(v == expected.get<double>());
    }
  CHECK(fs::file_size(out / "result.json") < fs::file_size(inline_out / "result.json"));
  fs::remove_all(out);
  fs::remove_all(inline_out);
}

TEST_CASE("reliability: npy headers follow the format (version 1.0, 64-byte aligned)") {
  const std::string one = subgoal::cli::npy_float64(std::vector<double>{1.0, 2.0, 3.0}, {3});
  CHECK(one.find("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }") != std::string::npos);
  CHECK(one.size() == 128 + 24);  // magic, version, length and dict padded to 128 bytes, then 3 doubles
  CHECK(one[127] == '\n');
  const std::string two = subgoal::cli::npy_int32(std::vector<std::int32_t>{1, 2, 3, 4, 5, 6}, {3, 2});
  CHECK(two.find("'shape': (3, 2)") != std::string::npos);
  CHECK_THROWS(subgoal::cli::npy_float64(std::vector<double>{1.0}, {2}));
}

#ifdef SUBGOAL_CLI_BINARY
namespace {

/// Runs the real binary through the shell; returns the exit status.
int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Starts `subgoal ARGS` as a child process (stdout to /dev/null, stderr to `err_log`). A
/// non-empty `fault` is set as SUBGOAL_FAULT (docs/cli-errors.md, "Fault injection"): the child
/// kills itself at that exact event, where a kill from here would have to guess it from the clock.
pid_t spawn(const std::vector<std::string>& args, const std::string& fault = "",
            const std::string& err_log = "/dev/null") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string binary = SUBGOAL_CLI_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (fault.empty())
      ::unsetenv("SUBGOAL_FAULT");
    else
      ::setenv("SUBGOAL_FAULT", fault.c_str(), 1);
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err_log.c_str(), "w", stderr);
    ::execv(SUBGOAL_CLI_BINARY, argv.data());
    std::_Exit(127);
  }
  return pid;
}

/// The child's exit code; -9 when SIGKILL ended it, -1 for any other signal.
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return WTERMSIG(status) == SIGKILL ? -9 : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> sweep_args(const fs::path& out, int seed) {
  return {"compare",
          "--envs",
          "two-rooms,four-rooms",
          "--sources",
          "free-energy,betweenness",
          "--runs",
          "6",
          "--episodes",
          "12",
          "--slips",
          "0,0.33",
          "--seed",
          std::to_string(seed),
          "--threads",
          "2",
          "--no-progress",
          "--out",
          out.string()};
}

/// A resumed set against the uninterrupted `reference`: byte-identical but for the manifests
/// (they record the --out folder), nothing left beside it; both folders are removed.
void check_resumed_set(const fs::path& reference, const fs::path& out) {
  auto expected = snapshot(reference);
  auto got = snapshot(out);
  expected.erase("manifest.json");
  got.erase("manifest.json");
  CHECK(got == expected);
  CHECK(siblings(out).empty());
  fs::remove_all(reference);
  fs::remove_all(out);
}

std::size_t stored_units(const fs::path& out) { return subgoal::cli::count_stored_units(out.string()); }

/// One checkpoint record in the documented format (checkpoint.hpp): index, length, body, then the
/// FNV-1a 64 of those, each integer 8 bytes little-endian. Written here independently of the tool.
std::string checkpoint_record(std::uint64_t index, const std::string& body) {
  std::string out;
  const auto put = [&out](std::uint64_t v) {
    for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  put(index);
  put(body.size());
  out += body;
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : out) h = (h ^ static_cast<std::uint8_t>(c)) * 1099511628211ULL;
  put(h);
  return out;
}

/// The body of record `index` in the first segment of `folder` that holds it.
std::string stored_body(const fs::path& folder, std::uint64_t index) {
  const std::string bytes = subgoal::read_file((folder / "units-0.seg").string());
  const auto get = [&bytes](std::size_t at) {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes[at + k])) << (8 * k);
    return v;
  };
  for (std::size_t at = 0; at + 24 <= bytes.size();) {
    const std::uint64_t length = get(at + 8);
    if (get(at) == index) return bytes.substr(at + 16, length);
    at += 24 + length;
  }
  return {};
}

}  // namespace

TEST_CASE("reliability: a failed write to standard output exits 1 with the reason") {
  const std::string command = std::string(SUBGOAL_CLI_BINARY) + " list > /dev/full 2> /dev/null";
  CHECK(shell(command) == 1);
  const fs::path log = fresh_dir("reliability-stdout.log");
  CHECK(shell(std::string(SUBGOAL_CLI_BINARY) + " list > /dev/full 2> " + log.string()) == 1);
  CHECK(subgoal::read_file(log.string()).find("No space left on device") != std::string::npos);
  fs::remove(log);
  CHECK(shell(std::string(SUBGOAL_CLI_BINARY) + " list > /dev/null") == 0);
}

TEST_CASE("reliability: compare --resume after a kill reuses every stored run and is byte-identical") {
  const fs::path reference = fresh_dir("reliability-resume-ref");
  const fs::path out = fresh_dir("reliability-resume");
  const fs::path log = fresh_dir("reliability-resume.log");
  REQUIRE(wait_for(spawn(sweep_args(reference, 5))) == 0);
  // The sweep kills itself right after storing its 7th run (of 24; two threads, so a second run
  // may land on disk before the kill).
  REQUIRE(wait_for(spawn(sweep_args(out, 5), "unit:7")) == -9);
  const std::size_t stored = stored_units(out);
  CHECK(stored >= 7);
  CHECK(stored <= 8);
  // The units are records of one segment file, whatever their number (once a file each).
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(out.parent_path() / dot_name(out, ".resume")))
    files.push_back(entry.path().filename().string());
  std::sort(files.begin(), files.end());
  CHECK(files == std::vector<std::string>{"configuration.json", "units-0.seg"});
  CHECK_FALSE(fs::exists(out));  // no set yet, and certainly not a partial one
  // A different configuration cannot resume these runs.
  auto other = sweep_args(out, 6);
  other.push_back("--resume");
  CHECK(wait_for(spawn(other)) == 2);
  auto args = sweep_args(out, 5);
  args.push_back("--resume");
  REQUIRE(wait_for(spawn(args, "", log.string())) == 0);
  // The resumed run says how many runs it reused: exactly those stored, none recomputed.
  CHECK(subgoal::read_file(log.string()) ==
        fmt::format("resume: {} of 24 runs reused from the checkpoints, {} computed\n", stored, 24 - stored));
  check_resumed_set(reference, out);
  fs::remove(log);
}

TEST_CASE("reliability: a stored unit filed under another index or damaged is recomputed - not trusted") {
  const fs::path reference = fresh_dir("reliability-unit-ref");
  const fs::path out = fresh_dir("reliability-unit");
  const fs::path log = fresh_dir("reliability-unit.log");
  REQUIRE(wait_for(spawn(sweep_args(reference, 5))) == 0);
  REQUIRE(wait_for(spawn(sweep_args(out, 5), "unit:7")) == -9);
  const fs::path units = out.parent_path() / dot_name(out, ".resume");
  const std::size_t stored = stored_units(out);
  REQUIRE(stored >= 7);
  const std::string run0 = stored_body(units, 0);
  REQUIRE(!run0.empty());
  // Which runs the two threads had stored is up to the scheduler; those at 1 and 2 are lost below.
  const std::size_t kept = stored - !stored_body(units, 1).empty() - !stored_body(units, 2).empty();
  // A later segment: run 0's record filed as run 1's, a record at index 2 that is not CBOR, and a
  // torn record (a kill mid-append) that must be ignored.
  const std::string torn = checkpoint_record(3, run0);
  subgoal::write_file_atomically(
      (units / "units-7.seg").string(),
      checkpoint_record(1, run0) + checkpoint_record(2, "not cbor") + torn.substr(0, torn.size() / 2));
  auto args = sweep_args(out, 5);
  args.push_back("--resume");
  REQUIRE(wait_for(spawn(args, "", log.string())) == 0);
  const std::string err = subgoal::read_file(log.string());
  CHECK(err.find("note: the stored unit 1 is not run 1 of this sweep; recomputed\n") != std::string::npos);
  CHECK(err.find(fmt::format("resume: {} of 24 runs reused from the checkpoints, {} computed\n", kept, 24 - kept)) !=
        std::string::npos);
  check_resumed_set(reference, out);
  fs::remove(log);
}

TEST_CASE("reliability: train --resume after a kill reuses the stored environment and is byte-identical") {
  const fs::path reference = fresh_dir("reliability-train-resume-ref");
  const fs::path out = fresh_dir("reliability-train-resume");
  const fs::path log = fresh_dir("reliability-train-resume.log");
  const auto train_args = [](const fs::path& folder) {
    return std::vector<std::string>{
        "train",      "--envs",       "two-rooms,four-rooms", "--sources", "free-energy", "--runs", "2",
        "--episodes", "10",           "--detection-episodes", "10",        "--threads",   "2",      "--no-progress",
        "--out",      folder.string()};
  };
  REQUIRE(wait_for(spawn(train_args(reference))) == 0);
  REQUIRE(wait_for(spawn(train_args(out), "unit:1")) == -9);  // after the first environment
  CHECK(stored_units(out) == 1);
  CHECK_FALSE(fs::exists(out));
  auto args = train_args(out);
  args.push_back("--resume");
  REQUIRE(wait_for(spawn(args, "", log.string())) == 0);
  // The killed run's lock is taken over (a note), and exactly one environment is reused.
  const std::string note = subgoal::read_file(log.string());
  CHECK(note.find("note: took over the lock of") == 0);
  CHECK(note.substr(note.find('\n') + 1) == "resume: 1 of 2 environments reused from the checkpoints, 1 computed\n");
  check_resumed_set(reference, out);
  fs::remove(log);
}

TEST_CASE(
    "reliability: one writer per result set - a second is refused naming the first - a dead one's lock is taken") {
  const fs::path out = fresh_dir("reliability-lock");
  const fs::path log = fresh_dir("reliability-lock.log");
  const auto args = std::vector<std::string>{"detect", "--env",         "two-rooms", "--episodes",
                                             "3",      "--no-progress", "--out",     out.string()};
  {
    const subgoal::cli::OutputSet holder(out.string());  // this process writes `out` now
    CHECK(fs::exists(out.parent_path() / dot_name(out, ".lock")));
    CHECK(wait_for(spawn(args, "", log.string())) == 2);
    CHECK(subgoal::read_file(log.string()) ==
          fmt::format("error: out: '{}' is being written by another subgoal process (pid {}); wait for it to end, or "
                      "choose another --out\n",
                      out.string(), static_cast<long>(::getpid())));
    CHECK_FALSE(fs::exists(out));
  }
  CHECK_FALSE(fs::exists(out.parent_path() / dot_name(out, ".lock")));  // released and removed
  // A lock file left by a killed process (its pid is gone) is taken over, with a note.
  const pid_t gone = ::fork();
  if (gone == 0) std::_Exit(0);
  wait_for(gone);
  subgoal::write_file_atomically((out.parent_path() / dot_name(out, ".lock")).string(), fmt::format("{}\n", gone));
  REQUIRE(wait_for(spawn(args, "", log.string())) == 0);
  CHECK(subgoal::read_file(log.string())
            .find(fmt::format("note: took over the lock of '{}' left by process {}, which is gone", out.string(),
                              static_cast<long>(gone))) != std::string::npos);
  CHECK(fs::exists(out / "result.json"));
  CHECK(siblings(out).empty());
  fs::remove_all(out);
  fs::remove(log);
}

TEST_CASE("reliability: a folder with a manifest.json that subgoal did not write is not a result set") {
  const fs::path project = fresh_dir("reliability-foreign");
  fs::create_directories(project / "src");
  subgoal::write_file_atomically((project / "manifest.json").string(), "{\"name\": \"my-web-app\"}\n");
  subgoal::write_file_atomically((project / "notes.txt").string(), "notes\n");
  subgoal::write_file_atomically((project / "src" / "main.c").string(), "int main(void) { return 0; }\n");
  const auto before = snapshot(project);
  const fs::path log = fresh_dir("reliability-foreign.log");
  CHECK(wait_for(spawn({"detect", "--env", "two-rooms", "--episodes", "3", "--no-progress", "--out", project.string()},
                       "", log.string())) == 2);
  CHECK(subgoal::read_file(log.string()).find("no manifest.json written by subgoal") != std::string::npos);
  CHECK(snapshot(project) == before);
  // A manifest that is not even JSON is no marker either; subgoal's own manifest is.
  subgoal::write_file_atomically((project / "manifest.json").string(), "tool: subgoal\n");
  CHECK(wait_for(spawn(
            {"detect", "--env", "two-rooms", "--episodes", "3", "--no-progress", "--out", project.string()})) == 2);
  fs::remove_all(project);
  const fs::path own = fresh_dir("reliability-own");
  const auto own_args = std::vector<std::string>{"detect", "--env",         "two-rooms", "--episodes",
                                                 "3",      "--no-progress", "--out",     own.string()};
  REQUIRE(wait_for(spawn(own_args)) == 0);
  CHECK(wait_for(spawn(own_args)) == 0);  // replaces its own previous set
  fs::remove_all(own);
  fs::remove(log);
}

TEST_CASE("reliability: a mount point as --out is refused before any work") {
  // A mount point cannot be renamed, so the commit would fail after all the work. Mounting needs
  // root; elsewhere the case is reported as skipped (SUBGOAL_SKIP, tests/CMakeLists.txt).
  const fs::path point = fresh_dir("reliability-mount");
  fs::create_directories(point);
  if (::geteuid() != 0 || shell("mount -t tmpfs -o size=1m tmpfs " + point.string() + " 2> /dev/null") != 0) {
    MESSAGE("SUBGOAL_SKIP: mounting a tmpfs needs root");
    fs::remove_all(point);
    return;
  }
  const auto r = run_cli({"detect", "--env", "two-rooms", "--episodes", "3", "--out", point.string()});
  CHECK(r.code == 2);
  CHECK(r.err == fmt::format("error: out: '{}' is a mount point, which cannot be replaced as a whole; give a new "
                             "folder inside it, e.g. '{}/results'\n",
                             point.string(), point.string()));
  const auto inside =
      run_cli({"detect", "--env", "two-rooms", "--episodes", "3", "--out", (point / "results").string()});
  CHECK(inside.code == 0);
  CHECK(fs::exists(point / "results" / "result.json"));
  CHECK(shell("umount " + point.string()) == 0);
  fs::remove_all(point);
}

TEST_CASE("reliability: two compare runs on one --out never commit a mixed set - with kills and --resume" *
          doctest::test_suite("slow")) {
  // A (seed 5) and B (seed 1000) start together on one folder, repeatedly, some killed part-way and
  // resumed. Whichever order the machine gives them, the committed set is always one run's whole
  // set: the second writer is refused while the first holds the lock.
  const fs::path ref_a = fresh_dir("reliability-two-a");
  const fs::path ref_b = fresh_dir("reliability-two-b");
  REQUIRE(wait_for(spawn(sweep_args(ref_a, 5))) == 0);
  REQUIRE(wait_for(spawn(sweep_args(ref_b, 1000))) == 0);
  auto set_a = snapshot(ref_a), set_b = snapshot(ref_b);
  set_a.erase("manifest.json");
  set_b.erase("manifest.json");
  const fs::path out = fresh_dir("reliability-two");
  int refused = 0;
  for (int trial = 0; trial < 12; ++trial) {
    CAPTURE(trial);
    const std::string fault = trial % 3 == 0 ? fmt::format("unit:{}", 3 + trial) : "";
    const pid_t a = spawn(sweep_args(out, 5), fault);
    const pid_t b = spawn(sweep_args(out, 1000));
    const int code_a = wait_for(a), code_b = wait_for(b);
    CHECK((code_a == 0 || code_a == 2 || code_a == -9));
    CHECK((code_b == 0 || code_b == 2));
    refused += (code_a == 2) + (code_b == 2);
    if (code_a ==
        -9) {  // A was killed part-way: its resume completes A's set, or is refused if B's checkpoints are there
      auto args = sweep_args(out, 5);
      args.push_back("--resume");
      const int resumed = wait_for(spawn(args));
      CHECK((resumed == 0 || resumed == 2));
    }
    if (fs::exists(out)) {
      auto seen = snapshot(out);
      seen.erase("manifest.json");
      CHECK((seen == set_a || seen == set_b));
    }
  }
  MESSAGE(refused << " of 24 starts refused as second writers");
  fs::remove_all(ref_a);
  fs::remove_all(ref_b);
  fs::remove_all(out);
  std::error_code ec;
  fs::remove_all(out.parent_path() / dot_name(out, ".resume"), ec);
}

TEST_CASE("reliability: SUBGOAL_FAULT is checked before any work") {
  const fs::path out = fresh_dir("reliability-fault-bad");
  const fs::path log = fresh_dir("reliability-fault-bad.log");
  CHECK(wait_for(spawn(sweep_args(out, 5), "unit:x", log.string())) == 2);
  CHECK(subgoal::read_file(log.string()).find("SUBGOAL_FAULT: expected unit:N or file:N with N >= 1") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(out));
  fs::remove(log);
}

TEST_CASE("reliability: kill -9 at every kind of moment never leaves a mixed set - --resume completes it" *
          doctest::test_suite("slow")) {
  const fs::path out = fresh_dir("reliability-kill");
  // The old set (seed 7) and the new one (seed 5), both written to the same folder.
  REQUIRE(wait_for(spawn(sweep_args(out, 5))) == 0);
  const auto new_set = snapshot(out);
  REQUIRE(wait_for(spawn(sweep_args(out, 7))) == 0);
  const auto old_set = snapshot(out);
  REQUIRE(old_set != new_set);
  const std::size_t files = new_set.size();
  REQUIRE(files > 10);
  // Fault points instead of clock times: after the first and the last run stored, at runs in
  // between, and after each of several files of the result set staged.
  std::vector<std::string> faults;
  for (const int unit : {1, 2, 5, 9, 13, 17, 21, 24}) faults.push_back(fmt::format("unit:{}", unit));
  // (the set's files less report.html, which the report writer writes: the last fault point
  // fires after every other file is staged.)
  for (const std::size_t file : {std::size_t{1}, std::size_t{2}, files / 2, files - 1})
    faults.push_back(fmt::format("file:{}", file));
  for (const std::string& fault : faults) {
    CAPTURE(fault);
    // Each trial starts from the old set and kills the new sweep at its fault point.
    REQUIRE(wait_for(spawn(sweep_args(out, 7))) == 0);
    REQUIRE(wait_for(spawn(sweep_args(out, 5), fault)) == -9);
    CHECK(snapshot(out) == old_set);  // killed before the commit: the old set, whole
    auto args = sweep_args(out, 5);
    args.push_back("--resume");
    REQUIRE(wait_for(spawn(args)) == 0);
    CHECK(snapshot(out) == new_set);
    CHECK(siblings(out).empty());
  }
  fs::remove_all(out);
}
#endif

#ifdef SUBGOAL_CLI_BINARY
TEST_CASE(
    "reliability: a write that fails mid-set (like a full disk) exits 1 with the reason - old set kept, runs kept") {
  // The shell's file-size limit (ulimit -f, 1024-byte blocks) stands in for a full disk: with SIGXFSZ
  // ignored (inherited through exec) a write past the limit fails with EFBIG, as one fails with ENOSPC
  // on a full disk. The previous result set must stay as it was, no staging folder may remain, and
  // the completed runs must survive for --resume, which then gives the same bytes as a clean run.
  const fs::path out = fresh_dir("reliability-full");
  const fs::path clean = fresh_dir("reliability-full-clean");
  const std::string binary = SUBGOAL_CLI_BINARY;
  const std::string args =
      " compare --envs two-rooms --sources free-energy --runs 2 --episodes 5 --slips 0 --no-progress --out ";
  REQUIRE(shell(binary + args + out.string() + " > /dev/null 2>&1") == 0);
  const auto before = snapshot(out);
  REQUIRE(before.count("results.json") == 1);
  const fs::path log = fresh_dir("reliability-full.log");
  // A plain `ulimit -f` (SIGXFSZ at its default, which kills) and one with the signal ignored by
  // the caller give the same documented exit 1: the tool ignores SIGXFSZ itself.
  for (const std::string limit : {"ulimit -f 16; ", "trap '' XFSZ; ulimit -f 16; "}) {
    CAPTURE(limit);
    CHECK(shell(limit + binary + args + out.string() + " --seed 2 > /dev/null 2> " + log.string()) == 1);
    const std::string message = subgoal::read_file(log.string());
    CHECK(message.find("cannot write") != std::string::npos);
    CHECK(message.find("File too large") != std::string::npos);  // the operating system's reason
    CHECK(snapshot(out) == before);                              // the old set, whole
  }
  const std::vector<std::string> beside = siblings(out);
  for (const auto& name : beside) CHECK(name.find(".tmp-") == std::string::npos);            // no staging left
  CHECK(std::find(beside.begin(), beside.end(), dot_name(out, ".resume")) != beside.end());  // the runs
  // Nothing computed is lost: --resume writes the set, byte-identical to an uninterrupted run.
  REQUIRE(shell(binary + args + out.string() + " --seed 2 --resume > /dev/null 2>&1") == 0);
  REQUIRE(shell(binary + args + clean.string() + " --seed 2 > /dev/null 2>&1") == 0);
  CHECK(subgoal::read_file((out / "results.json").string()) == subgoal::read_file((clean / "results.json").string()));
  CHECK(subgoal::read_file((out / "results.csv").string()) == subgoal::read_file((clean / "results.csv").string()));
  fs::remove_all(out);
  fs::remove_all(clean);
  fs::remove(log);
}
#endif

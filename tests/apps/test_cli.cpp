// The CLI, in-process: subcommands, output files, exit codes and error messages.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/io.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/room_generator.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

using subgoal::testing::fresh_dir;
using Result = subgoal::testing::CliResult;

namespace {
const auto& cli = subgoal::testing::run_cli;

}  // namespace

TEST_CASE("cli: list shows every built-in room and the registered sources") {
  const Result r = cli({"list"});
  CHECK(r.code == 0);
  for (const char* name : {"two-rooms-v1", "three-rooms-v1", "four-rooms-v1", "transfer-rooms-v1", "teleport-rooms-v1",
                           "hallway-v1", "nine-rooms-v1", "free-energy", "paper-literal"})
    CHECK(r.out.find(name) != std::string::npos);
  const Result j = cli({"list", "--format", "json"});
  REQUIRE(j.code == 0);
  const json doc = json::parse(j.out);
  CHECK(doc["environments"].size() == 7);
  CHECK(doc["sources"].size() >= 1);
}

namespace {
// The names a generated-map syntax stands for, with sample numbers: "rooms:RxC[:seed=N]" gives
// rooms:12x14 and rooms:12x14:seed=3; "open-1e4, open-1e5" gives both aliases.
std::vector<std::string> sample_names(std::string syntax) {
  const auto fill = [](std::string text) {
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"RxC", "12x14"}, {"A..B", "4..6"}, {"=N", "=3"}, {"NAME", "four-rooms"}})
      for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
        text.replace(at, from.size(), to);
    return text;
  };
  std::vector<std::string> names;
  std::stringstream in(syntax);
  for (std::string item; std::getline(in, item, ',');) {
    item.erase(0, item.find_first_not_of(' '));
    const std::size_t optional = item.find('[');
    if (optional == std::string::npos) {
      names.push_back(fill(item));
      continue;
    }
    names.push_back(fill(item.substr(0, optional)));
    names.push_back(fill(item.substr(0, optional) + item.substr(optional + 1, item.find(']') - optional - 1)));
  }
  return names;
}
}  // namespace

TEST_CASE("cli: list shows the generated map families with their syntax in the table and in JSON") {
  const Result r = cli({"list"});
  REQUIRE(r.code == 0);
  CHECK(r.out.find("generated map") != std::string::npos);
  const json doc = json::parse(cli({"list", "--format", "json"}).out);
  REQUIRE(doc.contains("generated_maps"));
  std::vector<std::string> listed;
  for (const json& family : doc["generated_maps"]) listed.push_back(family["syntax"].get<std::string>());
  for (const char* syntax :
       {"rooms-v1:seed=N", "rooms-v1:seeds=A..B", "rooms-v1:dev", "rooms-v1:test", "open:RxC", "rooms:RxC[:seed=N]",
        "open-1e4, open-1e5, open-1e6", "rooms-1e4, rooms-1e5, rooms-1e6[:seed=N]"}) {
    CAPTURE(syntax);
    CHECK(std::find(listed.begin(), listed.end(), syntax) != listed.end());
    CHECK(r.out.find(syntax) != std::string::npos);
  }
  REQUIRE(doc["generated_maps"].size() == subgoal::generated_map_families().size());
  for (const json& family : doc["generated_maps"]) {
    const std::string syntax = family["syntax"].get<std::string>();
    CAPTURE(syntax);
    CHECK(!family["summary"].get<std::string>().empty());
    CHECK(r.out.find(family["summary"].get<std::string>()) != std::string::npos);
    const bool one_map = family["accepted_by"] == json::array({"--env", "--envs"});
    CHECK((one_map || family["accepted_by"] == json::array({"--envs"})));
    // Every listed form is one the parsers accept: a single map's name resolves, a list expands.
    for (const std::string& name : sample_names(syntax)) {
      CAPTURE(name);
      if (one_map)
        CHECK_NOTHROW(subgoal::canonical_room_name(name));
      else
        CHECK(!subgoal::expand_generated_rooms(name).empty());
    }
  }
}

TEST_CASE("cli: --help on every subcommand exits 0 and documents its options") {
  CHECK(cli({"--help"}).code == 0);
  for (const auto& command : subgoal::cli::commands()) {
    CAPTURE(command.name);
    const Result r = cli({command.name, "--help"});
    CHECK(r.code == 0);
    CHECK(r.out.find("--") != std::string::npos);
  }
  CHECK(cli({"detect", "--help"}).out.find("--episodes") != std::string::npos);
}

TEST_CASE("cli: detect reproduces the golden run's first episodes and writes its files") {
  const fs::path dir = fresh_dir("detect");
  const Result r = cli(
      {"detect", "--env", "two-rooms", "--episodes", "5", "--seed", "1", "--format", "json", "--out", dir.string()});
  REQUIRE(r.code == 0);
  const json doc = json::parse(r.out);
  const json golden =
      json::parse(subgoal::read_file(std::string(SUBGOAL_GOLDEN_DIR) + "/two_rooms_seed1_epsconst_history.json"));
  const auto& history = doc["runs"][0]["sources"]["free-energy"]["history"];
  REQUIRE(history.size() == 5);
  for (int e = 0; e < 5; ++e) {
    CAPTURE(e);
    CHECK(history[e]["subgoals"] == golden["history"][e]["subgoals"]);
    CHECK(history[e]["threshold"] == golden["history"][e]["otsu_threshold"]);
  }
  // Per-state arrays live in .npy sidecars (docs/result-format.md): 101 states of two-rooms.
  CHECK(doc["runs"][0]["sources"]["free-energy"]["scores"]["file"] == "scores-free-energy.npy");
  CHECK(doc["coords"]["shape"][0] == 101);
  CHECK(fs::exists(dir / "scores-free-energy.npy"));
  CHECK(doc["runs"][0]["sources"]["free-energy"]["diagnostics"].contains("m_star_aggregation"));
  CHECK(fs::exists(dir / "result.json"));
  CHECK(fs::exists(dir / "manifest.json"));
  REQUIRE(fs::exists(dir / "heatmap-free-energy.png"));
  std::ifstream png(dir / "heatmap-free-energy.png", std::ios::binary);
  char signature[8] = {};
  png.read(signature, 8);
  CHECK(std::string(signature + 1, 3) == "PNG");
  const json manifest = json::parse(subgoal::read_file((dir / "manifest.json").string()));
  CHECK(manifest["command"] == "detect");
  CHECK(manifest["config"]["seed"] == 1);
  CHECK(manifest["argv"][0] == "detect");
  // No temporary files are left behind.
  for (const auto& entry : fs::directory_iterator(dir))
    CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("cli: kernel=fast where the fast kernel cannot run says so, runs the exact kernel, and records it") {
  const std::vector<std::string> run = {"detect", "--env", "two-rooms", "--episodes", "4",
                                        "--runs", "2",     "--format",  "csv",        "--no-progress"};
  auto with = [&](std::vector<std::string> extra, const fs::path& out) {
    std::vector<std::string> args = run;
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", out.string(), "--figure-format", "svg"});
    return cli(args);
  };
  const fs::path exact_dir = fresh_dir("kernel-exact"), off_dir = fresh_dir("kernel-off"),
                 fast_dir = fresh_dir("kernel-fast");
  const Result exact = with({}, exact_dir);
  REQUIRE(exact.code == 0);
  CHECK(exact.err.find("kernel") == std::string::npos);
  CHECK_FALSE(json::parse(subgoal::read_file((exact_dir / "manifest.json").string())).contains("free_energy_kernel"));

  ::setenv("SUBGOAL_FAST_KERNEL", "off", 1);
  const Result off = with({"--param", "free-energy.kernel=fast"}, off_dir);
  ::unsetenv("SUBGOAL_FAST_KERNEL");
  REQUIRE(off.code == 0);
  CHECK(off.err.find("note: kernel=fast was asked for free-energy, but SUBGOAL_FAST_KERNEL=off is set: the exact "
                     "kernel runs") != std::string::npos);
  const json manifest = json::parse(subgoal::read_file((off_dir / "manifest.json").string()));
  CHECK(manifest["free_energy_kernel"].get<std::string>().rfind("exact: kernel=fast was asked", 0) == 0);
  CHECK(off.out == exact.out);  // the exact kernel's bits: every metric of every run
  CHECK(subgoal::read_file((off_dir / "scores-free-energy.npy").string()) ==
        subgoal::read_file((exact_dir / "scores-free-energy.npy").string()));

  if (subgoal::fast_kernel_available()) {  // this CPU runs it: no note, the manifest says fast
    const Result fast = with({"--param", "free-energy.kernel=fast"}, fast_dir);
    REQUIRE(fast.code == 0);
    CHECK(fast.err.find("note: kernel=fast") == std::string::npos);
    CHECK(json::parse(subgoal::read_file((fast_dir / "manifest.json").string()))["free_energy_kernel"] == "fast");
  }
  for (const fs::path& d : {exact_dir, off_dir, fast_dir}) fs::remove_all(d);
}

TEST_CASE("cli: a large map generated by name is recorded by name and hash, a map file by its text") {
  const fs::path named = fresh_dir("large-named"), file_dir = fresh_dir("large-file");
  const Result r = cli({"detect", "--env", "rooms:19x29:seed=3", "--episodes", "2", "--no-progress", "--figure-format",
                        "svg", "--out", named.string()});
  REQUIRE(r.code == 0);
  const json maps = json::parse(subgoal::read_file((named / "manifest.json").string()))["config"]["maps"];
  REQUIRE(maps.size() == 1);
  CHECK(maps[0]["name"] == "rooms:19x29:seed=3");
  CHECK(maps[0]["generated"] == true);
  CHECK_FALSE(maps[0].contains("text"));
  const std::string text = subgoal::load_large_map("rooms:19x29:seed=3").to_text();
  CHECK(maps[0]["text_fnv1a64"] == fmt::format("{:016x}", subgoal::cli::fnv1a64(text)));
  // A file that carries a large map's name but not its generator's text keeps its text.
  fs::create_directories(file_dir);
  std::string changed = text;
  changed[changed.rfind('.')] = '#';  // one more wall cell
  { std::ofstream(file_dir / "map.txt") << changed; }
  const Result f = cli({"detect", "--map", (file_dir / "map.txt").string(), "--episodes", "2", "--no-progress",
                        "--figure-format", "svg", "--out", (file_dir / "out").string()});
  REQUIRE(f.code == 0);
  const json file_maps =
      json::parse(subgoal::read_file((file_dir / "out" / "manifest.json").string()))["config"]["maps"];
  CHECK(file_maps[0]["name"] == "rooms:19x29:seed=3");
  CHECK(file_maps[0].contains("text"));
  CHECK_FALSE(file_maps[0].contains("generated"));
  fs::remove_all(named);
  fs::remove_all(file_dir);
}

TEST_CASE("cli: compare keeps a large map's per-state arrays in .npy sidecars and a small map's inline") {
  // open:300x300 has 90,000 states, above the inline limit of 65,536; two-rooms stays inline.
  const fs::path dir = fresh_dir("compare-sidecars");
  const Result r =
      cli({"compare", "--envs", "two-rooms,open:300x300", "--sources", "free-energy,random", "--slips", "0,0.5",
           "--runs", "2", "--episodes", "2", "--no-progress", "--figure-format", "png", "--out", dir.string()});
  REQUIRE(r.code == 0);
  const json doc = json::parse(subgoal::read_file((dir / "results.json").string()));
  REQUIRE(doc["runs"].size() == 8);
  CHECK(doc["coords"].size() == 1);
  const json& coords = doc["coords"]["open:300x300"];
  const std::string stem = coords["file"].get<std::string>().substr(std::string("coords-").size());
  CHECK(coords["shape"] == json({90000, 2}));
  for (const json& run : doc["runs"]) {
    CAPTURE(run["env"]);
    const json& fe = run["sources"]["free-energy"];
    if (run["env"] == "two-rooms-v1") {
      CHECK(fe["scores"].is_array());
      CHECK(fe["scores"].size() == 101);
      continue;
    }
    const std::string infix = stem.substr(0, stem.size() - 4) + "-p" + (run["slip"] == 0 ? "0" : "0.5") + "-";
    CHECK(fe["scores"] == json({{"file", "scores-" + infix + "free-energy.npy"}, {"row", run["run"]}}));
    CHECK(fe["diagnostics"]["evaluations"]["file"] == "diagnostics-" + infix + "free-energy-evaluations.npy");
    CHECK(run["sources"]["random"]["scores"]["file"] == "scores-" + infix + "random.npy");
    const std::string npy = subgoal::read_file((dir / fe["scores"]["file"].get<std::string>()).string());
    CHECK(npy.find("'shape': (2, 90000)") != std::string::npos);
    CHECK(npy.size() > 2 * 90000 * 8);
  }
  CHECK(fs::exists(dir / coords["file"].get<std::string>()));
  fs::remove_all(dir);
}

TEST_CASE("cli: the table output names the subgoals and the scores") {
  const Result r = cli({"detect", "--env", "four-rooms", "--episodes", "3", "--runs", "2", "--no-progress"});
  REQUIRE(r.code == 0);
  CHECK(r.out.find("free-energy on four-rooms-v1") != std::string::npos);
  CHECK(r.out.find("F1@1") != std::string::npos);
  CHECK(r.out.find("how the subgoals evolved") != std::string::npos);
}

TEST_CASE("cli: bad arguments exit 2 with a one-line message naming the parameter, and write nothing") {
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"detect", "--env", "no-such-room"}, "env"},
      {{"detect", "--env", "two-rooms", "--source", "no-such-source"}, "source"},
      {{"detect", "--env", "two-rooms", "--slip", "1.5"}, "slip"},
      {{"detect", "--env", "two-rooms", "--slip", "-0.1"}, "[0, 1]"},
      {{"detect", "--env", "two-rooms", "--episodes", "0"}, "episodes"},
      {{"detect", "--env", "two-rooms", "--runs", "0"}, "runs"},
      {{"detect", "--env", "two-rooms", "--param", "alpha=0"}, "alpha"},
      {{"detect", "--env", "two-rooms", "--param", "beta=-1"}, "beta"},
      {{"detect", "--env", "two-rooms", "--param", "no-such-key=1"}, "no-such-key"},
      {{"detect", "--env", "two-rooms", "--schedule", "fast"}, "schedule"},
      {{"detect", "--env", "two-rooms", "--format", "xml"}, "format"},
      {{"detect", "--env", "two-rooms", "--epsilon", "2"}, "epsilon"},
      {{"detect"}, "env"},
      {{"detect", "--env", "two-rooms", "--map", "x.map"}, "env"},
      {{"detect", "--env", "two-rooms", "--no-such-flag"}, "no-such-flag"},
      {{"compare", "--envs", "two-rooms,nowhere"}, "envs"},
      {{"compare", "--slips", "0.1,x"}, "slips"},
      {{"compare", "--sources", "free-energy", "--checkpoints", "99", "--episodes", "5"}, "checkpoints"},
      // 600 x (500 + 1) states could be observed on a 10^6-state map: beyond the eigen-solver.
      {{"detect", "--env", "open-1e6", "--source", "eigenoptions", "--episodes", "600"},
       "eigenoptions: the run's experience can reach 300600 distinct states"},
      {{"compare", "--envs", "none,rooms-1e6", "--sources", "covering-options", "--episodes", "5", "--max-steps",
        "60000"},
       "covering-options: the run's experience can reach 300005 distinct states"},
      {{"train", "--envs", "none,rooms-1e6", "--sources", "eigenoptions", "--detection-episodes", "600"},
       "eigenoptions: the run's experience can reach"},
      {{"no-such-command"}, "no-such-command"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    const fs::path dir = fresh_dir("bad");
    if (args.size() > 1 && args[0] != "no-such-command") {
      args.push_back("--out");
      args.push_back(dir.string());
    }
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    CAPTURE(joined);
    const Result r = cli(args);
    CAPTURE(r.err);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(r.err.find(c.expected) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir));
  }
}

TEST_CASE("cli: a malformed map file is reported with file, line and column") {
  const fs::path dir = fresh_dir("badmap");
  fs::create_directories(dir);
  const std::string path = (dir / "bad.map").string();
  subgoal::write_file_atomically(path, "#####\n#S.G#\n#.x.#\n#####\n");
  const Result r = cli({"detect", "--map", path, "--out", (dir / "out").string()});
  CHECK(r.code == 2);
  CHECK(r.err.find(path + ":3:3:") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST_CASE("cli: compare gives identical results whatever the thread count") {
  const fs::path one = fresh_dir("compare1"), two = fresh_dir("compare2");
  const std::vector<std::string> base = {"compare",
                                         "--envs",
                                         "two-rooms,hallway",
                                         "--sources",
                                         "free-energy,oracle,random",
                                         "--slips",
                                         "0,0.33",
                                         "--runs",
                                         "3",
                                         "--episodes",
                                         "4",
                                         "--no-progress"};
  auto with = [&](const fs::path& dir, const char* threads) {
    auto args = base;
    args.insert(args.end(), {"--threads", threads, "--out", dir.string()});
    return cli(args);
  };
  const Result a = with(one, "1"), b = with(two, "2");
  REQUIRE(a.code == 0);
  REQUIRE(b.code == 0);
  auto table = [](const std::string& out) { return out.substr(0, out.find("wrote ")); };
  CHECK(table(a.out) == table(b.out));
  const json ra = json::parse(subgoal::read_file((one / "results.json").string()));
  const json rb = json::parse(subgoal::read_file((two / "results.json").string()));
  CHECK(ra["metrics"] == rb["metrics"]);
  CHECK(ra["runs"] == rb["runs"]);
  CHECK(ra["metrics"].size() == 2 * 2 * 3);
  CHECK(fs::exists(one / "results.csv"));
  CHECK(fs::exists(one / "manifest.json"));
  CHECK(fs::exists(one / "figure-two-rooms-v1-p0.33.png"));
  // Figure and report bytes do not depend on the thread count either.
  for (const char* f :
       {"figure-two-rooms-v1-p0.33.png", "figure-two-rooms-v1-p0.33.svg", "figure-hallway-v1-p0.png", "report.html"})
    CHECK(subgoal::read_file((one / f).string()) == subgoal::read_file((two / f).string()));
  // The oracle is the ceiling: it hits every doorway.
  for (const auto& row : ra["metrics"])
    if (row["source"] == "oracle") CHECK(row["recall_r0"]["mean"] == 1.0);
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST_CASE("cli: list --params lists what --param accepts, for every source") {
  // The listing and the reader come from one table per config: every listed key is accepted by
  // --param at its listed default, and a key that is not listed is rejected naming the known ones.
  const json sources = json::parse(cli({"list", "--format", "json"}).out)["sources"];
  REQUIRE(sources.size() >= 13);
  for (const auto& source : sources) {
    const std::string name = source["name"];
    CAPTURE(name);
    const Result text = cli({"list", "--params", name});
    REQUIRE(text.code == 0);
    const Result listed = cli({"list", "--params", name, "--format", "json"});
    REQUIRE(listed.code == 0);
    const json params = json::parse(listed.out);
    for (const auto& p : params) {
      const std::string key = p["key"];
      CAPTURE(key);
      CHECK(text.out.find("  " + key + "=") != std::string::npos);
      CHECK_FALSE(std::string(p["allowed"]).empty());
      CHECK_FALSE(std::string(p["help"]).empty());
      const Result accepted = cli({"detect", "--env", "two-rooms", "--source", name, "--episodes", "1", "--param",
                                   name + "." + key + "=" + std::string(p["default"])});
      CAPTURE(accepted.err);
      CHECK(accepted.code == 0);
    }
    const Result unknown =
        cli({"detect", "--env", "two-rooms", "--source", name, "--episodes", "1", "--param", name + ".no-such-key=1"});
    CHECK(unknown.code == 2);
    if (!params.empty()) CHECK(unknown.err.find(std::string(params[0]["key"])) != std::string::npos);
  }
  const Result bad = cli({"list", "--params", "no-such-source"});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("free-energy") != std::string::npos);  // the known sources
  CHECK(bad.out.empty());
}

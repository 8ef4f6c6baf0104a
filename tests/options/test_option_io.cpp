// Options as JSON: round trips, the recorded fields, and every way a file can be wrong.
#include <filesystem>
#include <limits>
#include <string>

#include <unistd.h>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/option_io.hpp"
#include "subgoal/options/option_policy.hpp"

using namespace subgoal;
using namespace subgoal::options;
using namespace subgoal::options::testing;
using nlohmann::json;

namespace {

/// The four-rooms hallway options with planned policies.
OptionSet hallway_options(const GridWorld& env) {
  BuiltOptions built = build_options(oracle_subgoals(env), model_transition_counts(env), env.map().goal(), 4);
  plan_option_policies(env, built.options);
  return built.options;
}

}  // namespace

TEST_CASE("JSON round trip: same text, same initiation sets, termination and greedy policies") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  const OptionSet original = hallway_options(env);
  const std::string text = options_to_json(original, env.map());
  const OptionSet loaded = options_from_json(text, "<test>", &env.map());
  CHECK(options_to_json(loaded, env.map()) == text);
  REQUIRE(loaded.size() == original.size());
  for (OptionId o = 0; o < original.size(); ++o) {
    CAPTURE(o);
    CHECK(loaded[o].name() == original[o].name());
    CHECK(loaded[o].subgoal() == original[o].subgoal());
    CHECK(loaded[o].initiation_set() == original[o].initiation_set());
    CHECK(loaded[o].termination_probabilities() == original[o].termination_probabilities());
    for (StateId s : original[o].initiation_set()) CHECK(loaded[o].greedy_actions(s) == original[o].greedy_actions(s));
  }
}

TEST_CASE("the JSON records the map text, the actions, the state table and the greedy actions") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  const json doc = json::parse(options_to_json(hallway_options(env), env.map()));
  CHECK(doc["format"] == "subgoal-options");
  CHECK(doc["format_version"] == 2);
  CHECK(doc["map"]["name"] == "four-rooms-v1");
  CHECK(doc["map"]["text"] == env.map().to_text());
  CHECK(doc["map"]["num_states"] == 104);
  CHECK(doc["map"]["start"] == json::array({1, 1}));
  CHECK(doc["map"]["goal"] == json::array({11, 11}));
  REQUIRE(doc["actions"].size() == 4);
  CHECK(doc["actions"][3] == json({{"id", 3}, {"name", "right"}, {"move", {0, 1}}}));
  REQUIRE(doc["states"].size() == 104);
  CHECK(doc["states"][0] == json::array({1, 1}));
  CHECK(doc["states"][103] == json::array({11, 11}));
  CHECK(doc["slip"].is_null());  // not given: not known
  CHECK(doc["source"]["name"] == "unspecified");
  REQUIRE(doc["options"].size() == 4);
  const json& top = doc["options"][0];
  CHECK(top["subgoal"]["cell"] == json::array({3, 6}));
  CHECK(top["initiation"].size() == 57);
  CHECK(top["termination"].size() == 104);
  CHECK(top["values"].is_null());
  CHECK(top["policy"].size() == 57);  // one row per state where the policy acts
  // The cell left of the top hallway, (3,5), moves right.
  const StateId left_of_hallway = *env.map().state_at({3, 5});
  bool found = false;
  for (const json& row : top["policy"])
    if (row["state"] == left_of_hallway) {
      found = true;
      CHECK(row["actions"] == json::array({3}));
    }
  CHECK(found);
}

TEST_CASE("the slip, the source, its parameters and the values round-trip through option_file_from_json") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  OptionSet set = hallway_options(env);
  OptionExportInfo info;
  info.slip = 0.25;
  info.provenance = {"test", "ground-truth", {{"nu", "0.5"}}, {{"seed", "7"}}};
  for (int i = 0; i < set.num_extended(); ++i) info.values.push_back(std::vector<double>(104, 0.5 * i - 1.0));
  const std::string text = options_to_json(set, env.map(), info);
  const OptionFile file = option_file_from_json(text, "<test>");
  CHECK(file.format_version == 2);
  CHECK(file.map->to_text() == env.map().to_text());
  CHECK(file.info.slip == 0.25);
  CHECK(file.info.provenance.producer == "test");
  CHECK(file.info.provenance.name == "ground-truth");
  CHECK(file.info.provenance.parameters == ParamMap{{"nu", "0.5"}});
  CHECK(file.info.provenance.settings == ParamMap{{"seed", "7"}});
  CHECK(file.info.values == info.values);
  CHECK(options_to_json(file.options, *file.map, file.info) == text);
  SUBCASE("inconsistent export info is refused") {
    OptionExportInfo bad = info;
    bad.slip = 1.5;
    CHECK_THROWS_AS(options_to_json(set, env.map(), bad), ConfigError);
    bad = info;
    bad.values.pop_back();
    CHECK_THROWS_AS(options_to_json(set, env.map(), bad), ConfigError);
    bad = info;
    bad.values[0][3] = std::numeric_limits<double>::infinity();
    CHECK_THROWS_AS(options_to_json(set, env.map(), bad), ConfigError);
  }
}

TEST_CASE("version 1 files written by 0.1.0 still load with options_from_json") {
  const GridMap map = load_benchmark_room("two-rooms");
  const std::string text = read_file(SUBGOAL_SOURCE_DIR "/tests/fuzz/corpus/options_json/v1-free-energy.json");
  const OptionSet set = options_from_json(text, "v1", &map);
  const json doc = json::parse(text);
  REQUIRE(set.num_extended() == static_cast<int>(doc["options"].size()));
  REQUIRE(set.num_extended() > 0);
  const json& first = doc["options"][0];
  CHECK(set[4].name() == first["name"]);
  CHECK(set[4].initiation_set() == first["initiation"].get<std::vector<StateId>>());
  CHECK(set[4].termination_probabilities() == first["termination"].get<std::vector<double>>());
  // The same options written again are version 2, and read back to the same set.
  CHECK(options_from_json(options_to_json(set, map), "v2", &map) == set);
  // A version 1 file has no map text: the full-record reader refuses it, naming the way out.
  try {
    (void)option_file_from_json(text, "v1");
    FAIL("no exception");
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()).find("load_options") != std::string::npos);
  }
  const GridMap other = load_benchmark_room("four-rooms");
  CHECK_THROWS_AS(options_from_json(text, "v1", &other), ConfigError);
}

TEST_CASE("a custom option with stochastic termination round-trips") {
  const GridMap map = corridor_map();
  const OptionSet set = corridor_options();
  const std::string text = options_to_json(set, map);
  const OptionSet loaded = options_from_json(text);
  CHECK(loaded[5].name() == "east");
  CHECK(loaded[5].subgoal() == -1);
  CHECK(loaded[5].termination(2) == 0.5);
  CHECK(loaded == set);  // deterministic policies: the greedy export loses nothing
  CHECK(options_to_json(loaded, map) == text);
}

TEST_CASE("save_options and load_options go through a file") {
  const GridMap map = corridor_map();
  const auto path =
      (std::filesystem::temp_directory_path() / ("subgoal-test-options-" + std::to_string(::getpid()) + ".json"))
          .string();
  save_options(path, corridor_options(), map);
  CHECK(load_options(path, &map) == corridor_options());
  std::filesystem::remove(path);
  CHECK_THROWS_AS(load_options(path), Error);
}

TEST_CASE("malformed option files are rejected with the field that is wrong") {
  const GridMap map = corridor_map();
  const std::string good = options_to_json(corridor_options(), map);
  auto broken = [&](auto edit) {
    json doc = json::parse(good);
    edit(doc);
    return doc.dump();
  };
  SUBCASE("not JSON: line and column") {
    try {
      options_from_json("{\n  \"format\": ,\n}", "bad.json");
      FAIL("no exception");
    } catch (const ParseError& e) {
      CHECK(e.file() == "bad.json");
      CHECK(e.line() == 2);
    }
  }
  SUBCASE("a number beyond a double (1e400) is a ParseError naming the file, not a raw library exception") {
    std::string text = good;
    text.insert(text.rfind('}'), ", \"extra\": 1e400");
    try {
      options_from_json(text, "huge.json");
      FAIL("no exception");
    } catch (const ParseError& e) {
      CHECK(std::string(e.what()).rfind("huge.json: malformed JSON: ", 0) == 0);
      CHECK(std::string(e.what()).find("number overflow") != std::string::npos);
    }
  }
  SUBCASE("wrong format name: an error of the whole document, so no line and column") {
    try {
      options_from_json(broken([](json& d) { d["format"] = "other"; }), "opts.json");
      FAIL("no exception");
    } catch (const ParseError& e) {
      CHECK(e.line() == 0);
      CHECK(std::string(e.what()).rfind("opts.json: ", 0) == 0);
    }
  }
  SUBCASE("a missing field names it") {
    try {
      options_from_json(broken([](json& d) { d["options"][0].erase("initiation"); }));
      FAIL("no exception");
    } catch (const ParseError& e) {
      CHECK(std::string(e.what()).find("initiation") != std::string::npos);
    }
  }
  SUBCASE("a state id out of range") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["initiation"][0] = 99; })), ParseError);
  }
  SUBCASE("a termination vector of the wrong size") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["termination"].erase(0); })), ParseError);
  }
  SUBCASE("a beta above 1") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][1]["termination"][0] = 1.5; })), ParseError);
  }
  SUBCASE("an action out of range") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["policy"][0]["actions"][0] = 4; })),
                    ParseError);
  }
  SUBCASE("format versions this library does not read") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["format_version"] = 3; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d.erase("format_version"); })), ParseError);
  }
  SUBCASE("map text that does not parse, or disagrees with the recorded map") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["map"]["text"] = "name x\n#S#\n"; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["map"]["rows"] = 4; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["map"]["goal"] = json::array({1, 4}); })), ParseError);
  }
  SUBCASE("a state table or action encoding that is not the map's") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["states"][2] = json::array({1, 1}); })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["states"].erase(4); })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) {
                      d["actions"][0]["move"] = json::array({1, 0});
                    })),
                    ParseError);
  }
  SUBCASE("a subgoal cell that is not its state's, unsorted initiation, repeated policy rows") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["subgoal"]["cell"][1] = 1; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["initiation"] = {1, 0}; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["policy"][1]["state"] = 0; })), ParseError);
  }
  SUBCASE("a slip outside [0, 1], an unknown key, values of the wrong size") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["slip"] = -0.1; })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["optoins"] = json::array(); })), ParseError);
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["options"][0]["values"] = {1.0}; })), ParseError);
  }
  SUBCASE("written for another map") {
    const GridMap other = load_benchmark_room("two-rooms");
    CHECK_THROWS_AS(options_from_json(good, "<x>", &other), ConfigError);
    CHECK_THROWS_AS(options_to_json(corridor_options(), other), ConfigError);
  }
}

TEST_CASE("the fuzz corpus: version 2 files load, broken ones and version 1 (for the full record) are rejected") {
  const std::string dir = SUBGOAL_SOURCE_DIR "/tests/fuzz/corpus/options_json/";
  for (const char* name : {"v2-ground-truth.json", "v2-empty.json"}) {
    CAPTURE(name);
    const OptionFile file = option_file_from_json(read_file(dir + name), name);
    CHECK(file.map->name() == "two-rooms-v1");
    CHECK(options_to_json(file.options, *file.map, file.info) ==
          options_to_json(option_file_from_json(options_to_json(file.options, *file.map, file.info)).options, *file.map,
                          file.info));
  }
  for (const char* name : {"v2-newer-version.json", "v2-table-mismatch.json", "v2-map-without-goal.json",
                           "v1-body-as-v2.json", "array.json", "truncated.json"}) {
    CAPTURE(name);
    CHECK_THROWS_AS(options_from_json(read_file(dir + name), name), ParseError);
    CHECK_THROWS_AS(option_file_from_json(read_file(dir + name), name), ParseError);
  }
  for (const char* name : {"v1-free-energy.json", "v1-ground-truth.json"}) {
    CAPTURE(name);
    CHECK_NOTHROW((void)options_from_json(read_file(dir + name), name));
    CHECK_THROWS_AS(option_file_from_json(read_file(dir + name), name), ParseError);
  }
}

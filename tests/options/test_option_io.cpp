// Options as JSON: round trips, the recorded fields, and every way a file can be wrong.
#include <filesystem>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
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

TEST_CASE("the JSON records the map, the cells and the greedy actions") {
  const GridWorld env(load_benchmark_room("four-rooms"));
  const json doc = json::parse(options_to_json(hallway_options(env), env.map()));
  CHECK(doc["format"] == "subgoal-options");
  CHECK(doc["version"] == 1);
  CHECK(doc["map"]["name"] == "four-rooms-v1");
  CHECK(doc["map"]["num_states"] == 104);
  CHECK(doc["map"]["goal"] == json::array({11, 11}));
  REQUIRE(doc["options"].size() == 4);
  const json& top = doc["options"][0];
  CHECK(top["subgoal"]["cell"] == json::array({3, 6}));
  CHECK(top["initiation"].size() == 57);
  CHECK(top["termination"].size() == 104);
  CHECK(top["policy"].size() == 57);  // one row per state where the policy acts
  // The cell left of the top hallway, (3,5), moves right.
  bool found = false;
  for (const json& row : top["policy"])
    if (row["cell"] == json::array({3, 5})) {
      found = true;
      CHECK(row["actions"] == json::array({3}));
    }
  CHECK(found);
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
  const auto path = (std::filesystem::temp_directory_path() / "subgoal-test-options.json").string();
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
  SUBCASE("wrong format name") {
    CHECK_THROWS_AS(options_from_json(broken([](json& d) { d["format"] = "other"; })), ParseError);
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
  SUBCASE("written for another map") {
    const GridMap other = load_benchmark_room("two-rooms");
    CHECK_THROWS_AS(options_from_json(good, "<x>", &other), ConfigError);
    CHECK_THROWS_AS(options_to_json(corridor_options(), other), ConfigError);
  }
}

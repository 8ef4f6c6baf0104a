// Oracle and random: the ceiling and the chance level.
#include <doctest/doctest.h>

#include <set>

#include "helpers.hpp"
#include "subgoal/baselines/reference_sources.hpp"
#include "subgoal/baselines/visit_frequency.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

TEST_CASE("oracle: one subgoal per doorway on the benchmark rooms") {
  for (std::string_view name : {"two-rooms", "four-rooms", "nine-rooms", "hallway"}) {
    const auto map = std::make_shared<const GridMap>(load_benchmark_room(name));
    OracleSource oracle(test::context_for(map));
    test::feed_path(oracle, {map->start()});
    INFO(name);
    CHECK(oracle.subgoals().size() == map->bottleneck_groups().size());
    for (std::size_t g = 0; g < map->bottleneck_groups().size(); ++g) {
      // NMS keeps a group's lowest id (equal scores within the radius).
      CHECK(std::find(oracle.subgoals().begin(), oracle.subgoals().end(), map->bottleneck_groups()[g].front()) !=
            oracle.subgoals().end());
    }
  }
}

TEST_CASE("random: count distinct cells, seed-determined, redraw and reset") {
  const auto map = test::parse_map(test::two_rooms_text);
  RandomSource a(test::context_for(map, 3));
  RandomSource b(test::context_for(map, 3));
  RandomSource c(test::context_for(map, 4));
  test::feed_path(a, {0, 1});
  test::feed_path(b, {0, 1});
  test::feed_path(c, {0, 1});
  CHECK(a.subgoals().size() == 5);
  CHECK(std::set<StateId>(a.subgoals().begin(), a.subgoals().end()).size() == 5);
  CHECK(a.subgoals() == b.subgoals());
  CHECK(a.subgoals() != c.subgoals());
  const SubgoalList first = a.subgoals();
  test::feed_path(a, {0, 1});
  CHECK(a.subgoals() == first);  // no redraw by default

  RandomConfig redraw;
  redraw.redraw = true;
  redraw.count = 7;
  RandomSource r(test::context_for(map, 3), redraw);
  test::feed_path(r, {0, 1});
  const SubgoalList after_one = r.subgoals();
  test::feed_path(r, {0, 1});
  CHECK(r.subgoals().size() == 7);
  CHECK(r.subgoals() != after_one);
  r.reset();
  RandomSource fresh(test::context_for(map, 3), redraw);
  CHECK(std::equal(r.scores().begin(), r.scores().end(), fresh.scores().begin()));

  RandomConfig all;
  all.count = 100000;
  RandomSource everything(test::context_for(map), all);
  test::feed_path(everything, {0});
  CHECK(static_cast<int>(everything.subgoals().size()) == map->num_states());
}

TEST_CASE("random: postprocess mode draws uniform scores through Otsu + NMS") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto config = RandomConfig::from_params({{"detect", "postprocess"}});
  RandomSource source(test::context_for(map, 9), config);
  test::feed_path(source, {0});
  for (double v : source.scores()) CHECK((v >= 0.0 && v < 1.0));
  const Detection expected =
      detect_subgoals(source.scores(), map->cells(), map->rows(), map->cols(), source.postprocess());
  CHECK(source.subgoals() == expected.subgoals);
  CHECK(!source.subgoals().empty());
  CHECK_THROWS_AS(RandomConfig::from_params({{"count", "-1"}}), ConfigError);
  CHECK_THROWS_AS(OracleConfig::from_params({{"count", "1"}}), ConfigError);
}

TEST_CASE("visit frequency: hand-counted corridor, successful trajectories only") {
  const auto map = test::parse_map(test::corridor_text);
  VisitFrequencySource all(test::context_for(map));
  VisitFrequencyConfig config;
  config.successful_only = true;
  VisitFrequencySource successful(test::context_for(map), config);
  // A failed episode with a wall bump at 1, then a successful one.
  for (SubgoalSource* s : {static_cast<SubgoalSource*>(&all), static_cast<SubgoalSource*>(&successful)}) {
    test::feed_path(*s, {0, 1, 1, 2}, false);
    test::feed_path(*s, {0, 1, 2, 3, 4}, true);
  }
  CHECK(all.counts() == std::vector<double>{2, 3, 2, 1, 1});
  CHECK(successful.counts() == std::vector<double>{1, 1, 1, 1, 1});
  // Otsu over {1, 2, 3}: the counts 2 and 3 lie above t = 1; NMS keeps the larger, state 1.
  CHECK(all.subgoals() == SubgoalList{1});
  CHECK(successful.subgoals().empty());  // one distinct value: no subgoals
  CHECK(VisitFrequencyConfig::from_params({{"successful-only", "yes"}}).successful_only);
  CHECK_THROWS_AS(VisitFrequencyConfig::from_params({{"successful_only", "true"}}), ConfigError);
}

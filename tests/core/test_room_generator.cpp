// The procedural room family rooms-v1: construction invariants checked on the parsed map (goal
// reachable, every ground-truth doorway a real cut between two rooms), determinism across threads,
// the address syntax, and a pinned map so a changed generator cannot pass as rooms-v1.
#include <doctest/doctest.h>

#include <queue>
#include <set>
#include <thread>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/room_generator.hpp"

using namespace subgoal;

namespace {

// Free-cell components of `map` (4-neighbour moves) with the cells in `removed` taken out;
// component id per state, -1 for removed states.
std::vector<int> components_without(const GridMap& map, const std::set<StateId>& removed, int& count) {
  std::vector<int> component(static_cast<std::size_t>(map.num_states()), -1);
  count = 0;
  for (StateId s = 0; s < map.num_states(); ++s) {
    if (removed.count(s) || component[static_cast<std::size_t>(s)] >= 0) continue;
    std::queue<StateId> open;
    open.push(s);
    component[static_cast<std::size_t>(s)] = count;
    while (!open.empty()) {
      const Cell c = map.cell(open.front());
      open.pop();
      for (const Cell d : {Cell{-1, 0}, Cell{1, 0}, Cell{0, -1}, Cell{0, 1}}) {
        const auto n = map.state_at({c.row + d.row, c.col + d.col});
        if (!n || removed.count(*n) || component[static_cast<std::size_t>(*n)] >= 0) continue;
        component[static_cast<std::size_t>(*n)] = count;
        open.push(*n);
      }
    }
    ++count;
  }
  return component;
}

// Checks every property of one generated map; returns the number of failed checks (0 = all hold),
// reporting the first failure with the seed.
int check_map(std::uint64_t seed) {
  const GeneratedRooms g = generate_rooms(seed);
  const GridMap map = GridMap::parse(g.text, g.name);  // throws if the goal is unreachable
  int failures = 0;
  auto expect = [&](bool ok, const char* what) {
    if (!ok && failures++ == 0) MESSAGE("seed " << seed << ": " << what);
  };
  expect(g.num_rooms() >= 2 && g.room_rows <= 3 && g.room_cols <= 3, "room grid 1x2 .. 3x3");
  expect(map.name() == g.name && map.rows() == g.grid_rows && map.cols() == g.grid_cols, "name and size");
  expect(map.episode_cap() >= 100 && map.episode_cap() <= 500, "cap in [100, 500]");
  // Goal reachable from the start without the ground truth's help: plain BFS over free cells.
  int all_count = 0;
  const auto all = components_without(map, {}, all_count);
  expect(all_count == 1, "every free cell reachable (one component)");
  expect(all[static_cast<std::size_t>(map.start())] == all[static_cast<std::size_t>(map.goal())], "goal reachable");
  // Ground truth = the construction's doorways, one group each.
  expect(map.bottleneck_groups().size() == g.doorways.size(), "one ground-truth group per doorway");
  expect(g.doorways.size() >= static_cast<std::size_t>(g.num_rooms() - 1), "at least a spanning tree of doorways");
  std::set<StateId> door_states;
  for (const auto& group : map.bottleneck_groups()) door_states.insert(group.begin(), group.end());
  for (const auto& door : g.doorways) {
    expect(door.cells.size() == 1 || door.cells.size() == 2, "doorway width 1 or 2");
    for (const Cell c : door.cells) expect(map.state_at(c) && door_states.count(*map.state_at(c)), "door cell is GT");
  }
  // Removing every doorway leaves exactly the rooms, each one component equal to its constructed room.
  int room_count = 0;
  const auto rooms = components_without(map, door_states, room_count);
  expect(room_count == g.num_rooms(), "without the doorways the free cells fall apart into the rooms");
  std::vector<int> component_of_room(static_cast<std::size_t>(g.num_rooms()), -1);
  for (StateId s = 0; s < map.num_states(); ++s) {
    const Cell c = map.cell(s);
    const int room = g.room_of_cell[static_cast<std::size_t>(c.row * g.grid_cols + c.col)];
    if (room == -2) {
      expect(door_states.count(s) == 1, "doorway cells and GT agree");
      continue;
    }
    expect(room >= 0, "free cell belongs to a room");
    if (room < 0) continue;
    int& k = component_of_room[static_cast<std::size_t>(room)];
    if (k < 0) k = rooms[static_cast<std::size_t>(s)];
    expect(k == rooms[static_cast<std::size_t>(s)], "a room is one component");
  }
  expect(std::set<int>(component_of_room.begin(), component_of_room.end()).size() == component_of_room.size(),
         "different rooms are different components");
  // Each doorway touches exactly its two rooms: it is a cut between them (with all doorways out,
  // adding this one back joins exactly those two components).
  for (std::size_t d = 0; d < map.bottleneck_groups().size(); ++d) {
    std::set<int> touched;
    for (const StateId s : map.bottleneck_groups()[d]) {
      const Cell c = map.cell(s);
      for (const Cell step : {Cell{-1, 0}, Cell{1, 0}, Cell{0, -1}, Cell{0, 1}}) {
        const auto n = map.state_at({c.row + step.row, c.col + step.col});
        if (n && !door_states.count(*n)) touched.insert(rooms[static_cast<std::size_t>(*n)]);
      }
    }
    expect(touched.size() == 2, "a doorway joins exactly two rooms");
  }
  for (const auto& door : g.doorways) {
    std::set<int> touched{component_of_room[static_cast<std::size_t>(door.room_a)],
                          component_of_room[static_cast<std::size_t>(door.room_b)]};
    expect(touched.size() == 2 && door.room_a != door.room_b, "construction rooms differ");
  }
  expect(g.start_room != g.goal_room, "start and goal in different rooms");
  const Cell start = map.cell(map.start()), goal = map.cell(map.goal());
  expect(g.room_of_cell[static_cast<std::size_t>(start.row * g.grid_cols + start.col)] == g.start_room, "start room");
  expect(g.room_of_cell[static_cast<std::size_t>(goal.row * g.grid_cols + goal.col)] == g.goal_room, "goal room");
  return failures;
}

int check_seeds(std::uint64_t first, std::uint64_t count) {
  int failed_maps = 0;
  for (std::uint64_t s = first; s < first + count; ++s) failed_maps += check_map(s) > 0;
  return failed_maps;
}

}  // namespace

TEST_CASE("room generator: 2000 dev and 500 test seeds are valid maps whose doorways cut the rooms apart") {
  CHECK(check_seeds(0, 2000) == 0);
  CHECK(check_seeds(test_seeds().first, 500) == 0);
}

TEST_CASE("room generator: 10^4 seeds are valid maps whose doorways cut the rooms apart" *
          doctest::test_suite("slow")) {
  CHECK(check_seeds(0, 10000) == 0);
  CHECK(check_seeds(test_seeds().first, 10000) == 0);
}

TEST_CASE("room generator: the family varies (sizes, widths, obstacles, extra doorways)") {
  std::set<std::pair<int, int>> grids;
  int wide = 0, obstacles = 0, extra = 0;
  for (std::uint64_t s = 0; s < 300; ++s) {
    const GeneratedRooms g = generate_rooms(s);
    grids.insert({g.room_rows, g.room_cols});
    for (const auto& d : g.doorways) wide += d.cells.size() == 2;
    obstacles += g.obstacles > 0;
    extra += g.doorways.size() > static_cast<std::size_t>(g.num_rooms() - 1);
  }
  CHECK(grids.size() == 8);  // every grid from 1x2 to 3x3
  CHECK(wide > 0);
  CHECK(obstacles > 50);
  CHECK(obstacles < 250);
  CHECK(extra > 0);
}

TEST_CASE("room generator: same seed, same map, whatever the thread") {
  constexpr int maps = 64;
  std::vector<std::string> serial(maps), threaded(maps);
  for (int k = 0; k < maps; ++k)
    serial[static_cast<std::size_t>(k)] = generate_rooms(static_cast<std::uint64_t>(k)).text;
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] {
      for (int k = maps - 1 - t; k >= 0; k -= 4)
        threaded[static_cast<std::size_t>(k)] = generate_rooms(static_cast<std::uint64_t>(k)).text;
    });
  for (auto& th : pool) th.join();
  CHECK(serial == threaded);
  CHECK(generate_rooms(5).text != generate_rooms(6).text);
}

TEST_CASE("room generator: seed 17 is pinned (a changed generator must take a new family name)") {
  // The text of rooms-v1:seed=17 as first generated; every machine must produce it bit for bit.
  const std::string expected = R"(name rooms-v1:seed=17
cap 292
#############
#...#.......#
#...#.......#
#...#.......#
#...D.......#
#...#.......#
#...#.......#
##D######DD##
#...#.......#
#...#.......#
#...#.......#
#...#.......#
#DD##########
#...#.S.....#
#G..#.......#
#...D.....#.#
#...#.......#
#############
)";
  CHECK(generate_rooms(17).text == expected);
}

TEST_CASE("room generator: addressed by name wherever a room name is accepted") {
  const GridMap by_name = load_benchmark_room("rooms-v1:seed=17");
  CHECK(by_name.name() == "rooms-v1:seed=17");
  CHECK(by_name.to_text() == GridMap::parse(generate_rooms(17).text, "x").to_text());
  CHECK(canonical_room_name("rooms-v1:seed=017") == "rooms-v1:seed=17");
  CHECK(GridMap::parse(by_name.to_text(), "again").to_text() == by_name.to_text());  // the manifest text round-trips
  CHECK(expand_generated_rooms("rooms-v1:seed=3") == std::vector<std::string>{"rooms-v1:seed=3"});
  CHECK(expand_generated_rooms("rooms-v1:seeds=4..6") ==
        std::vector<std::string>{"rooms-v1:seed=4", "rooms-v1:seed=5", "rooms-v1:seed=6"});
  const auto dev = expand_generated_rooms("rooms-v1:dev");
  const auto test = expand_generated_rooms("rooms-v1:test");
  CHECK(dev.size() == 200);
  CHECK(test.size() == 200);
  CHECK(dev.front() == "rooms-v1:seed=0");
  CHECK(test.front() == "rooms-v1:seed=1000000");
  CHECK(development_seeds().first + development_seeds().count <= test_seeds().first);  // disjoint
  for (const char* bad : {"rooms-v1:", "rooms-v1:seed=", "rooms-v1:seed=x", "rooms-v1:seed=-1", "rooms-v1:seeds=5..4",
                          "rooms-v1:seeds=1", "rooms-v1:seeds=0..100000", "rooms-v1:bogus", "rooms-v2:seed=1"}) {
    CAPTURE(bad);
    try {
      (void)expand_generated_rooms(bad);
      FAIL("no error");
    } catch (const ConfigError& e) {
      CHECK(e.parameter() == "env");
      CHECK(std::string(e.what()).find("rooms-v1:seed=N") != std::string::npos);
    }
  }
  CHECK_THROWS_AS((void)load_benchmark_room("rooms-v1:dev"), ConfigError);  // a set is not one map
  CHECK_THROWS_AS((void)load_benchmark_room("rooms-v1:seed=1x"), ConfigError);
}

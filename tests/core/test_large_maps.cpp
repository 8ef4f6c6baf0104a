// Large generated maps (docs/large-maps.md): names and aliases, sizes against the O(1) state count,
// determinism of the seeded doorways, connectivity (every doorway a cut between two rooms), the
// episode cap, and clear errors for bad names and sizes.
#include <doctest/doctest.h>

#include <algorithm>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/transition_graph.hpp"

using namespace subgoal;

namespace {

// States reachable from the start with 4-neighbour moves.
int reachable_from_start(const GridMap& map) {
  std::vector<char> seen(static_cast<std::size_t>(map.num_states()), 0);
  std::queue<StateId> open;
  open.push(map.start());
  seen[static_cast<std::size_t>(map.start())] = 1;
  int count = 1;
  while (!open.empty()) {
    const Cell c = map.cell(open.front());
    open.pop();
    for (const Cell d : {Cell{-1, 0}, Cell{1, 0}, Cell{0, -1}, Cell{0, 1}}) {
      const auto n = map.state_at({c.row + d.row, c.col + d.col});
      if (!n || seen[static_cast<std::size_t>(*n)]) continue;
      seen[static_cast<std::size_t>(*n)] = 1;
      ++count;
      open.push(*n);
    }
  }
  return count;
}

std::string config_key(const std::string& name) {
  try {
    (void)parse_large_map_name(name);
  } catch (const ConfigError& e) {
    return e.parameter();
  }
  return "";
}

}  // namespace

TEST_CASE("large maps: names, aliases and canonical names") {
  CHECK(is_large_map_name("open:10x20"));
  CHECK(is_large_map_name("rooms:10x20:seed=3"));
  CHECK(is_large_map_name("open-1e6"));
  CHECK(is_large_map_name("rooms-1e9"));  // the syntax, not validity
  CHECK_FALSE(is_large_map_name("four-rooms"));
  CHECK_FALSE(is_large_map_name("rooms-v1:seed=3"));
  CHECK(parse_large_map_name("open:10x20") == LargeMapSpec{LargeMapKind::open, 10, 20, 0});
  CHECK(parse_large_map_name("rooms:30x40") == LargeMapSpec{LargeMapKind::rooms, 30, 40, 0});
  CHECK(parse_large_map_name("rooms:30x40:seed=9") == LargeMapSpec{LargeMapKind::rooms, 30, 40, 9});
  CHECK(parse_large_map_name("rooms-1e5:seed=2") == LargeMapSpec{LargeMapKind::rooms, 348, 348, 2});
  CHECK(canonical_room_name("open-1e4") == "open:100x100");
  CHECK(canonical_room_name("open-1e5") == "open:316x316");
  CHECK(canonical_room_name("open-1e6") == "open:1000x1000");
  CHECK(canonical_room_name("rooms-1e4") == "rooms:110x110:seed=0");
  CHECK(canonical_room_name("rooms-1e6:seed=5") == "rooms:1100x1100:seed=5");
  CHECK(canonical_room_name("rooms:7x9") == "rooms:7x9:seed=0");
}

TEST_CASE("large maps: the aliases have about 10^4, 10^5 and 10^6 states") {
  // Counted without building the maps (the 10^6 ones are built in the benchmarks).
  CHECK(large_map_states(parse_large_map_name("open-1e4")) == 10000);
  CHECK(large_map_states(parse_large_map_name("open-1e5")) == 99856);
  CHECK(large_map_states(parse_large_map_name("open-1e6")) == 1000000);
  CHECK(large_map_states(parse_large_map_name("rooms-1e4")) == 10220);
  CHECK(large_map_states(parse_large_map_name("rooms-1e5")) == 100976);
  CHECK(large_map_states(parse_large_map_name("rooms-1e6")) == 1006061);
}

TEST_CASE("large maps: built maps match the counted sizes, open maps are open") {
  for (const char* name : {"open:1x2", "open:3x7", "open-1e4", "rooms:1x50", "rooms:13x13", "rooms:12x40:seed=4",
                           "rooms-1e4", "rooms:57x23:seed=11"}) {
    CAPTURE(name);
    const GridMap map = load_benchmark_room(name);
    const LargeMapSpec spec = parse_large_map_name(name);
    CHECK(map.rows() == spec.rows + 2);
    CHECK(map.cols() == spec.cols + 2);
    CHECK(map.num_states() == large_map_states(spec));
    CHECK(map.name() == canonical_large_map_name(spec));
    CHECK(map.cell(map.start()) == Cell{1, 1});
    CHECK(map.cell(map.goal()) == Cell{spec.rows, spec.cols});
    CHECK(map.episode_cap() == std::clamp(2 * map.num_states(), 100, 500));
    if (spec.kind == LargeMapKind::open) {
      CHECK(map.num_states() == spec.rows * spec.cols);
      CHECK(map.bottleneck_groups().empty());
    }
    CHECK(reachable_from_start(map) == map.num_states());  // connected
  }
}

TEST_CASE("large maps: rooms maps have one doorway per adjacent pair of rooms, the only passage between them") {
  const GridMap map = load_benchmark_room("rooms:45x32:seed=6");
  // Walls at interior rows 9, 19, 29, 39 (each leaves >= 3 rows after it) and columns 9, 19 (29 would leave 2):
  // 5 row bands x 3 column bands = 15 rooms, 5 * 2 + 4 * 3 = 22 doorways.
  REQUIRE(map.bottleneck_groups().size() == 22);
  std::vector<StateId> doors;
  for (const auto& group : map.bottleneck_groups()) {
    REQUIRE(group.size() == 1);
    doors.push_back(group[0]);
    const Cell c = map.cell(group[0]);
    CHECK(((c.row - 1) % 10 == 9 || (c.col - 1) % 10 == 9));  // in a wall line
  }
  // Without the doorways the free cells fall apart into the 15 rooms...
  std::vector<int> room(static_cast<std::size_t>(map.num_states()), -1);
  int rooms = 0;
  for (StateId s = 0; s < map.num_states(); ++s) {
    if (room[static_cast<std::size_t>(s)] >= 0 || std::find(doors.begin(), doors.end(), s) != doors.end()) continue;
    std::queue<StateId> open;
    open.push(s);
    room[static_cast<std::size_t>(s)] = rooms;
    while (!open.empty()) {
      const Cell c = map.cell(open.front());
      open.pop();
      for (const Cell d : {Cell{-1, 0}, Cell{1, 0}, Cell{0, -1}, Cell{0, 1}}) {
        const auto n = map.state_at({c.row + d.row, c.col + d.col});
        if (!n || room[static_cast<std::size_t>(*n)] >= 0 || std::find(doors.begin(), doors.end(), *n) != doors.end())
          continue;
        room[static_cast<std::size_t>(*n)] = rooms;
        open.push(*n);
      }
    }
    ++rooms;
  }
  CHECK(rooms == 15);
  // ... and each doorway joins two different rooms; no pair of rooms has two doorways.
  std::set<std::pair<int, int>> pairs;
  for (StateId door : doors) {
    std::set<int> sides;
    const Cell c = map.cell(door);
    for (const Cell d : {Cell{-1, 0}, Cell{1, 0}, Cell{0, -1}, Cell{0, 1}})
      if (const auto n = map.state_at({c.row + d.row, c.col + d.col})) sides.insert(room[static_cast<std::size_t>(*n)]);
    REQUIRE(sides.size() == 2);
    CHECK(pairs.insert({*sides.begin(), *sides.rbegin()}).second);
  }
  // The wall after row band 0 is at interior row 9 (map row 10) and has no gap but its doorways.
  int gaps = 0;
  for (int c = 1; c <= 32; ++c) gaps += !map.is_wall({10, c});
  CHECK(gaps == 3);
}

TEST_CASE("large maps: seeds are deterministic across calls and threads, and matter") {
  const LargeMapSpec spec = parse_large_map_name("rooms:200x150:seed=42");
  const std::string text = large_map_text(spec);
  std::string other;
  std::thread worker([&] { other = large_map_text(spec); });
  worker.join();
  CHECK(other == text);
  CHECK(large_map_text(parse_large_map_name("rooms:200x150:seed=43")) != text);
  CHECK(large_map_text(parse_large_map_name("open:20x30")) == large_map_text(parse_large_map_name("open:20x30")));
  // A pinned fingerprint: a changed generator cannot pass under the same names.
  std::uint64_t hash = 1469598103934665603ULL;  // FNV-1a
  for (char ch : large_map_text(parse_large_map_name("rooms:40x40:seed=1"))) {
    hash ^= static_cast<unsigned char>(ch);
    hash *= 1099511628211ULL;
  }
  CHECK(hash == 14379961643215898469ULL);
}

TEST_CASE("large maps: bad names and sizes give a ConfigError on 'env' naming the allowed forms") {
  for (const char* bad : {"open:", "open:10", "open:10x", "open:x10", "open:0x10", "open:1x1", "open:10x-3",
                          "open:10001x1", "open:3000x3000", "open:10x10:seed=1", "open-1e4:seed=1", "open-1e7",
                          "rooms:10x10:seed=", "rooms:10x10:seed=-1", "rooms:10x10:seed=9223372036854775808",
                          "rooms:10x10:sed=1", "rooms-1e5:x", "rooms:10x10x3", "open:1e3x10"}) {
    CAPTURE(bad);
    CHECK(config_key(bad) == "env");
    CHECK_THROWS_WITH_AS(load_benchmark_room(bad), doctest::Contains("allowed: open:RxC"), ConfigError);
  }
}

TEST_CASE("regular rooms and the fully observed graph: a 2 x 2 grid of 3 x 3 rooms by hand") {
  const std::string text = regular_rooms_text(2, 2, 3);
  // 9 x 9 cells: walls at rows/columns 0, 4, 8; doorways in the middle (offset 2) of each inner wall.
  CHECK(text ==
        "#########\n"
        "#S..#...#\n"
        "#...D...#\n"
        "#...#...#\n"
        "##D###D##\n"
        "#...#...#\n"
        "#...D...#\n"
        "#...#..G#\n"
        "#########\n");
  CHECK_THROWS_AS(regular_rooms_text(0, 2, 3), std::invalid_argument);
  const GridMap map = GridMap::parse("#####\n#S.G#\n#.#.#\n#####\n", "<tiny>");
  const TransitionCounts counts = adjacent_moves(map);
  // Free cells (1,1) (1,2) (1,3) (2,1) (2,3): four adjacent pairs, both directions each.
  CHECK(counts.num_visited() == 5);
  CHECK(counts.num_arcs() == 8);
}

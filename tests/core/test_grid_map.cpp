// grid_map.hpp and benchmark_rooms.hpp: the text format, its errors, the built-in rooms.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/grid_map.hpp"

using namespace subgoal;
using subgoal::test::id;

namespace {

// A small valid map; the error tests below break it one way at a time.
//   line 1  #####
//   line 2  #S..#
//   line 3  #..G#
//   line 4  #####
const std::string base_rows[] = {"#####", "#S..#", "#..G#", "#####"};

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

struct Where {
  int line;
  int column;
};

// Parses text that must be rejected and returns where the error points.
Where parse_error_at(const std::string& text) {
  try {
    (void)GridMap::parse(text, "bad.map");
  } catch (const ParseError& e) {
    CHECK(e.file() == "bad.map");
    const std::string prefix = "bad.map:" + std::to_string(e.line()) + ":" + std::to_string(e.column()) + ": ";
    CHECK(std::string(e.what()).rfind(prefix, 0) == 0);
    return {e.line(), e.column()};
  }
  FAIL("no ParseError for:\n" << text);
  return {-1, -1};
}

std::vector<std::string> base_with(int line, const std::string& replacement) {
  std::vector<std::string> lines(std::begin(base_rows), std::end(base_rows));
  lines[static_cast<std::size_t>(line - 1)] = replacement;
  return lines;
}

std::vector<std::string> base_plus(const std::string& directive) {
  std::vector<std::string> lines(std::begin(base_rows), std::end(base_rows));
  lines.push_back(directive);
  return lines;
}

// The Sutton, Precup & Singh (1999) four-rooms layout, from its description rather than from the
// library's text: a 13x13 grid with a wall border; a vertical wall in column 6 with hallways in
// rows 3 and 10; on the left a horizontal wall in row 6 with a hallway in column 2; on the right a
// horizontal wall in row 7 with a hallway in column 9.
bool sutton_wall(int r, int c) {
  if (r == 0 || r == 12 || c == 0 || c == 12) return true;
  if (c == 6) return !(r == 3 || r == 10);
  if (r == 6 && c < 6) return c != 2;
  if (r == 7 && c > 6) return c != 9;
  return false;
}

void check_same_map(const GridMap& a, const GridMap& b) {
  CHECK(a.rows() == b.rows());
  CHECK(a.cols() == b.cols());
  CHECK(a.name() == b.name());
  CHECK(a.episode_cap() == b.episode_cap());
  REQUIRE(a.num_states() == b.num_states());
  for (StateId s = 0; s < a.num_states(); ++s) CHECK(a.cell(s) == b.cell(s));
  CHECK(a.start() == b.start());
  CHECK(a.goal() == b.goal());
  CHECK(a.bottleneck_groups() == b.bottleneck_groups());
  REQUIRE(a.teleports().size() == b.teleports().size());
  for (std::size_t i = 0; i < a.teleports().size(); ++i) {
    CHECK(a.teleports()[i].from == b.teleports()[i].from);
    CHECK(a.teleports()[i].to == b.teleports()[i].to);
  }
  REQUIRE(a.transfers().size() == b.transfers().size());
  for (std::size_t i = 0; i < a.transfers().size(); ++i) {
    CHECK(a.transfers()[i].from == b.transfers()[i].from);
    CHECK(a.transfers()[i].to == b.transfers()[i].to);
  }
  CHECK(a.num_actions() == b.num_actions());
}

}  // namespace

TEST_CASE("grid map: the Sutton four-rooms map, cell by cell") {
  const GridMap m = load_benchmark_room("four-rooms");
  REQUIRE(m.rows() == 13);
  REQUIRE(m.cols() == 13);
  CHECK(m.num_states() == 104);
  CHECK(m.name() == "four-rooms-v1");
  CHECK(m.num_actions() == 4);
  StateId expected_id = 0;
  for (int r = 0; r < 13; ++r) {
    for (int c = 0; c < 13; ++c) {
      CAPTURE(r);
      CAPTURE(c);
      const bool wall = sutton_wall(r, c);
      CHECK(m.is_wall({r, c}) == wall);
      if (wall) {
        CHECK_FALSE(m.state_at({r, c}).has_value());
      } else {
        // State ids are the free cells in row-major order.
        REQUIRE(m.state_at({r, c}).has_value());
        CHECK(*m.state_at({r, c}) == expected_id);
        CHECK(m.cell(expected_id) == Cell{r, c});
        ++expected_id;
      }
    }
  }
  CHECK(expected_id == 104);
  CHECK(m.cell(m.start()) == Cell{1, 1});
  CHECK(m.cell(m.goal()) == Cell{11, 11});
  // Hallways: one ground-truth group per hallway, each the single hallway cell.
  std::set<std::pair<int, int>> hallways;
  for (const auto& group : m.bottleneck_groups()) {
    REQUIRE(group.size() == 1);
    hallways.insert({m.cell(group[0]).row, m.cell(group[0]).col});
  }
  CHECK(m.bottleneck_groups().size() == 4);
  CHECK(hallways == std::set<std::pair<int, int>>{{3, 6}, {6, 2}, {7, 9}, {10, 6}});
  // Off-map cells are walls and have no state.
  CHECK(m.is_wall({-1, 3}));
  CHECK(m.is_wall({3, 13}));
  CHECK_FALSE(m.in_bounds({13, 0}));
  CHECK(m.teleports().empty());
  CHECK(m.transfers().empty());
}

TEST_CASE("grid map: every built-in room parses with its cap, name, alias and ground truth") {
  struct Expect {
    const char* name;
    const char* alias;
    int cap;
    int actions;
    std::size_t groups;
  };
  const Expect rooms[] = {
      {"two-rooms-v1", "two-rooms", 100, 4, 1},           {"three-rooms-v1", "three-rooms", 100, 4, 2},
      {"four-rooms-v1", "four-rooms", 500, 4, 4},         {"transfer-rooms-v1", "transfer-rooms", 100, 5, 2},
      {"teleport-rooms-v1", "teleport-rooms", 100, 4, 2}, {"hallway-v1", "hallway", 150, 4, 1},
      {"nine-rooms-v1", "nine-rooms", 500, 4, 12},
  };
  REQUIRE(benchmark_rooms().size() == std::size(rooms));
  for (std::size_t i = 0; i < std::size(rooms); ++i) {
    const Expect& e = rooms[i];
    CAPTURE(e.name);
    CHECK(benchmark_rooms()[i].name == e.name);
    CHECK(benchmark_rooms()[i].alias == e.alias);
    CHECK_FALSE(benchmark_rooms()[i].summary.empty());
    CHECK(canonical_room_name(e.alias) == e.name);
    CHECK(canonical_room_name(e.name) == e.name);
    const GridMap m = load_benchmark_room(e.name);
    const GridMap by_alias = load_benchmark_room(e.alias);
    check_same_map(m, by_alias);
    CHECK(m.name() == e.name);
    CHECK(m.episode_cap() == e.cap);
    CHECK(m.num_actions() == e.actions);
    CHECK(m.bottleneck_groups().size() == e.groups);
    for (const auto& group : m.bottleneck_groups()) {
      CHECK_FALSE(group.empty());
      CHECK(std::is_sorted(group.begin(), group.end()));
      for (StateId s : group) {
        CHECK(s >= 0);
        CHECK(s < m.num_states());
        CHECK(s != m.goal());
      }
    }
    // Start top-left, goal bottom-right (docs/specification.md): the start is the first free cell, the goal
    // the cell closest to the bottom-right corner.
    CHECK(m.start() == 0);
    CHECK(m.cell(m.goal()).row == m.rows() - 2);
    CHECK(m.cell(m.goal()).col == m.cols() - 2);
  }
}

TEST_CASE("grid map: the teleport, transfer, hallway and nine-rooms specifics") {
  const GridMap tele = load_benchmark_room("teleport-rooms");
  REQUIRE(tele.teleports().size() == 1);
  CHECK(tele.teleports()[0].from == Cell{4, 4});
  CHECK(tele.teleports()[0].to == Cell{8, 8});
  CHECK(tele.transfers().empty());
  const GridMap tran = load_benchmark_room("transfer-rooms");
  REQUIRE(tran.transfers().size() == 1);
  CHECK(tran.transfers()[0].from == Cell{4, 4});
  CHECK(tran.transfers()[0].to == Cell{8, 8});
  CHECK(tran.teleports().empty());
  for (const GridMap* m : {&tele, &tran}) {
    // The doorway (5,6), and the jump's two ends as one group.
    CHECK(m->bottleneck_groups()[0] == std::vector<StateId>{id(*m, 5, 6)});
    std::vector<StateId> jump{id(*m, 4, 4), id(*m, 8, 8)};
    CHECK(m->bottleneck_groups()[1] == jump);
  }
  const GridMap hall = load_benchmark_room("hallway");
  REQUIRE(hall.bottleneck_groups().size() == 1);
  CHECK(hall.bottleneck_groups()[0].size() == 6);  // (9,8) .. (9,13)
  for (int c = 8; c <= 13; ++c)
    CHECK(std::count(hall.bottleneck_groups()[0].begin(), hall.bottleneck_groups()[0].end(), id(hall, 9, c)) == 1);
  const GridMap nine = load_benchmark_room("nine-rooms");
  CHECK(nine.rows() == 19);
  CHECK(nine.cols() == 19);
  for (const auto& g : nine.bottleneck_groups()) CHECK(g.size() == 1);
}

TEST_CASE("grid map: unknown room names throw ConfigError naming env and listing the rooms") {
  try {
    (void)load_benchmark_room("five-rooms");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "env");
    const std::string what = e.what();
    CHECK(what.find("five-rooms") != std::string::npos);
    for (const auto& r : benchmark_rooms()) CHECK(what.find(std::string(r.name)) != std::string::npos);
  }
  CHECK_THROWS_AS((void)canonical_room_name("two-rooms-v2"), ConfigError);
}

TEST_CASE("grid map: a valid hand-made map, comments, blank lines and directives") {
  const std::string text =
      "; a comment\n"
      "\n"
      "name tiny-v1\n"
      "cap 7\n"
      "#####\n"
      "#S.D#\n"
      "#..G#\n"
      "#####\n"
      "bottleneck 2 1 2 2\n";
  const GridMap m = GridMap::parse(text, "tiny.map");
  CHECK(m.name() == "tiny-v1");
  CHECK(m.episode_cap() == 7);
  CHECK(m.rows() == 4);
  CHECK(m.cols() == 5);
  CHECK(m.num_states() == 6);
  CHECK(m.start() == 0);
  CHECK(m.goal() == 5);
  REQUIRE(m.bottleneck_groups().size() == 2);
  CHECK(m.bottleneck_groups()[0] == std::vector<StateId>{2});     // the 'D' at (1,3)
  CHECK(m.bottleneck_groups()[1] == std::vector<StateId>{3, 4});  // (2,1) (2,2)
  // Without directives: the name is the source name, no cap. CRLF line ends are accepted.
  const GridMap plain = GridMap::parse("#####\r\n#S.G#\r\n#####\r\n", "plain.map");
  CHECK(plain.name() == "plain.map");
  CHECK(plain.episode_cap() == 0);
  CHECK(plain.num_states() == 3);
  CHECK(plain.bottleneck_groups().empty());
  // Adjacent 'D' cells form one group (4-connected components).
  const GridMap wide = GridMap::parse("######\n#SDD.#\n#...G#\n######\n", "wide.map");
  REQUIRE(wide.bottleneck_groups().size() == 1);
  CHECK(wide.bottleneck_groups()[0] == std::vector<StateId>{1, 2});
}

TEST_CASE("grid map: parse errors carry the exact line and column") {
  SUBCASE("ragged row, too short: the column after its last character") {
    const Where w = parse_error_at(join(base_with(3, "#..G")));
    CHECK(w.line == 3);
    CHECK(w.column == 5);
  }
  SUBCASE("ragged row, too long: the first extra character") {
    const Where w = parse_error_at(join(base_with(3, "#..G##")));
    CHECK(w.line == 3);
    CHECK(w.column == 6);
  }
  SUBCASE("ragged row after comments and directives: physical line numbers") {
    const Where w = parse_error_at(";c\n\nname x\n#####\n#S..#\n#..G\n#####\n");
    CHECK(w.line == 6);
    CHECK(w.column == 5);
  }
  SUBCASE("unknown character") {
    const Where w = parse_error_at(join(base_with(3, "#.xG#")));
    CHECK(w.line == 3);
    CHECK(w.column == 3);
  }
  SUBCASE("a space inside a row is an unknown character") {
    const Where w = parse_error_at(join(base_with(2, "#S .#")));
    CHECK(w.line == 2);
    CHECK(w.column == 3);
  }
  SUBCASE("no goal: the last grid line, column 0 (the whole map)") {
    const Where w = parse_error_at(join(base_with(3, "#...#")));
    CHECK(w.line == 4);
    CHECK(w.column == 0);
  }
  SUBCASE("no start") {
    const Where w = parse_error_at(join(base_with(2, "#...#")));
    CHECK(w.line == 4);
    CHECK(w.column == 0);
  }
  SUBCASE("two starts: the second one") {
    const Where w = parse_error_at(join(base_with(2, "#S.S#")));
    CHECK(w.line == 2);
    CHECK(w.column == 4);
  }
  SUBCASE("two goals: the second one") {
    const Where w = parse_error_at(join(base_with(3, "#G.G#")));
    CHECK(w.line == 3);
    CHECK(w.column == 4);
  }
  SUBCASE("unreachable goal: the goal cell") {
    const Where w = parse_error_at("#######\n#S.#.G#\n#######\n");
    CHECK(w.line == 2);
    CHECK(w.column == 6);
  }
  SUBCASE("no grid at all") {
    const Where w = parse_error_at("");
    CHECK(w.line == 1);
    CHECK(w.column == 0);
  }
  SUBCASE("teleport into a wall: the directive's line") {
    const Where w = parse_error_at(join(base_plus("teleport 1 2 -> 0 0")));
    CHECK(w.line == 5);
    CHECK(w.column == 1);
  }
  SUBCASE("teleport out of bounds") {
    const Where w = parse_error_at(join(base_plus("teleport 1 2 -> 9 9")));
    CHECK(w.line == 5);
    CHECK(w.column == 1);
  }
  SUBCASE("teleport from a wall") {
    const Where w = parse_error_at(join(base_plus("teleport 0 1 -> 1 2")));
    CHECK(w.line == 5);
  }
  SUBCASE("transfer into a wall") {
    const Where w = parse_error_at(join(base_plus("transfer 1 2 -> 3 3")));
    CHECK(w.line == 5);
  }
  SUBCASE("teleport to itself") {
    const Where w = parse_error_at(join(base_plus("teleport 1 2 -> 1 2")));
    CHECK(w.line == 5);
  }
  SUBCASE("malformed directive: a teleport with three numbers") {
    const Where w = parse_error_at(join(base_plus("teleport 1 2 3")));
    CHECK(w.line == 5);
    CHECK(w.column == 1);
  }
  SUBCASE("malformed directive: a non-integer cap points at the value") {
    const Where w = parse_error_at(join(base_plus("cap abc")));
    CHECK(w.line == 5);
    CHECK(w.column == 5);
  }
  SUBCASE("malformed directive: cap 0") {
    const Where w = parse_error_at(join(base_plus("cap 0")));
    CHECK(w.line == 5);
    CHECK(w.column == 5);
  }
  SUBCASE("malformed directive: a bottleneck with a non-integer") {
    const Where w = parse_error_at(join(base_plus("bottleneck 1 x")));
    CHECK(w.line == 5);
    CHECK(w.column == 14);
  }
  SUBCASE("malformed directive: a bottleneck on a wall points at its row number") {
    const Where w = parse_error_at(join(base_plus("bottleneck 1 1 0 0")));
    CHECK(w.line == 5);
    CHECK(w.column == 16);
  }
  SUBCASE("malformed directive: a name directive without a name") {
    const Where w = parse_error_at(join(base_plus("name")));
    CHECK(w.line == 5);
    CHECK(w.column == 1);
  }
  SUBCASE("unknown directive") {
    const Where w = parse_error_at(join(base_plus("portal 1 1 -> 2 2")));
    CHECK(w.line == 5);
    CHECK(w.column == 1);
  }
}

TEST_CASE("grid map: load reports unreadable files as Error and malformed files with their path") {
  CHECK_THROWS_AS((void)GridMap::load("/nonexistent/dir/none.map"), Error);
  const std::string golden = std::string(SUBGOAL_GOLDEN_DIR) + "/two-rooms.map";
  const GridMap m = GridMap::load(golden);
  CHECK(m.num_states() == 101);
}

TEST_CASE("grid map: to_text round-trips every built-in room") {
  for (const auto& room : benchmark_rooms()) {
    CAPTURE(room.name);
    const GridMap m = load_benchmark_room(room.name);
    const std::string text = m.to_text();
    const GridMap again = GridMap::parse(text, "round-trip");
    check_same_map(m, again);
    CHECK(again.to_text() == text);  // a fixed point after one trip
  }
}

TEST_CASE("grid map: to_text round-trips a map parsed without a name directive") {
  // BUG: GridMap::to_text (lib/src/grid_map.cpp, `out << "name " << name_`) writes the source name
  // verbatim as a `name` directive. A map parsed without a `name` line takes its source name
  // (a file path, "<built-in ...>"), which may contain spaces; the written line "name my map"
  // then fails to parse ("'name' takes exactly one word"), so to_text does not round-trip and
  // with_goal (which re-parses to_text) throws for every goal on such a map.
  const std::string text = "#####\n#S..#\n#..G#\n#####\n";
  const GridMap m = GridMap::parse(text, "my maps/room.map");
  CHECK_NOTHROW((void)GridMap::parse(m.to_text(), "again"));
  CHECK_NOTHROW((void)m.with_goal({1, 3}));
}

TEST_CASE("grid map: with_goal moves the goal, keeps ids, rejects walls, the start and unreachable cells") {
  const GridMap m = load_benchmark_room("four-rooms");
  const GridMap g = m.with_goal({1, 11});
  CHECK(g.cell(g.goal()) == Cell{1, 11});
  CHECK(g.start() == m.start());
  REQUIRE(g.num_states() == m.num_states());
  for (StateId s = 0; s < m.num_states(); ++s) CHECK(g.cell(s) == m.cell(s));
  CHECK(g.bottleneck_groups() == m.bottleneck_groups());
  CHECK(g.episode_cap() == m.episode_cap());
  CHECK(g.name() == m.name());
  // The old goal is now an ordinary free cell (and it can be the goal again).
  CHECK(g.state_at({11, 11}).has_value());
  CHECK(g.with_goal({11, 11}).goal() == m.goal());

  auto goal_error = [](const GridMap& map, Cell c) {
    try {
      (void)map.with_goal(c);
    } catch (const ConfigError& e) {
      return e.parameter();
    }
    return std::string("no error");
  };
  CHECK(goal_error(m, {0, 0}) == "goal");   // a wall
  CHECK(goal_error(m, {6, 6}) == "goal");   // a wall inside the map
  CHECK(goal_error(m, {20, 3}) == "goal");  // off the map
  CHECK(goal_error(m, {1, 1}) == "goal");   // the start
  const GridMap pocket = GridMap::parse("name pocket\n#######\n#S.#..#\n#.G####\n#######\n", "pocket.map");
  CHECK(goal_error(pocket, {1, 4}) == "goal");  // unreachable
  // A teleport source cannot be the goal (entering it always jumps on).
  CHECK(goal_error(load_benchmark_room("teleport-rooms"), {4, 4}) == "goal");
}

TEST_CASE("grid map: the reachability check follows teleports and transfers") {
  // The goal's room is sealed; a teleport or a transfer is the only way in.
  const GridMap tele = GridMap::parse("#######\n#S.#.G#\n#######\nteleport 1 2 -> 1 4\n", "sealed-teleport");
  CHECK(tele.teleports().size() == 1);
  const GridMap tran = GridMap::parse("#######\n#S.#.G#\n#######\ntransfer 1 2 -> 1 4\n", "sealed-transfer");
  CHECK(tran.num_actions() == 5);
  // Entering (1,3) always jumps back to (1,1): the cells behind it, the goal included, are
  // unreachable.
  const Where w = parse_error_at("#######\n#S.D.G#\n#######\nteleport 1 3 -> 1 1\n");
  CHECK(w.line == 2);
  CHECK(w.column == 6);
}

TEST_CASE("grid map: a teleport chain is rejected at the directive's line") {
  // BUG: GridMap::parse (lib/src/grid_map.cpp, the check `if (t.to == u.from) fail(1, 0, ...)`)
  // rejects a teleport whose target is another teleport's source, but reports line 1, column 0
  // (the first line of the file) instead of the offending `teleport` directive's line. Expected:
  // line 4 (the teleport into (1,3)) or 5 (the teleport out of it), as for every other directive error.
  const Where chain = parse_error_at("#######\n#S...G#\n#######\nteleport 1 2 -> 1 3\nteleport 1 3 -> 1 4\n");
  CHECK((chain.line == 4 || chain.line == 5));
}

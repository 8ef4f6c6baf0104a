#include "subgoal/benchmark_rooms.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/room_generator.hpp"

namespace subgoal {
namespace {

// The 2-rooms map is tests/golden/two-rooms.map, the reference implementation's map.
constexpr std::string_view two_rooms = R"(name two-rooms-v1
cap 100
#############
#S....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....D.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#....G#
#############
)";

constexpr std::string_view three_rooms = R"(name three-rooms-v1
cap 100
###################
#S....#.....#.....#
#.....#.....#.....#
#.....D.....#.....#
#.....#.....#.....#
#.....#.....#.....#
#.....#.....#.....#
#.....#.....#.....#
#.....#.....D.....#
#.....#.....#.....#
#.....#.....#....G#
###################
)";

// Sutton, Precup & Singh (1999), Figure 2: 13x13 with walls, 104 free cells, hallways at
// (3,6), (6,2), (7,9), (10,6).
constexpr std::string_view four_rooms = R"(name four-rooms-v1
cap 500
#############
#S....#.....#
#.....#.....#
#.....D.....#
#.....#.....#
#.....#.....#
##D####.....#
#.....###D###
#.....#.....#
#.....#.....#
#.....D.....#
#.....#....G#
#############
)";

// The 2-rooms layout with a transfer action: taken at (4,4) it moves the agent to (8,8).
constexpr std::string_view transfer_rooms = R"(name transfer-rooms-v1
cap 100
#############
#S....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....D.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#....G#
#############
transfer 4 4 -> 8 8
bottleneck 4 4 8 8
)";

// The 2-rooms layout with a teleport: entering (4,4) moves the agent on to (8,8).
constexpr std::string_view teleport_rooms = R"(name teleport-rooms-v1
cap 100
#############
#S....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....D.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#.....#
#.....#....G#
#############
teleport 4 4 -> 8 8
bottleneck 4 4 8 8
)";

// One room and a one-cell-wide hallway to the goal; every hallway cell is a cut vertex, so the
// hallway is one ground-truth group.
constexpr std::string_view hallway = R"(name hallway-v1
cap 150
################
#S......########
#.......########
#.......########
#.......########
#.......########
#.......########
#.......########
#.......########
#.......DDDDDDG#
################
)";

constexpr std::string_view nine_rooms = R"(name nine-rooms-v1
cap 500
###################
#S....#.....#.....#
#.....#.....#.....#
#.....D.....D.....#
#.....#.....#.....#
#.....#.....#.....#
###D#####D#####D###
#.....#.....#.....#
#.....#.....#.....#
#.....D.....D.....#
#.....#.....#.....#
#.....#.....#.....#
###D#####D#####D###
#.....#.....#.....#
#.....#.....#.....#
#.....D.....D.....#
#.....#.....#.....#
#.....#.....#....G#
###################
)";

}  // namespace

const std::vector<BenchmarkRoom>& benchmark_rooms() {
  static const std::vector<BenchmarkRoom> rooms = {
      {"two-rooms-v1", "two-rooms", "2 rooms, 1 doorway (the golden map), cap 100", two_rooms},
      {"three-rooms-v1", "three-rooms", "3 rooms in a row, 2 doorways, cap 100", three_rooms},
      {"four-rooms-v1", "four-rooms", "Sutton-Precup-Singh 1999 four rooms, 4 hallways, cap 500", four_rooms},
      {"transfer-rooms-v1", "transfer-rooms", "2 rooms + transfer action (4,4)->(8,8), cap 100", transfer_rooms},
      {"teleport-rooms-v1", "teleport-rooms", "2 rooms + teleport cell (4,4)->(8,8), cap 100", teleport_rooms},
      {"hallway-v1", "hallway", "1 room with a hallway to the goal, cap 150", hallway},
      {"nine-rooms-v1", "nine-rooms", "3x3 rooms, 12 doorways, cap 500", nine_rooms},
  };
  return rooms;
}

bool is_heading_name(std::string_view name) noexcept { return name.starts_with(heading_prefix); }

std::string_view without_heading_prefix(std::string_view name) noexcept {
  return is_heading_name(name) ? name.substr(heading_prefix.size()) : name;
}

std::string canonical_room_name(std::string_view name) {
  if (is_heading_name(name)) {
    const std::string_view inner = without_heading_prefix(name);
    if (is_heading_name(inner)) throw ConfigError("env", fmt::format("'{}': 'heading:' is given twice", name));
    if (is_large_map_name(inner))
      throw ConfigError("env", fmt::format("'{}': heading motion is offered on the benchmark rooms and rooms-v1 maps, "
                                           "not on large maps (4 states a cell)",
                                           name));
    return std::string(heading_prefix) + canonical_room_name(inner);
  }
  // Generated maps (room_generator.hpp) are addressed as rooms-v1:seed=N.
  if (is_generated_rooms_name(name))
    return fmt::format("{}:seed={}", generated_rooms_family, generated_rooms_seed(name));
  // Large maps (large_maps.hpp): open:RxC, rooms:RxC:seed=N and their size aliases.
  if (is_large_map_name(name)) return canonical_large_map_name(parse_large_map_name(name));
  std::vector<std::string_view> names;
  for (const auto& room : benchmark_rooms()) {
    if (room.name == name || room.alias == name) return std::string(room.name);
    names.push_back(room.name);
  }
  throw ConfigError("env", fmt::format("unknown environment '{}' (known: {}, a generated map rooms-v1:seed=N, or a "
                                       "large map open:RxC, rooms:RxC:seed=N, open-1e4..1e6, rooms-1e4..1e6)",
                                       name, fmt::join(names, ", ")));
}

std::string open_room_text(int rows, int cols) {
  if (rows < 1 || cols < 1 || rows * cols < 2)
    throw ConfigError("size",
                      fmt::format("{}x{}: an open room needs rows, cols >= 1 and at least 2 cells", rows, cols));
  const std::string border(static_cast<std::size_t>(cols) + 2, '#');
  std::string text = fmt::format("name open-{}x{}\n", rows, cols) + border + "\n";
  for (int r = 0; r < rows; ++r) {
    std::string line(static_cast<std::size_t>(cols) + 2, '.');
    line.front() = line.back() = '#';
    if (r == 0) line[1] = 'S';
    if (r == rows - 1) line[static_cast<std::size_t>(cols)] = 'G';
    text += line + "\n";
  }
  return text + border + "\n";
}

std::span<const GeneratedMapFamily> generated_map_families() noexcept {
  // The forms that room_generator.cpp and large_maps.cpp parse (their error messages name the same).
  static constexpr GeneratedMapFamily families[] = {
      {"rooms-v1:seed=N",
       "a generated map of 1x2 to 3x3 rooms with seeded doorways and obstacles (docs/held-out.md); N in [0, 2^63)",
       true},
      {"rooms-v1:seeds=A..B", "the rooms-v1 maps of seeds A to B inclusive (at most 100000 maps)", false},
      {"rooms-v1:dev", "the 200 development seeds of rooms-v1: 0..199", false},
      {"rooms-v1:test", "the 200 test seeds of rooms-v1: 1000000..1000199 (reporting only)", false},
      {"open:RxC", "an open room of R x C free cells (docs/large-maps.md); R, C in [1, 10000], 2 <= R*C <= 4000000",
       true},
      {"rooms:RxC[:seed=N]",
       "the same area in 9 x 9 rooms, one seeded doorway per adjacent pair; N in [0, 2^63), default 0", true},
      {"open-1e4, open-1e5, open-1e6", "open rooms of 100x100, 316x316 and 1000x1000 cells", true},
      {"rooms-1e4, rooms-1e5, rooms-1e6[:seed=N]", "rooms maps over 110x110, 348x348 and 1100x1100 cells", true},
      {"heading:NAME",
       "the rooms of NAME (a benchmark room or a rooms-v1 name, :dev and :test included) under MiniGrid-style motion: "
       "state = cell x 4 headings, actions turn left, turn right, forward (docs/heading-rooms.md)",
       true},
  };
  return families;
}

GridMap load_benchmark_room(std::string_view name) {
  const std::string canonical = canonical_room_name(name);
  if (is_heading_name(canonical)) return load_benchmark_room(without_heading_prefix(canonical)).with_heading_motion();
  if (is_generated_rooms_name(canonical)) return load_generated_rooms(canonical);
  if (is_large_map_name(canonical)) return load_large_map(canonical);
  for (const auto& room : benchmark_rooms())
    if (room.name == canonical) return GridMap::parse(room.text, fmt::format("<built-in {}>", room.name));
  throw ConfigError("env", fmt::format("unknown environment '{}'", name));
}

}  // namespace subgoal

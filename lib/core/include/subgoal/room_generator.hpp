#pragma once
/// \file room_generator.hpp
/// Procedural multi-room maps: the seeded family `rooms-v1`, addressable by name wherever a
/// built-in room name is accepted (`rooms-v1:seed=17`), with a documented split of seeds into
/// development and test sets (docs/held-out.md). The ground truth (one group per doorway) comes
/// from the construction, not from an analysis of the map.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/grid_map.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// The family name; its parameters are frozen (a changed generator gets a new version).
inline constexpr std::string_view generated_rooms_family = "rooms-v1";

/// One doorway of a generated map: its cells (1 or 2, in the wall between two rooms) and the two
/// rooms it joins (indices into the room grid, row-major).
struct GeneratedDoorway {
  std::vector<Cell> cells;
  int room_a = 0;
  int room_b = 0;
};

/// A generated map and what its construction knows.
struct GeneratedRooms {
  std::uint64_t seed = 0;
  std::string name;  ///< "rooms-v1:seed=N"
  std::string text;  ///< the map in the text format of docs/map-format.md (doorways as `D` cells)
  int room_rows = 0;
  int room_cols = 0;
  int grid_rows = 0;
  int grid_cols = 0;
  /// Per grid cell (row-major, grid_rows * grid_cols): the room index of a free room cell, -1 for
  /// walls and obstacles, -2 for doorway cells.
  std::vector<int> room_of_cell;
  std::vector<GeneratedDoorway> doorways;
  int obstacles = 0;
  int start_room = 0;
  int goal_room = 0;
  int num_rooms() const noexcept { return room_rows * room_cols; }
};

/// Builds map `seed` of the family. Deterministic: the same seed gives the same text on every
/// machine and thread (only the library's xoshiro256** stream and integer arithmetic are used).
///
/// The construction (all draws uniform): a grid of 1x2 to 3x3 rooms (any rows, cols in {1, 2, 3}
/// with at least two rooms), each row of rooms 3-7 cells high and each column 3-7 wide, one-cell
/// walls; a random spanning tree of the room adjacency graph gets a doorway per edge, every other
/// adjacent pair one with probability 1/4; a doorway is 1 cell wide (probability 0.7) or 2, at a
/// random position of the shared wall; with probability 1/2 the map gets obstacles, single wall
/// cells whose eight neighbours are all free room cells (so they never cut a room); start and goal
/// are random free cells of two different random rooms. Episode cap: 2 x free cells, clamped to
/// [100, 500].
GeneratedRooms generate_rooms(std::uint64_t seed);

/// True for a name of the family's address syntax (`rooms-v1:...`), valid or not.
bool is_generated_rooms_name(std::string_view name) noexcept;

/// The seed addressed by `rooms-v1:seed=N` (N a decimal integer in [0, 2^63)). Throws
/// ConfigError("env", ...) naming the allowed forms for anything else.
std::uint64_t generated_rooms_seed(std::string_view name);

/// The map addressed by `rooms-v1:seed=N`, parsed.
GridMap load_generated_rooms(std::string_view name);

/// A named range of seeds.
struct SeedRange {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

/// The development seeds (design and tuning): 0 .. 199, `rooms-v1:dev`.
SeedRange development_seeds() noexcept;
/// The test seeds (reporting only; no parameter is chosen on them): 1000000 .. 1000199, `rooms-v1:test`.
SeedRange test_seeds() noexcept;

/// Expands an address into map names `rooms-v1:seed=N`: `rooms-v1:seed=N` (itself),
/// `rooms-v1:seeds=A..B` (A to B inclusive, at most 100000 maps), `rooms-v1:dev`, `rooms-v1:test`.
/// Throws ConfigError("env", ...) naming the allowed forms.
std::vector<std::string> expand_generated_rooms(std::string_view address);

}  // namespace subgoal

#pragma once
/// \file large_maps.hpp
/// Large generated grid maps for scaling benchmarks and tests (docs/large-maps.md): open rooms and
/// regular multi-room maps of 10^4 to 10^6 states (and up to 4 million cells), addressed by name
/// wherever a built-in room name is accepted (`--env`, `--envs`, Python's `builtin`).
///
/// Names: `open:RxC` (an open room of R rows and C columns of free cells), `rooms:RxC:seed=N` (the
/// same area split into rooms of 9 x 9 cells by one-cell walls, one doorway per pair of adjacent
/// rooms at a seeded position; `:seed=N` may be left out for seed 0), and the size aliases
/// `open-1e4`, `open-1e5`, `open-1e6`, `rooms-1e4`, `rooms-1e5`, `rooms-1e6` (rooms aliases take
/// an optional `:seed=N`).

#include <cstdint>
#include <string>
#include <string_view>

#include "subgoal/grid_map.hpp"

namespace subgoal {

/// The two layouts of the large maps.
enum class LargeMapKind { open, rooms };

/// A large map's parameters, as its name gives them.
struct LargeMapSpec {
  LargeMapKind kind = LargeMapKind::open;
  int rows = 0;            ///< rows of the area inside the outer wall
  int cols = 0;            ///< columns of the area inside the outer wall
  std::uint64_t seed = 0;  ///< doorway positions (rooms only; always 0 for open maps)
  bool operator==(const LargeMapSpec&) const = default;
};

/// Largest side and largest area (rows x cols inside the outer wall) of a large map.
inline constexpr int max_large_map_side = 10000;
inline constexpr long long max_large_map_cells = 4'000'000;
/// Interior side of one room of a `rooms:` map (walls between rooms are one cell thick).
inline constexpr int large_map_room_side = 9;

/// True for a name of the large-map syntax (`open:...`, `rooms:...`, `open-1e...`, `rooms-1e...`),
/// valid or not: such a name is resolved by parse_large_map_name, which explains what is wrong.
bool is_large_map_name(std::string_view name) noexcept;

/// Parses a large-map name. Throws ConfigError("env", ...) naming the allowed forms and ranges:
/// R, C integers in [1, 10000] with 2 <= R x C <= 4000000, N an integer in [0, 2^63); a seed on
/// an open map is an error (an open map has nothing random).
LargeMapSpec parse_large_map_name(std::string_view name);

/// The canonical name: `open:RxC` or `rooms:RxC:seed=N` (aliases resolve to it).
std::string canonical_large_map_name(const LargeMapSpec& spec);

/// The map text (docs/map-format.md). Open: start at the top-left free cell, goal at the
/// bottom-right one, no ground truth. Rooms: walls every 10th row and column (a wall only where at
/// least 3 free rows or columns remain after it), each doorway a `D` cell at a uniform position of
/// the shared wall away from its ends (xoshiro256** seeded with N, vertical walls row by row first,
/// then horizontal ones), start and goal as for open maps. Episode cap for both: 2 x free cells,
/// clamped to [100, 500] (as rooms-v1). Deterministic on every machine. O(R x C).
std::string large_map_text(const LargeMapSpec& spec);

/// A regular grid of room_rows x room_cols square rooms of side `side`, one-cell walls, a doorway
/// `D` in the middle of every wall between two adjacent rooms (no seed), start at the top-left
/// free cell, goal at the bottom-right one: the multi-room layout of the graph baselines' scale
/// measurements (docs/sources/betweenness.md). Not a named map. Throws std::invalid_argument
/// for a count or side below 1.
std::string regular_rooms_text(int room_rows, int room_cols, int side);

/// Parses and builds the map named `name` (any accepted form).
GridMap load_large_map(std::string_view name);

/// Free cells (states) of a spec without building the map. O(1).
long long large_map_states(const LargeMapSpec& spec) noexcept;

}  // namespace subgoal

#pragma once
/// \file benchmark_rooms.hpp
/// The built-in benchmark suite of the paper (Figure 6), each map versioned by name and carrying
/// its ground-truth bottlenecks and episode cap.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/grid_map.hpp"

namespace subgoal {

/// A built-in environment: versioned name, short alias, one-line description and the map text.
struct BenchmarkRoom {
  std::string_view name;     ///< versioned, e.g. "four-rooms-v1"
  std::string_view alias;    ///< unversioned, e.g. "four-rooms"
  std::string_view summary;  ///< one line for `subgoal list`
  std::string_view text;     ///< the map, in the text format of docs/map-format.md
};

/// All built-in rooms, in the paper's order.
const std::vector<BenchmarkRoom>& benchmark_rooms();
/// The map of a built-in room by versioned name or alias, or of a generated map by its address
/// `rooms-v1:seed=N` (room_generator.hpp), or of a large map (`open:RxC`, `rooms:RxC:seed=N`, `open-1e6`, ...;
/// large_maps.hpp), or of any of these but a large map under heading motion (`heading:NAME`).
/// Throws ConfigError("env", ...) listing the valid names when unknown.
GridMap load_benchmark_room(std::string_view name);
/// The text of an open `rows` x `cols` room with walls around it, start at the top-left free cell
/// and goal at the bottom-right one (no ground truth): the scaling workload of the benchmarks.
/// Throws ConfigError unless rows, cols >= 1 and rows * cols >= 2.
std::string open_room_text(int rows, int cols);
/// A family of maps made by name where a built-in room name is accepted (room_generator.hpp,
/// large_maps.hpp), as `subgoal list` shows it.
struct GeneratedMapFamily {
  std::string_view syntax;   ///< the name's form, e.g. "rooms-v1:seed=N"
  std::string_view summary;  ///< what it makes, with the ranges of its numbers
  bool one_map = true;       ///< names one map (`--env`, `--envs`) or a list of maps (`--envs` only)
};

/// The generated map families: rooms-v1 (one seed, a seed range, the dev and test splits), open
/// and rooms maps of any size, and the large maps' size aliases.
std::span<const GeneratedMapFamily> generated_map_families() noexcept;

/// The name form of heading rooms: `heading:NAME` is the map NAME under heading motion
/// (GridMap::with_heading_motion, heading_world.hpp), for NAME a built-in room or a rooms-v1 name.
inline constexpr std::string_view heading_prefix = "heading:";
bool is_heading_name(std::string_view name) noexcept;
/// `name` without a leading `heading:`.
std::string_view without_heading_prefix(std::string_view name) noexcept;

/// Resolves an alias to the versioned name (returns `name` itself when already versioned; a
/// generated map's address in its canonical form `rooms-v1:seed=N`, a large map's as `open:RxC` or
/// `rooms:RxC:seed=N`). Throws ConfigError when unknown.
std::string canonical_room_name(std::string_view name);

}  // namespace subgoal

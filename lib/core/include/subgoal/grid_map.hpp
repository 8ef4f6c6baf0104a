#pragma once
/// \file grid_map.hpp
/// Grid maps parsed from text: walls, free cells, start, goal, ground-truth bottlenecks,
/// teleports and transfer actions. The format is documented in docs/map-format.md.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/types.hpp"

namespace subgoal {

/// A one-way jump: a teleport fires on entering `from`; a transfer action fires when taken at `from`.
struct Jump {
  Cell from;
  Cell to;
};

/// How the agent moves on a map's rooms: compass moves (GridWorld: up, down, left, right; state =
/// cell) or MiniGrid-style turns and forward moves (HeadingWorld: state = cell x heading).
enum class Motion { compass, heading };

/// A parsed, validated grid map. State ids are the free cells in row-major order.
class GridMap {
 public:
  /// Parses map text; `source_name` is used in error messages (a file name or "<built-in two-rooms>").
  /// Throws ParseError (with line and column) on: ragged rows, an unknown character, no or several
  /// start/goal cells, a goal unreachable from the start, a teleport or transfer from or into a wall,
  /// malformed directive lines. Moves off the map's edge are treated as wall bumps.
  static GridMap parse(std::string_view text, const std::string& source_name);
  /// Reads and parses a file. Throws Error when the file cannot be read, ParseError when malformed.
  static GridMap load(const std::string& path);

  int rows() const noexcept { return rows_; }
  int cols() const noexcept { return cols_; }
  int num_states() const noexcept { return static_cast<int>(cells_.size()); }
  /// Map name from a `name` directive, or the source name.
  const std::string& name() const noexcept { return name_; }
  /// Episode cap from a `cap` directive, or 0 when the map sets none.
  int episode_cap() const noexcept { return episode_cap_; }
  /// From a `motion` directive (default compass). Under heading motion the environment's states
  /// are cells x 4 headings (HeadingWorld); `num_states()` and `cell()` stay the grid's cells.
  Motion motion() const noexcept { return motion_; }
  /// The same rooms under heading motion, named "heading:" + name (the name form `heading:NAME`).
  /// Throws ConfigError("env", ...) for a map with a transfer action.
  GridMap with_heading_motion() const;

  bool is_wall(Cell c) const noexcept;
  bool in_bounds(Cell c) const noexcept { return c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_; }
  /// State id of a free cell, or std::nullopt for walls and out-of-bounds cells.
  std::optional<StateId> state_at(Cell c) const noexcept;
  /// Grid coordinates of a state. Precondition: 0 <= s < num_states().
  Cell cell(StateId s) const noexcept { return cells_[static_cast<std::size_t>(s)]; }
  const std::vector<Cell>& cells() const noexcept { return cells_; }

  StateId start() const noexcept { return start_; }
  StateId goal() const noexcept { return goal_; }
  /// Ground-truth bottleneck groups (one per doorway; each a sorted list of state ids).
  const std::vector<std::vector<StateId>>& bottleneck_groups() const noexcept { return groups_; }
  const std::vector<Jump>& teleports() const noexcept { return teleports_; }
  const std::vector<Jump>& transfers() const noexcept { return transfers_; }
  /// 5 when the map defines a transfer action, else 4.
  int num_actions() const noexcept { return transfers_.empty() ? 4 : 5; }

  /// The map as text, in the same format `parse` reads (round-trips).
  std::string to_text() const;
  /// The same map with another goal cell (e.g. for transfer tasks). The old goal becomes a free
  /// cell. Throws ConfigError("goal", ...) when `goal` is a wall, the start, or unreachable.
  GridMap with_goal(Cell goal) const;
  /// The states reachable from the start by moves, teleports and transfers (the start included),
  /// ascending: the cells `with_goal` accepts, besides the start. O(states).
  std::vector<StateId> reachable_states() const;

 private:
  /// Breadth-first search from the start; stops when `stop_at` is taken from the queue (-1: never).
  std::vector<bool> reached_from_start(StateId stop_at) const;
  int rows_ = 0;
  int cols_ = 0;
  std::string name_;
  int episode_cap_ = 0;
  Motion motion_ = Motion::compass;
  std::vector<StateId> index_;  // rows_*cols_, -1 for walls
  std::vector<Cell> cells_;
  StateId start_ = 0;
  StateId goal_ = 0;
  std::vector<std::vector<StateId>> groups_;
  std::vector<Jump> teleports_;
  std::vector<Jump> transfers_;
};

}  // namespace subgoal

#pragma once
/// \file heading_world.hpp
/// MiniGrid-style rooms: the agent has a cell and a heading, and acts by turning and moving
/// forward. The same rooms as a GridWorld, with four times the states and no coordinates of their
/// own, so sources see them through the state-graph path (state_graph.hpp). Semantics and draw
/// order: docs/specification.md ("Heading rooms").

#include <memory>
#include <vector>

#include "subgoal/environment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal {

/// Headings, clockwise: turning right adds one, turning left subtracts one (mod 4).
enum class Heading : int { up = 0, right = 1, down = 2, left = 3 };

/// The rooms of a GridMap with (cell, heading) states: state id = 4 * cell id + heading, actions
/// 0 turn left, 1 turn right, 2 forward. Forward moves one cell in the heading's direction with the
/// grid world's rules (walls, teleports, the goal) and rewards; a turn stays in the cell with
/// `step_reward`. Entering the goal cell under any heading terminates. A slip replaces the action
/// by a uniformly random one of the three. Maps with a transfer action are refused (ConfigError).
/// Satisfies TabularModel.
class HeadingWorld {
 public:
  static constexpr int actions = 3;
  static constexpr ActionId turn_left = 0, turn_right = 1, forward = 2;

  /// Throws ConfigError("map", ...) for a map with a transfer action, and as GridWorld for a bad
  /// configuration. O(cells).
  explicit HeadingWorld(std::shared_ptr<const GridMap> map, GridWorldConfig config = {});

  /// The same rooms and rewards with another slip and start mode, sharing the tables (O(1)).
  HeadingWorld with_slip(double slip, StartMode start) const;

  int num_states() const noexcept { return 4 * grid_.num_states(); }
  int num_actions() const noexcept { return actions; }
  const GridMap& map() const noexcept { return grid_.map(); }
  const std::shared_ptr<const GridMap>& map_ptr() const noexcept { return grid_.map_ptr(); }
  const GridWorldConfig& config() const noexcept { return grid_.config(); }

  static constexpr StateId state_of(StateId cell, Heading h) noexcept { return 4 * cell + static_cast<int>(h); }
  static constexpr StateId cell_of(StateId s) noexcept { return s / 4; }
  static constexpr Heading heading_of(StateId s) noexcept { return static_cast<Heading>(s % 4); }

  /// Start: the grid world's start cell (the map's start, or a corner as GridWorld::reset draws
  /// it), then the heading as `rng.below(4)`.
  StateId reset(Rng& rng) const;
  /// Draws `u = uniform()`; if `u < slip` the action is `below(3)`. Precondition: valid s and a.
  StepResult step(StateId s, ActionId a, Rng& rng) const noexcept;
  /// The deterministic effect of action a at s.
  StepResult deterministic_step(StateId s, ActionId a) const noexcept;
  /// All outcomes of (s, a), merged by next state, summing to 1. Throws std::out_of_range.
  std::vector<Outcome> outcomes(StateId s, ActionId a) const;
  bool is_terminal(StateId s) const noexcept { return cell_of(s) == map().goal(); }
  /// The ground truth in state ids: each of the map's doorway groups, its cells under every heading.
  std::vector<std::vector<StateId>> doorway_states() const;

  /// The neighbourhood graph the sources use on these rooms: (c, h) and (c', h') are neighbours
  /// when c and c' are the same cell or king-move neighbours (Chebyshev distance 1), whatever the
  /// headings. One hop is the grid's 3x3 window under all four headings, so the free-energy
  /// aggregation space phi (L = 2) and NMS radius 1 are the grid's, lifted to headings.
  /// Built once per map and shared by the worlds derived with with_slip.
  const std::shared_ptr<const CompactGraph>& neighbourhood() const noexcept { return graph_; }

 private:
  GridWorld grid_;  // the compass world of the same rooms: forward steps are its moves
  std::shared_ptr<const CompactGraph> graph_;
};

static_assert(TabularModel<HeadingWorld>);

/// The undirected graph of the moves themselves: (c, h) is linked to both turns of it and to the
/// state forward moves it to. The other neighbourhood docs/python.md compares.
CompactGraph heading_move_graph(const HeadingWorld& world);

}  // namespace subgoal

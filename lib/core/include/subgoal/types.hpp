#pragma once
/// \file types.hpp
/// Vocabulary types shared by every module: states, actions, grid cells and transitions.

#include <cstdint>
#include <vector>

namespace subgoal {

/// Index of a state. For grid worlds: the free cells numbered in row-major order, from 0.
using StateId = std::int32_t;
/// Index of a primitive action: 0 up, 1 down, 2 left, 3 right, 4 transfer (maps with a transfer action).
using ActionId = std::int32_t;

/// "No action": the value of the next action at a terminal state.
inline constexpr ActionId no_action = -1;

/// The four moves, numbered as the reference random stream of docs/specification.md numbers them.
enum class Direction : std::int8_t { up = 0, down = 1, left = 2, right = 3 };

/// A grid cell in (row, column) coordinates; row 0 is the top row of the map text.
struct Cell {
  int row = 0;
  int col = 0;
  friend constexpr bool operator==(Cell, Cell) = default;
};

/// Chebyshev (king-move) distance between two cells; used by the metrics and by NMS.
constexpr int chebyshev(Cell a, Cell b) {
  const int dr = a.row > b.row ? a.row - b.row : b.row - a.row;
  const int dc = a.col > b.col ? a.col - b.col : b.col - a.col;
  return dr > dc ? dr : dc;
}

/// One environment step as the episode loop reports it to learners and observers, for any state
/// type (grid states are `StateId`s; the continuous rooms use positions).
/// `terminated`: the task ended inside the MDP (goal reached) - do not bootstrap.
/// `truncated`: the time limit ended the episode - bootstrap on the next state.
template <class State>
struct BasicTransition {
  State state{};
  ActionId action = 0;
  double reward = 0.0;
  State next_state{};
  bool terminated = false;
  bool truncated = false;
};
/// The tabular transition.
using Transition = BasicTransition<StateId>;

/// The environment's part of a step, before the loop adds the time limit.
struct StepResult {
  StateId next_state = 0;
  double reward = 0.0;
  bool terminated = false;
};

/// One possible outcome of (s, a), with its exact probability (Gymnasium's `P[s][a]` entries).
struct Outcome {
  double probability = 0.0;
  StateId next_state = 0;
  double reward = 0.0;
  bool terminated = false;
};

/// Subgoals cross module lines as plain lists of state ids, sorted ascending.
using SubgoalList = std::vector<StateId>;

}  // namespace subgoal

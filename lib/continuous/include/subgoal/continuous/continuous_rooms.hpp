#pragma once
/// \file continuous_rooms.hpp
/// The continuous rooms environment of the paper's Figure 7 and its episode loop.
///
/// State: the agent's (x, y) position. Actions 0 up (+y), 1 down (-y), 2 left (-x), 3 right (+x),
/// each a displacement of `step_length` (0.1 in the paper). Reward -1 per step, +10 for the step
/// that enters the goal region (ends the episode: terminated), -10 for a move blocked by a wall or
/// the arena edge (the agent stays). An action fails with probability `slip`; a failed action
/// moves in a uniformly random one of the four directions (the intended one included), exactly as
/// in the grid rooms. The time limit (300 steps in the paper) is applied by the loop and reported
/// as `truncated`, never as a termination.

#include <concepts>

#include "subgoal/continuous/geometry.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/random.hpp"
#include "subgoal/types.hpp"

namespace subgoal::continuous {

/// Number of actions of the continuous rooms.
inline constexpr int num_moves = 4;

/// Dynamics parameters; defaults are the paper's.
struct ContinuousRoomsConfig {
  double slip = 0.33;        ///< probability that an action fails, in [0, 1]
  double step_length = 0.1;  ///< displacement per move, > 0 and below the arena's smaller side
  double step_reward = -1.0;
  double goal_reward = 10.0;   ///< instead of step_reward, for the step entering the goal
  double wall_reward = -10.0;  ///< instead of step_reward, for a blocked move (the agent stays)
  /// Throws ConfigError naming the parameter and its range (rewards must be finite).
  void validate() const;
};

/// One step as the environment produces it (before the loop adds the time limit).
struct ContinuousStep {
  Vec2 next_state;
  double reward = 0.0;
  bool terminated = false;  ///< entered the goal region
  bool bumped = false;      ///< the move was blocked
  int direction = 0;        ///< the direction actually moved (after a possible slip)
};

/// A transition of the continuous rooms (the loop's `BasicTransition` over positions).
using ContinuousTransition = BasicTransition<Vec2>;

/// The continuous rooms world. Stateless dynamics (the loop owns the position); construction
/// validates the geometry and the configuration (ConfigError on bad input).
class ContinuousRooms {
 public:
  explicit ContinuousRooms(RoomsGeometry geometry = RoomsGeometry::two_rooms(), ContinuousRoomsConfig config = {});

  int num_actions() const noexcept { return num_moves; }
  const RoomsGeometry& geometry() const noexcept { return geometry_; }
  const ContinuousRoomsConfig& config() const noexcept { return config_; }

  /// A start point: `starts[rng.below(k)]` (no draw when there is a single start).
  Vec2 reset(Rng& rng) const;
  /// Samples one step. Draws: `u = uniform()`; if `u < slip`, the direction is `below4()`.
  /// Precondition: 0 <= a < 4 (asserted in debug builds).
  ContinuousStep step(Vec2 s, ActionId a, Rng& rng) const noexcept;
  /// The deterministic effect of moving in `direction` (0..3) from s.
  ContinuousStep move(Vec2 s, int direction) const noexcept;
  /// True when s lies in the goal region.
  bool is_terminal(Vec2 s) const noexcept { return geometry_.goal.contains(s); }

 private:
  RoomsGeometry geometry_;
  ContinuousRoomsConfig config_;
};

/// A learner the loop can drive in the continuous rooms (the DQN): `EpisodeLearner` over positions.
/// Episodes run through the library's one loop, `subgoal::run_episode`.
template <class L>
concept ContinuousLearner = EpisodeLearner<L, Vec2>;

}  // namespace subgoal::continuous

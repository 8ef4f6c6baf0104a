#pragma once
/// \file grid_world.hpp
/// The stochastic grid world of the paper's experiments, built from a GridMap.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "subgoal/environment.hpp"
#include "subgoal/grid_map.hpp"

namespace subgoal {

/// Where episodes start.
enum class StartMode { map_start, random_corner };

/// Dynamics parameters. Defaults are the paper's (docs/specification.md "Benchmark rooms").
struct GridWorldConfig {
  /// Probability that an action fails; a failed action moves in a uniformly random one of the
  /// four directions (the intended one included). Range [0, 1].
  double slip = 0.33;
  double step_reward = -1.0;
  /// Reward for the step that enters the goal (instead of `step_reward`).
  double goal_reward = 10.0;
  /// Reward for bumping into a wall (instead of `step_reward`); the agent stays.
  double wall_reward = -10.0;
  StartMode start = StartMode::map_start;
  /// Throws ConfigError naming the parameter and its range.
  void validate() const;
};

/// A grid world: state ids are the map's free cells, actions 0 up, 1 down, 2 left, 3 right and,
/// on maps with a transfer action, 4 transfer. Satisfies TabularModel.
///
/// Semantics (see docs/map-format.md): a move into a wall or off the map leaves the agent in place
/// with `wall_reward`; entering the goal gives `goal_reward` and terminates; entering a teleport
/// cell moves the agent on to its target; the transfer action at its source cell moves the agent to
/// its target, and elsewhere leaves it in place with `step_reward`. A slip replaces any action,
/// transfer included, by a uniformly random move.
class GridWorld {
 public:
  GridWorld(std::shared_ptr<const GridMap> map, GridWorldConfig config = {});
  GridWorld(GridMap map, GridWorldConfig config = {});

  /// The same map and rewards with another slip and start mode, sharing this world's move and
  /// corner tables: O(1) instead of the O(states) construction (a sweep builds one world per map
  /// and derives every run's from it). Throws ConfigError for a slip outside [0, 1].
  GridWorld with_slip(double slip, StartMode start) const;

  int num_states() const noexcept { return map_->num_states(); }
  int num_actions() const noexcept { return num_actions_; }
  const GridMap& map() const noexcept { return *map_; }
  const std::shared_ptr<const GridMap>& map_ptr() const noexcept { return map_; }
  const GridWorldConfig& config() const noexcept { return config_; }

  /// Start state: the map's start, or (StartMode::random_corner) one of the corner start states
  /// drawn as `rng.below(k)`; see `corner_starts()`.
  StateId reset(Rng& rng) const;
  /// Samples one step. Draws: `u = uniform()`; if `u < slip`, the direction is `below4()`.
  /// Precondition: s is a valid state and a valid action (checked by assertions in debug builds).
  StepResult step(StateId s, ActionId a, Rng& rng) const noexcept;
  /// All outcomes of (s, a) with exact probabilities (merged by next state, summing to 1).
  /// Throws std::out_of_range for an invalid s or a.
  std::vector<Outcome> outcomes(StateId s, ActionId a) const;
  /// The deterministic effect of moving in `direction` (0..3) or transferring (4) from s.
  StepResult deterministic_step(StateId s, ActionId a) const noexcept;
  bool is_terminal(StateId s) const noexcept { return s == map_->goal(); }

  /// Candidate start states for StartMode::random_corner: for each of the four corners of the
  /// grid, the nearest free non-goal cell (Manhattan distance, ties to the lower id), deduplicated.
  const std::vector<StateId>& corner_starts() const noexcept { return tables_->corners; }

 private:
  /// A deterministic move, packed: the next state and which of the three rewards it earns (8
  /// bytes where a StepResult takes 24: 32 MB instead of 96 MB per million states of four actions).
  struct Move {
    StateId next = 0;
    std::uint8_t outcome = 0;  // an index into Tables::outcomes
  };
  struct Tables {
    std::vector<Move> moves;  // num_states * num_actions deterministic results
    std::vector<StateId> corners;
    /// The reward and termination of each outcome: a step, a wall bump, entering the goal.
    std::array<std::pair<double, bool>, 3> outcomes{};
  };
  StepResult result_of(const Move& move) const noexcept {
    const auto& [reward, terminated] = outcomes_[move.outcome];
    return {move.next, reward, terminated};
  }
  static std::shared_ptr<const Tables> build_tables(const GridMap& m, const GridWorldConfig& config, int num_actions);
  std::shared_ptr<const GridMap> map_;
  GridWorldConfig config_;
  int num_actions_ = 4;
  std::shared_ptr<const Tables> tables_;               // shared by the worlds derived with with_slip
  const Move* moves_ = nullptr;                        // tables_->moves.data(), read at every step
  std::array<std::pair<double, bool>, 3> outcomes_{};  // tables_->outcomes, beside moves_
};

static_assert(TabularModel<GridWorld>);

}  // namespace subgoal

#pragma once
/// \file benchmarks.hpp
/// Named downstream task families built on `run_downstream`: the rooms benchmark of Sutton, Precup
/// & Singh (1999, section 3 and Figure 7/8 setting: hallway options on four-rooms, goals G1 at a
/// hallway and G2 inside a room) and the goal sweep (every free cell, or a seeded sample, as the
/// goal) with its per-source summary. docs/sutton-1999.md and docs/goal-sweep.md.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/grid_map.hpp"
#include "subgoal/metrics.hpp"
#include "subgoal/study/downstream.hpp"

namespace subgoal::options {

/// The slip of the 1999 rooms task in this project's convention (a slip, probability p, replaces
/// the action by a uniformly random one of the four, the intended one included): the intended move
/// has probability 1 - p + p/4 = 2/3 and each other move p/4 = 1/9, so p = 4/9.
inline constexpr double sutton_1999_slip = 4.0 / 9.0;

/// G1 of the 1999 benchmark on four-rooms-v1: the east hallway (7,9), between the two right rooms.
inline constexpr Cell sutton_1999_hallway_goal{7, 9};
/// G2 of the 1999 benchmark on four-rooms-v1: (9,9), inside the lower-right room, two steps below
/// the east hallway (no hallway option ends there; primitives must finish the way).
inline constexpr Cell sutton_1999_room_goal{9, 9};

/// The 1999 benchmark as a downstream configuration: slip 4/9, reward 0 per step (and per wall
/// bump) and +1 at the goal, gamma 0.9, step size 1/8 constant, epsilon 0.1 constant, Q = 0
/// initially; SMDP Q-learning and intra-option Q-learning; primitives and the ground-truth hallway
/// options only (no detector), built with the sutton-1999 construction and planned policies
/// (fixed, exact: the paper's hand-given hallway policies); the tasks are G1 and G2 (the detection
/// task is off); 30 runs of 200 episodes, seed 1. Each hallway option starts anywhere in the two
/// rooms it joins, which is the paper's two per-room options of that hallway in one (section 3).
DownstreamConfig sutton_1999_config();

/// The reward and learner settings a comparison trains under (docs/when-options-help.md): what the
/// learners are given, not the task family. The slip, the maps and the goals stay as configured.
enum class TrainingRegime {
  /// The library's training default (`default_training_learner`): -1 per step, +10 at the goal,
  /// -10 per wall bump, gamma 0.9, step size 0.5, epsilon 0.3 decaying to 0.01, pessimistic Q.
  library_default,
  /// What third-party tabular agents ship with: 0 per step and per bump, +1 at the goal, Q = 0,
  /// gamma 0.99, step size 0.1 and epsilon 0.1, both constant.
  goal_only,
  /// A step cost: -1 per step and per bump, 0 for the step into the goal, otherwise as goal_only
  /// (Q = 0 is then optimistic).
  step_cost,
  /// The 1999 benchmark's (`sutton_1999_config`): 0 per step, +1 at the goal, Q = 0, gamma 0.9,
  /// step size 1/8 and epsilon 0.1, both constant.
  sutton_1999,
};
/// "default", "goal-only", "step-cost", "sutton-1999", in enum order.
std::span<const std::string_view> training_regime_names() noexcept;
/// Throws ConfigError("regime", ...) listing the names when `name` is unknown.
TrainingRegime parse_training_regime(std::string_view name);
/// Sets the world's rewards and the learner's discount, schedule and initial values of `config`.
void apply_training_regime(DownstreamConfig& config, TrainingRegime regime);

/// The goal cells of a goal sweep on `map`: every free cell except the start, the map's own goal
/// (the detection task) and teleport/transfer entrances, in state-id order. `sample` = 0 or at
/// least that many cells: all of them; else `sample` cells drawn without replacement with
/// `Rng(seed)` (partial Fisher-Yates over the id-ordered list: step i swaps i with
/// i + below(n - i)), returned in state-id order. Throws ConfigError when sample < 0.
std::vector<Cell> goal_sweep_goals(const GridMap& map, int sample, std::uint64_t seed);

/// One option set's summary over the tasks of a goal sweep, for one learner.
struct GoalSweepRow {
  std::string options_from;  ///< a source name or "ground-truth"
  LearnerKind learner = LearnerKind::intra_option_sarsa;
  int goals = 0;  ///< tasks compared
  int beats = 0;  ///< tasks at which these options beat primitives (`options_beat_primitives`)
  /// beats / goals with the Wilson score 95% interval (`proportion_interval`).
  Interval share;
  /// The median over tasks of (mean steps per episode with these options) / (with primitives);
  /// below 1 = faster. Median of an even count: the mean of the two middle values.
  double median_ratio = 0.0;
  /// The geometric mean over tasks of that ratio with its 95% interval: exp of the Student-t
  /// interval of the mean of ln(ratio) over the tasks (`mean_interval`; tasks are the units, so the
  /// interval says how the answer would vary over tasks like these). Below 1 with hi < 1: faster on
  /// average. Tasks with a non-finite ratio are skipped.
  Interval geomean_ratio;
  std::vector<double> ratio;  ///< [task] that ratio, in DownstreamResult::tasks order
};

/// "Beat": the Student-t 95% interval of the mean steps per training episode over all episodes
/// (`ConfigurationResult::area`, a mean over runs) with the options lies entirely below the one
/// with primitives: `options.hi < primitives.lo`. False when either interval is undefined.
bool options_beat_primitives(const Interval& options, const Interval& primitives) noexcept;

/// The summary of every non-primitive configuration and learner of `result` over all its tasks,
/// in configuration order then learner order. Throws Error when `result` has no primitives
/// configuration.
std::vector<GoalSweepRow> summarize_goal_sweep(const DownstreamResult& result, std::span<const LearnerKind> learners);

}  // namespace subgoal::options

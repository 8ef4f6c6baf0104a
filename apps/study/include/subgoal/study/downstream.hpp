#pragma once
/// \file downstream.hpp
/// The downstream comparison: do a detector's subgoals, turned into options, speed up learning?
/// For one room: detection runs with named sources, options built from each source's subgoals and
/// from the ground truth, and learners trained with each option set on the detection task and on
/// transfer tasks (the same room with other goal cells), R runs x N episodes, in parallel
/// (oneTBB) and deterministic whatever the thread count.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/experiment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/metrics.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option_policy.hpp"
#include "subgoal/params.hpp"
#include "subgoal/source.hpp"

namespace subgoal::options {

/// The configuration label of "no options" (primitive actions only).
inline constexpr std::string_view primitives_label = "primitives";
/// The configuration label of the ground-truth subgoals (`oracle_subgoals`). Not "oracle": that
/// is the name of the baseline source that reports the ground truth through the shared
/// post-processing (the same cells, except on teleport maps), which can be compared as a source.
inline constexpr std::string_view oracle_label = "ground-truth";

/// The learner settings the downstream comparison trains with by default: gamma = 0.9, a
/// constant learning rate 0.5, a decaying exploration rate epsilon(e) = max(0.01, 0.3 exp(-0.02 e))
/// (so that the behaviour can approach the optimal path length, which "episodes to near-optimal"
/// measures), online option-policy learning, and *pessimistic* initial values:
/// Q = `pessimistic_initial_q(GridWorldConfig{}, 0.9)` = -1 / (1 - 0.9) = -10, the return of never
/// reaching the goal under the default rewards: no untried action looks better than a tried one,
/// so the optimism that lets primitives explore small maps systematically is gone. Under these
/// settings the ground-truth options beat primitives on four-rooms on average; with Q = 0 and
/// gamma 0.99 (the earlier defaults) no option set does (docs/decisions.md, "The default training
/// setting", which also states what the choice costs). Change the world's rewards or gamma?
/// Recompute `initial_q` with `pessimistic_initial_q`.
OptionLearnerConfig default_training_learner();

/// The return of never reaching the goal, `world.step_reward / (1 - discount)` (0 when the step
/// reward is 0, whatever the discount): initial values that make no untried action look better
/// than a tried one. Throws ConfigError("initial-q", ...) when it is infinite (discount 1 with a
/// non-zero step reward) or the discount is outside [0, 1].
double pessimistic_initial_q(const GridWorldConfig& world, double discount);

/// Where the trained learners' initial values come from.
enum class InitialValues {
  pessimistic,  ///< `pessimistic_initial_q(world, learner.sarsa.discount)`: follows the rewards and gamma
  given,        ///< `learner.sarsa.initial_q` as set
};

/// Settings of one downstream comparison.
struct DownstreamConfig {
  /// Registry names of the sources whose subgoals become options (may be empty). "primitives"
  /// and "ground-truth" are reserved labels.
  std::vector<std::string> sources;
  /// Parameters per source name (passed to the registry's factory).
  SourceParams source_params;
  bool include_primitives = true;  ///< train with primitive actions only
  bool include_oracle = true;      ///< train with the ground-truth options
  /// Build the ground-truth options on the model's transition graph (`model_transition_counts`: the
  /// map is known, as for options given by hand) instead of the detection run's observed graph,
  /// which can miss an arc into a hallway and with it a room's option.
  bool oracle_on_model = false;
  /// The learners to train (each configuration is trained with each).
  std::vector<LearnerKind> learners{LearnerKind::intra_option_sarsa};
  int runs = 10;       ///< independent runs, in [1, 100000]; run r uses the seed `seed + r`
  int episodes = 200;  ///< training episodes per task, configuration and learner, in [1, 1000000]
  int max_steps = 0;   ///< training episode cap; 0 = the map's cap (or 100)
  /// The detection run that precedes training in each run (episodes, cap, SARSA, acting mode).
  DetectionRunConfig detection{};
  GridWorldConfig world{};
  OptionBuildConfig build{};
  /// Where subgoal-option policies come from: learned from the detection run's experience
  /// (`learn_option_policies` over the recorded transitions) and then online during training,
  /// or planned exactly on each task's model and kept fixed (an upper bound).
  PolicyMode policy = PolicyMode::learned;
  /// Hyper-parameters of the trained learners (`kind` is replaced by each entry of `learners`;
  /// `learn_option_policies` is forced off for planned policies).
  OptionLearnerConfig learner = default_training_learner();
  /// `pessimistic` (default): the learners start at `pessimistic_initial_q(world,
  /// learner.sarsa.discount)`, whatever `learner.sarsa.initial_q` says, so changing the rewards or
  /// gamma keeps the rule; `given`: at `learner.sarsa.initial_q`.
  InitialValues initial_values = InitialValues::pessimistic;
  /// The initial Q every trained learner starts with (the rule above applied). Throws
  /// ConfigError("initial-q", ...) when the pessimistic value is infinite.
  double initial_q() const;
  bool detection_task = true;  ///< train on the detection task (the map's own goal)
  /// Transfer tasks: the same room with these goal cells. When empty, `transfer_tasks` goals are
  /// chosen by `default_transfer_goals`.
  std::vector<Cell> transfer_goals;
  int transfer_tasks = 2;                ///< in [0, 3]; used when `transfer_goals` is empty
  double near_optimal_tolerance = 0.10;  ///< "within 10%": in (0, 10]
  int near_optimal_window = 10;          ///< moving-average window of that test, in [1, episodes]
  /// A learner "has not converged" when its mean steps over the last `near_optimal_window`
  /// episodes is above this multiple of `TaskInfo::converged_steps`, the expected steps of the
  /// optimal policy explored with the last episode's epsilon (`unconverged`); in [1, 1000]. The
  /// reference already pays for exploration, so 1.5 leaves room for the noise of a short window.
  double convergence_multiple = 1.5;
  std::uint64_t seed = 1;
  int threads = 0;  ///< worker threads, in [0, 1024], 0 = all cores; results do not depend on it
  /// Throws ConfigError naming the parameter and its range (unknown source names are checked by
  /// `run_downstream`, which has the registry).
  void validate() const;
};

/// A training task: the room with a goal cell.
struct TaskInfo {
  std::string name;  ///< "detection" or "transfer-r<row>c<col>"
  Cell goal;
  bool transfer = false;
  double optimal_steps = 0.0;  ///< `optimal_expected_steps` of the task
  /// `epsilon_greedy_expected_steps` at the exploration rate of the last training episode: what a
  /// learner that has converged to the optimal values still takes while it explores.
  double converged_steps = 0.0;
};

/// One (task, configuration, learner) cell of the comparison.
struct ConfigurationResult {
  std::size_t task = 0;      ///< index into DownstreamResult::tasks
  std::string options_from;  ///< "primitives", "ground-truth" or a source name
  LearnerKind learner = LearnerKind::intra_option_sarsa;
  std::vector<std::vector<double>> steps;  ///< [run][episode]: steps of each training episode
  std::vector<int> options_built;          ///< [run]: subgoal options in the set
  std::vector<Interval> curve;             ///< [episode]: mean and 95% band of steps over runs
  Interval area;                           ///< `area_under_curve` over runs
  /// `episodes_to_near_optimal` over the runs that got there (NaN for the others, skipped).
  Interval episodes_to_near_optimal;
  int runs_near_optimal = 0;  ///< how many runs got there
  Interval final_steps;       ///< mean steps over the last `near_optimal_window` episodes, over runs
};

/// Everything a comparison measured.
struct DownstreamResult {
  std::string map_name;
  std::vector<TaskInfo> tasks;
  /// The configuration labels, in training order: "primitives", the sources, "ground-truth".
  std::vector<std::string> configurations;
  /// [run][source] the subgoals each source reported after the detection run (in
  /// `DownstreamConfig::sources` order).
  std::vector<std::vector<SubgoalList>> detected;
  SubgoalList oracle;  ///< the ground-truth subgoals used for "ground-truth"
  /// Ordered by task, then configuration, then learner.
  std::vector<ConfigurationResult> results;
  /// The result for a (task, configuration, learner), or nullptr.
  const ConfigurationResult* find(std::size_t task, std::string_view options_from, LearnerKind learner) const;
};

/// Progress in episodes (detection and training) done of the total. Called from worker threads,
/// serialised by the library (never concurrently), after each detection run and training run.
using DownstreamProgress = ProgressCallback;

/// Runs the comparison on `map` (see the file comment). Per run r, with run seed `seed + r`: a
/// detection run on the map's own task with every source and an `ExperienceRecorder`, seeded as
/// `run_sweep` seeds run r (generator `Rng(seed + r)`, source context seed `seed + r`), so its
/// subgoals are those `subgoal detect --runs` reports for that run; then for each task and
/// configuration, options built from the subgoals on the recorded graph with the task's goal
/// (policies learned from the recorded transitions or planned); then each learner trained for
/// `episodes` episodes with the generator `Rng(derive_seed(derive_seed(seed + r, 1 + task),
/// learner index))`, the same for every configuration (common random numbers). Every job owns its
/// generator and result slot, so results do not depend on `config.threads`.
/// Throws ConfigError for a bad config or an unknown source name.
DownstreamResult run_downstream(const GridMap& map, const SourceRegistry& registry, const DownstreamConfig& config,
                                const DownstreamProgress& progress = {});

/// The summaries over runs of every configuration of `result` (learning curve, area under the
/// curve, episodes to near-optimal, final steps), recomputed from the per-run `steps`; the last
/// phase of `run_downstream`, public so that results of run blocks computed apart (`subgoal train`
/// under MPI, docs/mpi.md) can be joined and summarised exactly as one call would.
void summarize_runs(DownstreamResult& result, const DownstreamConfig& config);

/// The expected steps from the start (or the mean over the corner starts) of the policy that is
/// epsilon-greedy in the optimal values of `optimal_expected_steps` (greedy ties split evenly,
/// exploration uniform over every action), by exact policy evaluation. epsilon = 0 gives
/// `optimal_expected_steps`. Throws ConfigError for epsilon outside [0, 1], Error when the goal
/// cannot be reached.
double epsilon_greedy_expected_steps(const GridWorld& env, double epsilon);

/// One (configuration, learner) whose runs end far above the optimum on some tasks.
struct Unconverged {
  std::string options_from;
  LearnerKind learner = LearnerKind::intra_option_sarsa;
  int tasks = 0;             ///< tasks where the last-window mean exceeds the multiple
  int of_tasks = 0;          ///< tasks compared
  std::size_t worst = 0;     ///< the task with the largest final / optimal ratio
  double worst_final = 0;    ///< its mean steps over the last window (mean over runs)
  double worst_optimal = 0;  ///< that task's `TaskInfo::converged_steps`
};

/// The configurations and learners of `result` that have not converged on some task: mean steps
/// over the last `config.near_optimal_window` episodes (`ConfigurationResult::final_steps`) above
/// `config.convergence_multiple` times the task's `converged_steps`. In result order; a win over a
/// learner listed here is not a result.
std::vector<Unconverged> unconverged(const DownstreamResult& result, const DownstreamConfig& config);

/// The smallest expected number of steps from the start to the goal over all policies
/// (stochastic shortest path: value iteration on `outcomes` with unit step cost, to 1e-10), from
/// the map's start, or the mean over `corner_starts()` for StartMode::random_corner.
/// Throws Error when the goal cannot be reached. Complexity O(sweeps S A |outcomes|).
double optimal_expected_steps(const GridWorld& env);

/// Up to `count` (0..3) goal cells for transfer tasks: the free cells nearest (Manhattan, ties to
/// the lower id) to the top-right corner, then the bottom-left corner, then the centre of the grid,
/// skipping the start, the goal, ground-truth bottleneck cells, teleport entrances, transfer
/// sources and cells already chosen. Throws ConfigError when count is outside [0, 3].
std::vector<Cell> default_transfer_goals(const GridMap& map, int count);

/// Area under the learning curve, normalised: the mean steps per episode (lower is better).
/// NaN for an empty curve.
double area_under_curve(std::span<const double> steps) noexcept;

/// Episodes until within tolerance of the optimum: the smallest e (1-based episode count) such
/// that the mean steps of episodes e-window+1 .. e is at most (1 + tolerance) * optimal;
/// std::nullopt when no window qualifies. Precondition: window >= 1.
std::optional<int> episodes_to_near_optimal(std::span<const double> steps, double optimal, double tolerance,
                                            int window) noexcept;

}  // namespace subgoal::options

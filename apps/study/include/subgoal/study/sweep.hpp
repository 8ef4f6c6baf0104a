#pragma once
/// \file sweep.hpp
/// Sweeps: many detection runs (environments x slip levels x runs), each one learner and one
/// experience stream shared by every selected source, executed in parallel and scored with the
/// metrics of metrics.hpp. Results are bit-identical whatever the thread count: run r of every
/// (environment, slip) cell uses the seed `seed + r`, and results are stored by index.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "subgoal/experiment.hpp"
#include "subgoal/metrics.hpp"

namespace subgoal {

/// What to sweep.
struct SweepConfig {
  std::vector<std::shared_ptr<const GridMap>> maps;  ///< the environments
  std::vector<std::string> sources;                  ///< registry names, e.g. {"free-energy"}
  SourceParams source_params;                        ///< per source name, optional
  std::vector<double> slips{0.33};                   ///< each in [0, 1]
  int runs = 1;                                      ///< >= 1
  std::uint64_t seed = 1;                            ///< run r uses seed + r
  DetectionRunConfig run{};                          ///< episodes, cap, SARSA, acting mode
  StartMode start = StartMode::map_start;
  /// Episodes (1-based) at which metrics are reported; empty = the last episode only.
  std::vector<int> checkpoints;
  int threads = 0;  ///< in [0, 1024], 0 = all cores; the results do not depend on it
  void validate() const;
};

/// Everything one run produced.
struct RunResult {
  int map_index = 0;
  int slip_index = 0;
  int run = 0;
  std::uint64_t seed = 0;
  std::vector<EpisodeSummary> episodes;
  std::vector<double> epsilons;
  /// [source][episode]: subgoals and threshold after that episode.
  std::vector<std::vector<SourceEpisode>> history;
  /// [source]: the score map after the last episode.
  std::vector<std::vector<double>> final_scores;
  /// [source]: extra per-state maps after the last episode.
  std::vector<std::vector<NamedMap>> diagnostics;
};

/// Metrics of one (environment, slip, source, checkpoint) cell, each a mean and 95% interval over runs.
struct MetricRow {
  int map_index = 0;
  int slip_index = 0;
  int source_index = 0;
  int checkpoint = 0;     ///< 1-based episode
  Interval precision[2];  ///< at tolerance 0 and 1
  Interval recall[2];
  Interval f1[2];
  Interval path_recall[2];
  Interval detected;             ///< number of subgoals
  Interval latency;              ///< tolerance 1, 1-based episode, over runs where a detection persists
  double latency_defined = 0.0;  ///< fraction of runs where a correct detection persists to the checkpoint
  Interval change_rate;          ///< how often the subgoal set changes between consecutive episodes
  Interval hit;                  ///< fraction of runs with a doorway hit (tolerance 1)
};

struct SweepResult {
  std::vector<RunResult> runs;      ///< ordered by (map, slip, run)
  std::vector<MetricRow> metrics;   ///< ordered by (map, slip, source, checkpoint)
  std::vector<GroundTruth> truths;  ///< per map
};

/// The cells of a subgoal list, as the metrics score it. Under heading motion a subgoal (cell,
/// heading) counts as its cell, and a cell named under several headings counts once, so heading
/// rooms are scored against the same doorway cells as their compass world (docs/heading-rooms.md).
std::vector<Cell> subgoal_cells(const GridMap& map, const SubgoalList& list);

/// The metrics of one (map, slip, source, checkpoint) cell over `runs` (each with the source's
/// history up to `checkpoint`): the rows of `run_sweep`; `map_index` and `slip_index` are left 0.
/// `truth` is the map's ground truth, indexed once per map.
MetricRow score_runs(const GridMap& map, const TruthIndex& truth, std::span<const RunResult* const> runs,
                     int source_index, int checkpoint);

/// Runs the sweep. Sources are created from `registry` with SourceContext seed = the run's seed.
/// Throws ConfigError for bad configuration (before any work starts).
SweepResult run_sweep(const SweepConfig& config, const SourceRegistry& registry, const ProgressCallback& progress = {});

/// The pieces of run_sweep, for front ends that checkpoint completed runs (`subgoal compare
/// --resume`, the MPI ranks): the number of runs, the world of each map (built once,
/// O(states) each; every run derives its world from it by with_slip, which on a
/// 10^6-state map saves about 0.2 s a run), one run by its index in (map, slip, run) order, and the
/// scoring of all runs. `score_sweep(config, runs)` with every `run_sweep_task` result equals
/// `run_sweep(config, ...)` exactly.
std::size_t sweep_task_count(const SweepConfig& config);
std::vector<World> sweep_worlds(const SweepConfig& config);
RunResult run_sweep_task(const SweepConfig& config, const SourceRegistry& registry, std::size_t task,
                         std::span<const World> worlds);
SweepResult score_sweep(const SweepConfig& config, std::vector<RunResult> runs);
/// Whether `run` can be task `task`'s result: its map, slip, run index and seed are the task's,
/// and it holds one history per source with one entry per episode (a stored `--resume` unit is
/// checked before it is trusted).
bool run_result_fits(const SweepConfig& config, std::size_t task, const RunResult& run);

}  // namespace subgoal

#pragma once
/// \file continuous_experiment.hpp
/// The continuous-rooms experiment (the paper's Figure 10): runs of DQN + the model-change
/// detector, binned model-change maps per checkpoint episode, subgoal regions from Otsu + NMS on
/// the binned map scored against the ground-truth doorway region, the concentration of
/// model-change mass around the doorway, and learning curves. Runs execute in parallel (oneTBB);
/// run r uses seed `seed + r` only, so results do not depend on the thread count.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "subgoal/continuous/continuous_rooms.hpp"
#include "subgoal/continuous/dqn.hpp"
#include "subgoal/continuous/geometry.hpp"
#include "subgoal/continuous/model_changes.hpp"
#include "subgoal/metrics.hpp"
#include "subgoal/postprocess.hpp"

namespace subgoal::continuous {

/// A uniform binning of the arena into square bins of side `bin_size` (the last column / row may
/// extend past the arena). Bins are addressed as grid cells: row 0 is the top (largest y), so
/// binned maps read like the figures.
struct BinGrid {
  double bin_size = 0.1;
  int cols = 0;
  int rows = 0;
  double height = 0.0;  ///< arena height (for the row flip)
  /// Throws ConfigError("bin_size", ...) unless bin_size > 0 and there are at most 10^6 bins.
  static BinGrid over(const RoomsGeometry& geometry, double bin_size);
  int size() const noexcept { return rows * cols; }
  /// The bin containing p (points on the arena's far edges go to the last bin).
  Cell cell_of(Vec2 p) const noexcept;
  int index(Cell c) const noexcept { return c.row * cols + c.col; }
  /// The bin's rectangle in world coordinates.
  Rect rect(Cell c) const noexcept;
};

/// Settings of the continuous experiment. Defaults: the paper's environment, buffer, target period
/// and checkpoints; our choices elsewhere (docs/continuous.md).
struct ContinuousExperimentConfig {
  RoomsGeometry geometry = RoomsGeometry::two_rooms();
  ContinuousRoomsConfig env{};
  DqnConfig dqn{};
  ContinuousDetectorConfig detector{};
  int episodes = 50;                                 ///< in [1, 100000]
  int max_steps = 300;                               ///< time limit (truncation), in [1, 10^6]
  int runs = 1;                                      ///< in [1, 10000]
  std::uint64_t seed = 1;                            ///< run r uses seed + r
  std::vector<int> checkpoints{10, 20, 30, 40, 50};  ///< episode counts, each in [1, episodes], sorted
  double bin_size = 0.1;                             ///< heatmap / detection bin side, > 0
  /// Radii (world units) around the doorway region for the concentration measure, each > 0.
  std::vector<double> radii{0.1, 0.2, 0.3};
  PostprocessConfig postprocess{};  ///< Otsu + NMS on the binned map (radius in bins)
  /// Used only when `detector.statistic` is not `model_changes` (docs/continuous.md, "The free-energy
  /// variants"): once a run has reached the goal, visits within `detector.aggregation_radius` of the
  /// goal region carry statistic 0 (the tabular variants' `exclude-goal`, phi(goal) read as that disc).
  bool exclude_goal = true;
  /// Used only with a statistic: a bin's value in the binned map is the mean statistic over its
  /// evaluated states when there are at least this many, else 0 (the variants' `min-visits`), in
  /// [1, 10^6].
  int min_visits = 5;
  int threads = 0;  ///< worker threads, in [0, 1024], 0 = all cores
  /// Throws ConfigError naming the parameter and its range (also validates the parts and the
  /// geometry).
  void validate() const;
};

/// The concentration of one checkpoint at one radius.
struct Concentration {
  double radius = 0.0;
  /// Model-change events within `radius` of a doorway / all events (NaN if none); with a statistic,
  /// the statistic summed over the evaluated states within `radius` / summed over all of them.
  double mass_share = 0.0;
  double visit_share = 0.0;  ///< evaluated states within `radius` / all evaluated states (the control)
};

/// One run's state at a checkpoint (cumulative over episodes 1..episode).
struct CheckpointResult {
  int episode = 0;       ///< number of episodes done
  long long events = 0;  ///< model-change events so far
  /// bins.size() model-change counts (row-major BinGrid cells); with a statistic, the per-bin mean
  /// statistic (see `ContinuousExperimentConfig::min_visits`).
  std::vector<double> binned;
  std::vector<Cell> subgoals;                ///< detected bins (Otsu + NMS)
  std::optional<double> threshold;           ///< Otsu's t
  DetectionScore exact;                      ///< scored with tolerance 0 bins
  DetectionScore near;                       ///< scored with tolerance 1 bin
  std::vector<Concentration> concentration;  ///< one per configured radius
};

/// One run.
struct ContinuousRunResult {
  int run = 0;
  std::uint64_t seed = 0;
  std::vector<EpisodeSummary> episodes;  ///< learning curve
  std::vector<double> epsilon;           ///< behaviour epsilon per episode
  std::vector<ModelChangeEvent> events;
  std::vector<CheckpointResult> checkpoints;
  std::array<long long, 2> choices{};  ///< evaluations won by Main / Agg
  long long steps = 0;                 ///< environment steps
  long long gradient_steps = 0;
  double seconds = 0.0;  ///< wall-clock time of the run
};

/// Mean and 95% interval over runs at one checkpoint.
struct CheckpointSummary {
  int episode = 0;
  std::vector<Interval> mass_share;   ///< per radius
  std::vector<Interval> visit_share;  ///< per radius
  Interval events;
  Interval precision_exact, recall_exact, precision_near, recall_near;
  Interval detected;                 ///< number of detected bins
  std::vector<double> binned_total;  ///< model changes summed over runs
  std::vector<Cell> subgoals_total;  ///< Otsu + NMS on the summed map
};

/// The whole experiment.
struct ContinuousReport {
  ContinuousExperimentConfig config;
  BinGrid bins;
  std::vector<bool> free_bins;                  ///< bins with free area (the detector's "states")
  std::vector<std::vector<Cell>> doorway_bins;  ///< per doorway, the bins overlapping it
  std::vector<double> area_share;               ///< per radius: free area within it / free area
  std::vector<ContinuousRunResult> runs;        ///< in run order
  std::vector<CheckpointSummary> checkpoints;
  std::vector<Interval> returns;        ///< per episode, over runs
  std::vector<Interval> success;        ///< per episode: fraction of runs reaching the goal
  std::vector<Interval> episode_steps;  ///< per episode
  double seconds = 0.0;                 ///< wall-clock time of the whole experiment
};

/// Called with (episodes done, episodes total) over all runs; calls are serialised by the library,
/// so the callback need not be thread-safe. May be empty.
using ContinuousProgress = std::function<void(long long, long long)>;

/// The share of the free area (arena minus wall rectangles) within `radius` of a doorway region,
/// by midpoint integration on a grid of about 2 * 10^5 points. NaN when there is no doorway.
double doorway_area_share(const RoomsGeometry& geometry, double radius);

/// Bins with free area: a bin counts when any point of a 5 x 5 midpoint sample in it is free.
std::vector<bool> free_bin_mask(const RoomsGeometry& geometry, const BinGrid& bins);

/// Otsu + NMS over the free bins of a binned map (the tabular detector's post-processing, bins as
/// states). Returns the detected bins, in bin order, and the threshold.
std::pair<std::vector<Cell>, std::optional<double>> detect_regions(std::span<const double> binned, const BinGrid& bins,
                                                                   const std::vector<bool>& free_bins,
                                                                   const PostprocessConfig& config);

/// One run with seed `config.seed + run` (config validated by the caller or here).
/// Streams: the episode loop (starts, actions, slips) derive_seed(seed + run, 0); the DQN
/// derive_seed(seed + run, 1); the detector derive_seed(seed + run, 2).
ContinuousRunResult run_continuous_once(const ContinuousExperimentConfig& config, int run,
                                        const std::function<void()>& episode_done = {});

/// Validates `config`, runs `config.runs` runs in parallel and aggregates them.
/// Throws ConfigError on bad configuration before any work starts.
ContinuousReport run_continuous_experiment(const ContinuousExperimentConfig& config,
                                           const ContinuousProgress& progress = {});

}  // namespace subgoal::continuous

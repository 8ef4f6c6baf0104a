#pragma once
/// \file metrics.hpp
/// Detector metrics of docs/specification.md: precision, recall and F1 at a Chebyshev tolerance, recall over
/// the doorways on a shortest start-goal path, detection latency and stability.

#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "subgoal/types.hpp"

namespace subgoal {

class GridWorld;

/// The ground truth a detection is scored against.
struct GroundTruth {
  std::vector<std::vector<Cell>> doorways;  ///< one group of cells per doorway
  std::vector<bool> on_shortest_path;       ///< per doorway: on some shortest start-goal path
  Cell goal;                                ///< never a correct detection

  /// From a grid world: the map's bottleneck groups; shortest paths by breadth-first search over
  /// the deterministic moves (teleports and transfers included) from the map's start to its goal.
  static GroundTruth from(const GridWorld& env);
};

/// Scores of one detection at one tolerance.
struct DetectionScore {
  int detected = 0;          ///< number of detected cells
  int correct = 0;           ///< detected cells within the tolerance of a ground-truth cell
  int doorways_hit = 0;      ///< doorways with a detection within the tolerance
  double precision = 0.0;    ///< correct / detected (0 when nothing is detected)
  double recall = 0.0;       ///< doorways_hit / doorways (0 when the map has no doorway)
  double f1 = 0.0;           ///< harmonic mean (0 when precision + recall = 0)
  double path_recall = 0.0;  ///< recall over shortest-path doorways only (0 when there are none)
};

/// The ground-truth cells sorted by position, so that scoring a detection D costs
/// O(|D| (2t + 1) log |G|) at tolerance t instead of O(|D| |G|): a multi-room map of 10^6 states
/// has about 24,000 doorway cells (docs/large-maps.md). Built once per truth in O(|G| log |G|) and
/// shared by every episode and run scored against it; a copy of what scoring needs, so it does not
/// refer to the GroundTruth it was built from.
class TruthIndex {
 public:
  explicit TruthIndex(const GroundTruth& truth);

  /// Appends to `out` the index of every doorway with a cell within Chebyshev distance `tolerance`
  /// of `c` (once per such cell, so a doorway may appear more than once). Nothing for tolerance < 0.
  void doorways_near(Cell c, int tolerance, std::vector<int>& out) const;

  int num_doorways() const noexcept { return static_cast<int>(on_shortest_path_.size()); }
  int num_path_doorways() const noexcept { return path_doorways_; }
  bool on_shortest_path(int doorway) const { return on_shortest_path_[static_cast<std::size_t>(doorway)]; }
  Cell goal() const noexcept { return goal_; }

 private:
  struct Entry {
    Cell cell;
    int doorway = 0;
  };
  std::vector<Entry> cells_;  // sorted by (row, col, doorway)
  std::vector<bool> on_shortest_path_;
  int path_doorways_ = 0;
  Cell goal_;
};

/// Scores detected cells against the truth with Chebyshev tolerance `tolerance` (0 or 1 in the
/// reports). The goal cell counts as a detection but never as a correct one.
DetectionScore score_detection(std::span<const Cell> detected, const TruthIndex& truth, int tolerance);
/// The same, building the index first (O(|G| log |G|)): for one-off scores; loops over episodes or
/// runs build one TruthIndex and pass it.
DetectionScore score_detection(std::span<const Cell> detected, const GroundTruth& truth, int tolerance);

/// True when some detected cell (not the goal) is within `tolerance` of a ground-truth cell.
bool hits_any_doorway(std::span<const Cell> detected, const TruthIndex& truth, int tolerance);
bool hits_any_doorway(std::span<const Cell> detected, const GroundTruth& truth, int tolerance);

/// Detection latency: the first episode index (0-based) from which every later episode's detection
/// contains a correct cell; std::nullopt when the last episode has none.
/// `history[e]` holds the detected cells after episode e.
std::optional<int> detection_latency(std::span<const std::vector<Cell>> history, const TruthIndex& truth,
                                     int tolerance);
std::optional<int> detection_latency(std::span<const std::vector<Cell>> history, const GroundTruth& truth,
                                     int tolerance);

/// Stability: the fraction of consecutive episode pairs whose subgoal sets differ (0 = never
/// changes). 0 for fewer than two episodes.
double subgoal_change_rate(std::span<const SubgoalList> history);

/// A mean with a two-sided 95% confidence interval [lo, hi] over n values.
struct Interval {
  double mean = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  int n = 0;
};

/// The values a metric can take; intervals are clipped to it, so none leaves the metric's range.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};
inline constexpr Range unbounded{};
inline constexpr Range unit_range{0.0, 1.0};  ///< precision, recall, F1, rates, shares
inline constexpr Range non_negative{0.0, std::numeric_limits<double>::infinity()};

/// Mean of `values` (NaN entries skipped; n counts the rest) and the Student-t 95% interval for
/// the mean: mean +- t(0.975; n - 1) s / sqrt(n), s the sample standard deviation, the quantile from
/// Boost.Math, intersected with `range`. With n < 2 there is no interval: lo = hi = NaN. With n = 0
/// the mean is NaN too. The mean is sum / n in input order.
Interval mean_interval(std::span<const double> values, Range range = unbounded);

/// A proportion: `outcomes` are 0 or 1 (NaN entries skipped); mean = successes / n as in
/// mean_interval, and the Wilson score 95% interval (Wilson 1927), which always lies in [0, 1] and
/// stays informative at 0 and n successes. n = 0: everything NaN. Throws std::invalid_argument
/// for an outcome other than 0, 1 or NaN.
Interval proportion_interval(std::span<const double> outcomes);

/// The two-sided 95% Student-t quantile t(0.975; dof) (1.96 as dof -> infinity). dof >= 1.
double student_t_975(int dof);

}  // namespace subgoal

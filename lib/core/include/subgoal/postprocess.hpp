#pragma once
/// \file postprocess.hpp
/// The post-processing every source shares (Algorithm 1, lines 9-10): Otsu's threshold over the
/// score map, then non-maximum suppression. Applied the same way to all sources.

#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "subgoal/param_table.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// Otsu's threshold, exact over the distinct values (no binning). Class 0 is the values `<= t`;
/// t ranges over the distinct values but the largest; the between-class variance is maximised and
/// among equal variances the smallest t wins. Integer-valued inputs (all |v| < 2^52) are compared
/// exactly in 128-bit integer arithmetic; other inputs in long double.
/// Returns std::nullopt when there are fewer than two distinct values (no subgoals).
/// Complexity O(n log n).
std::optional<double> otsu_threshold(std::span<const double> values);

/// One distinct value of a score map and how many states hold it.
struct ValueCount {
  double value = 0.0;
  long long count = 0;
};

/// Otsu's threshold from a histogram of distinct values (strictly increasing, counts >= 1):
/// bit-identical to otsu_threshold over the multiset the histogram describes (the same
/// arithmetic runs over the same levels), in O(levels) instead of O(n log n). Throws
/// std::invalid_argument for a non-finite value, a count below 1 or unsorted values.
std::optional<double> otsu_threshold_from_histogram(std::span<const ValueCount> levels);

/// How NMS treats neighbours.
enum class NmsMode {
  /// The literal local-maximum test: a cell is kept when its score is positive and no cell within
  /// the radius has a larger score (equal scores: the lower state id wins). Suppressed cells still
  /// suppress their neighbours.
  local_maximum,
  /// Greedy object-detection NMS: visit cells by decreasing score (ties: lower id first), keep a
  /// positive cell unless a kept cell lies within the radius.
  greedy,
};
/// The names of the `nms` parameter.
inline constexpr std::array<ParamChoice<NmsMode>, 2> nms_mode_choices{
    {{"local-max", NmsMode::local_maximum}, {"greedy", NmsMode::greedy}}};
/// "local-max" or "greedy"; throws ConfigError("nms", ...) otherwise.
NmsMode parse_nms_mode(std::string_view name);

/// Non-maximum suppression over a score map on grid cells; neighbourhood = Chebyshev radius
/// `radius` in grid coordinates, walls ignored. `cells[s]` are the coordinates of state s; all
/// must lie in [0, rows) x [0, cols). Returns subgoals sorted by state id. Complexity O(n r^2).
SubgoalList non_maximum_suppression(std::span<const double> scores, std::span<const Cell> cells, int rows, int cols,
                                    int radius, NmsMode mode = NmsMode::local_maximum);

struct CompactGraph;
class GridMap;

/// Non-maximum suppression over a sparse score map on a grid map (the cost proportional to what
/// changed, not to the map): the score of state s is `scores[s]`, or `scores[s] > *threshold ?
/// scores[s] : 0` when a threshold is given (Otsu's MC * [MC > t]). `candidates` must contain every
/// state whose score is positive (other states may be listed too, in any order, repeated or not).
/// The result equals non_maximum_suppression over the dense thresholded array with the map's cells
/// (neighbourhood = Chebyshev radius, walls ignored). Complexity O(k log k + k r^2) for k candidates.
SubgoalList sparse_non_maximum_suppression(std::span<const double> scores, std::optional<double> threshold,
                                           std::span<const StateId> candidates, const GridMap& map, int radius,
                                           NmsMode mode = NmsMode::local_maximum);

/// Non-maximum suppression over a state graph (environments without grid coordinates, see
/// state_graph.hpp): the neighbours of s are the states within `radius` hops of s in `graph`,
/// otherwise as above. On the 8-neighbour graph of a grid map radius 1 is the grid's 3x3 window.
/// Complexity O(n b) with b the size of a ball of `radius` hops.
SubgoalList non_maximum_suppression(std::span<const double> scores, const CompactGraph& graph, int radius,
                                    NmsMode mode = NmsMode::local_maximum);

/// Post-processing settings shared by all sources.
struct PostprocessConfig {
  int nms_radius = 1;  ///< >= 0
  NmsMode nms = NmsMode::local_maximum;
  bool use_otsu = true;  ///< false: NMS on the raw positive scores
  /// The parameter table (param_table.hpp): `nms-radius`, `nms`, `otsu`.
  template <class V>
  void visit(V& v) {
    v.integer("nms-radius", nms_radius, ParamRange::closed(0, 1000), "Chebyshev radius of non-maximum suppression",
              "Algorithm 1, line 10");
    v.choice("nms", nms, nms_mode_choices, "local-max: the literal local-maximum test; greedy: object-detection NMS");
    v.boolean("otsu", use_otsu, "Otsu's threshold before NMS (false: NMS on the raw positive scores)",
              "Algorithm 1, line 9");
  }
  /// Checks the table's ranges; throws ConfigError naming the key.
  void validate() const;
};

/// The outcome of post-processing one score map.
struct Detection {
  SubgoalList subgoals;
  std::optional<double> threshold;  ///< Otsu's t, when defined
};

/// Otsu (scores <= t become 0) then NMS. With fewer than two distinct values: no subgoals.
Detection detect_subgoals(std::span<const double> scores, std::span<const Cell> cells, int rows, int cols,
                          const PostprocessConfig& config);
/// The same as detect_subgoals on the map's cells, reading only the states in `nonzero` (every state
/// whose score is not 0 must be listed; others may be, repeated or not): Otsu over the listed values
/// plus a count of zeros, NMS over the listed states above the threshold. Bit-identical to the dense
/// function (a zero level reads +0.0). Complexity O(k log k + k r^2) for k listed states.
Detection detect_subgoals_sparse(std::span<const double> scores, std::span<const StateId> nonzero, const GridMap& map,
                                 const PostprocessConfig& config);
/// The same on a state graph: `nms-radius` counts hops.
Detection detect_subgoals(std::span<const double> scores, const CompactGraph& graph, const PostprocessConfig& config);

}  // namespace subgoal

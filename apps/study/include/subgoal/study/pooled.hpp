#pragma once
/// \file pooled.hpp
/// A sweep's metrics pooled over its environments (the held-out benchmark of docs/held-out.md):
/// per (slip, source), every metric is averaged over the runs of each map, then over the maps, with
/// a 95% interval over maps (the map, not the run, is the unit a claim about new maps rests on),
/// beside the count-matched chance level: the same metric for as many uniformly random non-goal
/// free cells as the source detected, on the same map.

#include <cstdint>
#include <vector>

#include "subgoal/metrics.hpp"
#include "subgoal/study/sweep.hpp"

namespace subgoal {

/// Pooled metrics of one (slip, source) cell at the sweep's last checkpoint.
struct PooledRow {
  int slip_index = 0;
  int source_index = 0;
  int maps = 0;    ///< environments pooled
  Interval f1[2];  ///< tolerance 0 and 1
  Interval precision[2];
  Interval recall[2];
  Interval path_recall[2];       ///< recall over the doorways on a shortest start-goal path
  Interval detected;             ///< subgoals per run
  Interval chance_f1[2];         ///< count-matched chance level of f1
  Interval chance_precision[2];  ///< ... of precision
  Interval chance_recall[2];     ///< ... of recall
};

/// Expected score of `count` distinct uniformly random non-goal free cells of `map`, estimated with
/// `draws` draws from Rng(seed) (partial Fisher-Yates). All zeros for count = 0.
struct ChanceScore {
  double f1[2]{};
  double precision[2]{};
  double recall[2]{};
};
ChanceScore count_matched_chance(const GridMap& map, const TruthIndex& truth, int count, int draws, std::uint64_t seed);
ChanceScore count_matched_chance(const GridMap& map, const GroundTruth& truth, int count, int draws,
                                 std::uint64_t seed);

/// Pools `result` (produced from `config`) over its maps, at the last episode. Rows ordered by
/// (slip, source). Chance uses 32 draws per run, seeded from the run's seed and the count, so it is
/// as deterministic as the sweep.
std::vector<PooledRow> pool_over_maps(const SweepConfig& config, const SweepResult& result);

}  // namespace subgoal

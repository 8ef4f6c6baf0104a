#include "subgoal/study/pooled.hpp"

#include <algorithm>

#include "subgoal/random.hpp"

namespace subgoal {

ChanceScore count_matched_chance(const GridMap& map, const GroundTruth& truth, int count, int draws,
                                 std::uint64_t seed) {
  return count_matched_chance(map, TruthIndex(truth), count, draws, seed);
}

ChanceScore count_matched_chance(const GridMap& map, const TruthIndex& truth, int count, int draws,
                                 std::uint64_t seed) {
  ChanceScore out;
  std::vector<Cell> pool;
  for (StateId s = 0; s < map.num_states(); ++s)
    if (s != map.goal()) pool.push_back(map.cell(s));
  count = std::min<int>(count, static_cast<int>(pool.size()));
  if (count <= 0 || draws <= 0) return out;
  Rng rng(seed);
  std::vector<Cell> picked(static_cast<std::size_t>(count));
  for (int d = 0; d < draws; ++d) {
    for (int k = 0; k < count; ++k) {  // partial Fisher-Yates: the first `count` of a shuffle
      const int j = k + rng.below(static_cast<int>(pool.size()) - k);
      std::swap(pool[static_cast<std::size_t>(k)], pool[static_cast<std::size_t>(j)]);
      picked[static_cast<std::size_t>(k)] = pool[static_cast<std::size_t>(k)];
    }
    for (int tol = 0; tol < 2; ++tol) {
      const DetectionScore s = score_detection(picked, truth, tol);
      out.f1[tol] += s.f1 / draws;
      out.precision[tol] += s.precision / draws;
      out.recall[tol] += s.recall / draws;
    }
  }
  return out;
}

std::vector<PooledRow> pool_over_maps(const SweepConfig& config, const SweepResult& result) {
  const int num_maps = static_cast<int>(config.maps.size());
  const int num_slips = static_cast<int>(config.slips.size());
  const int num_sources = static_cast<int>(config.sources.size());
  const int episode = config.checkpoints.empty() ? config.run.episodes : config.checkpoints.back();
  std::vector<PooledRow> rows;
  for (int p = 0; p < num_slips; ++p) {
    for (int k = 0; k < num_sources; ++k) {
      // Per map: the mean over runs of each metric; then intervals over maps.
      enum { f1, precision, recall, path_recall, chance_f1, chance_precision, chance_recall, detected, metrics };
      std::vector<double> per_map[metrics][2];
      for (int m = 0; m < num_maps; ++m) {
        const GridMap& map = *config.maps[static_cast<std::size_t>(m)];
        const TruthIndex truth(result.truths[static_cast<std::size_t>(m)]);
        double sum[metrics][2]{};
        for (int r = 0; r < config.runs; ++r) {
          const RunResult& run = result.runs[static_cast<std::size_t>((m * num_slips + p) * config.runs + r)];
          const SubgoalList& list =
              run.history[static_cast<std::size_t>(k)][static_cast<std::size_t>(episode - 1)].subgoals;
          const std::vector<Cell> cells = subgoal_cells(map, list);
          const ChanceScore chance =
              count_matched_chance(map, truth, static_cast<int>(cells.size()), 32, derive_seed(run.seed, cells.size()));
          for (int tol = 0; tol < 2; ++tol) {
            const DetectionScore s = score_detection(cells, truth, tol);
            sum[f1][tol] += s.f1;
            sum[precision][tol] += s.precision;
            sum[recall][tol] += s.recall;
            sum[path_recall][tol] += s.path_recall;
            sum[chance_f1][tol] += chance.f1[tol];
            sum[chance_precision][tol] += chance.precision[tol];
            sum[chance_recall][tol] += chance.recall[tol];
          }
          sum[detected][0] += static_cast<double>(cells.size());
        }
        for (int i = 0; i < metrics; ++i)
          for (int tol = 0; tol < 2; ++tol) per_map[i][tol].push_back(sum[i][tol] / config.runs);
      }
      PooledRow row;
      row.slip_index = p;
      row.source_index = k;
      row.maps = num_maps;
      for (int tol = 0; tol < 2; ++tol) {
        row.f1[tol] = mean_interval(per_map[f1][tol]);
        row.precision[tol] = mean_interval(per_map[precision][tol]);
        row.recall[tol] = mean_interval(per_map[recall][tol]);
        row.path_recall[tol] = mean_interval(per_map[path_recall][tol]);
        row.chance_f1[tol] = mean_interval(per_map[chance_f1][tol]);
        row.chance_precision[tol] = mean_interval(per_map[chance_precision][tol]);
        row.chance_recall[tol] = mean_interval(per_map[chance_recall][tol]);
      }
      row.detected = mean_interval(per_map[detected][0]);
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace subgoal
